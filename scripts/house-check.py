#!/usr/bin/env python3
"""House checks for the sidm workspace (issue 23): import circles between the files of one
crate, and functions longer than a limit outside tests.

    python3 scripts/house-check.py [--max-fn-lines 80] [--quiet]

Import graph: every `crate::a::b` path (in `use` items and in expressions), `super::x` and
`self::x` path in a file is an edge from that file's module to the module the path names;
a path through a name the crate root re-exports (`pub use a::X;` in lib.rs / main.rs) is
an edge to the module that defines it. `#[cfg(test)]` modules are left out (a unit test
may reach anywhere). A strongly connected component of more than one file is a circle.

Function length: from the line of `fn` to its closing brace, outside `#[cfg(test)]`
modules, `tests/`, `benches/`, `examples/` and `fuzz/`. Exit code 1 when a circle or an
over-long function is found, 0 otherwise.
"""

import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def strip_comments_and_strings(src):
    """Source with comments, string and char literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif src.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if src.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif src.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", src[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', src[i:i + 10]) and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            m = re.match(r'r(#*)"', src[i:])
            close = '"' + m.group(1)
            j = src.find(close, i + len(m.group(0)))
            j = n if j < 0 else j + len(close)
            out.append(re.sub(r"[^\n]", " ", src[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == "\\" else 1
            j += 1
            out.append('"' + re.sub(r"[^\n]", " ", src[i + 1:j - 1]) + '"')
            i = j
        elif c == "'":
            m = re.match(r"'(\\.[^']*|[^\\'])'", src[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:  # a lifetime
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def matching_brace(src, open_at):
    depth = 0
    for j in range(open_at, len(src)):
        if src[j] == "{":
            depth += 1
        elif src[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(src) - 1


def blank_test_modules(src):
    """Blank `#[cfg(test)] mod x { ... }` blocks (keeps line numbers)."""
    out = src
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(pub(\([^)]*\))?\s+)?mod\s+\w+\s*\{", src):
        end = matching_brace(src, m.end() - 1)
        out = out[:m.start()] + re.sub(r"[^\n]", " ", out[m.start():end + 1]) + out[end + 1:]
    return out


def crate_files(src_dir):
    """module path (tuple) -> file, for the files under one crate's src/."""
    mods = {}
    for dirpath, _, files in os.walk(src_dir):
        for f in files:
            if not f.endswith(".rs"):
                continue
            rel = os.path.relpath(os.path.join(dirpath, f), src_dir)[:-3].split(os.sep)
            if rel in (["lib"], ["main"]):
                path = ()
            elif rel[-1] == "mod":
                path = tuple(rel[:-1])
            else:
                path = tuple(rel)
            if path in mods and path == ():
                continue  # lib.rs and main.rs: the library is the root
            mods[path] = os.path.join(dirpath, f)
    return mods


def expand_use(tree):
    """`a::{b, c::{d, e}}` -> ['a::b', 'a::c::d', 'a::c::e']."""
    tree = tree.strip()
    m = re.match(r"^(.*?)\{(.*)\}$", tree, re.S)
    if not m:
        return [re.sub(r"\s+as\s+\w+$", "", tree)]
    prefix, inner = m.group(1), m.group(2)
    parts, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "{"
        depth -= ch == "}"
        cur += ch
    parts.append(cur)
    res = []
    for p in parts:
        if p.strip():
            res += [prefix + x for x in expand_use(p)]
    return res


def module_of(path, mods):
    """The longest module prefix of `path` (a tuple of names)."""
    for k in range(len(path), -1, -1):
        if tuple(path[:k]) in mods:
            return tuple(path[:k]), path[k:]
    return (), path


def root_reexports(root_src, mods):
    """Names the crate root re-exports: name -> module path."""
    names = {}
    for m in re.finditer(r"\bpub\s+use\s+([^;]+);", root_src):
        for p in expand_use(m.group(1)):
            p = p.replace("crate::", "").replace("self::", "").strip()
            segs = [s for s in p.split("::") if s]
            if len(segs) >= 2 and segs[0] in {k[0] for k in mods if k}:
                mod, _ = module_of(tuple(segs[:-1]), mods)
                names[segs[-1]] = mod
    return names


def import_graph(src_dir):
    mods = crate_files(src_dir)
    srcs = {p: blank_test_modules(strip_comments_and_strings(open(f).read())) for p, f in mods.items()}
    reexp = root_reexports(srcs.get((), ""), mods)
    edges = {p: set() for p in mods}
    for me, src in srcs.items():
        paths = []
        for m in re.finditer(r"\buse\s+([^;]+);", src):
            paths += expand_use(m.group(1))
        paths += re.findall(r"\b((?:crate|super|self)(?:::\w+)+)", src)
        for p in paths:
            segs = [s.strip() for s in p.split("::") if s.strip()]
            if not segs:
                continue
            if segs[0] == "crate":
                abs_ = segs[1:]
            elif segs[0] == "super":
                base = list(me)
                if mods.get(me, "").endswith("mod.rs") or me == ():
                    pass
                while segs and segs[0] == "super":
                    base = base[:-1]
                    segs = segs[1:]
                abs_ = base + segs
            elif segs[0] == "self":
                abs_ = list(me) + segs[1:]
            else:
                # a path relative to the current module (e.g. `use decimator::X` in lib.rs)
                if tuple(list(me) + segs[:1]) in mods:
                    abs_ = list(me) + segs
                else:
                    continue
            target, rest = module_of(tuple(abs_), mods)
            if target == () and rest and rest[0] in reexp:
                target = reexp[rest[0]]
            if target != me and target != ():
                edges[me].add(target)
    return mods, edges


def sccs(nodes, edges):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return [c for c in out if len(c) > 1]


def long_functions(path, limit):
    src = blank_test_modules(strip_comments_and_strings(open(path).read()))
    found = []
    for m in re.finditer(r"\bfn\s+(\w+)", src):
        # the body's brace: the first `{` outside parentheses and brackets (a `;` there
        # first means a declaration without a body, e.g. in a trait)
        depth, open_at = 0, None
        for j in range(m.end(), len(src)):
            ch = src[j]
            if ch in "([":
                depth += 1
            elif ch in ")]":
                depth -= 1
            elif depth == 0 and ch == ";":
                break
            elif depth == 0 and ch == "{":
                open_at = j
                break
        if open_at is None:
            continue
        end = matching_brace(src, open_at)
        start_line = src.count("\n", 0, m.start()) + 1
        end_line = src.count("\n", 0, end) + 1
        if end_line - start_line + 1 > limit:
            found.append((m.group(1), start_line, end_line - start_line + 1))
    return found


def crates():
    res = [("sidm", os.path.join(ROOT, "src"))]
    cdir = os.path.join(ROOT, "crates")
    for c in sorted(os.listdir(cdir)):
        if os.path.isdir(os.path.join(cdir, c, "src")):
            res.append((c, os.path.join(cdir, c, "src")))
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--max-fn-lines", type=int, default=80)
    ap.add_argument("--quiet", action="store_true", help="print problems only")
    a = ap.parse_args()
    bad = 0
    for name, src_dir in crates():
        mods, edges = import_graph(src_dir)
        circles = sccs(list(mods), edges)
        if not a.quiet:
            n_edges = sum(len(e) for e in edges.values())
            print(f"{name}: {len(mods)} files, {n_edges} import edges, {len(circles)} circles")
        for c in circles:
            bad += 1
            names = sorted("::".join(p) or "lib" for p in c)
            print(f"  circle in {name}: {' <-> '.join(names)}")
            for p in sorted(c):
                inside = sorted("::".join(q) for q in edges[p] if q in c)
                print(f"    {'::'.join(p) or 'lib'} -> {', '.join(inside)}")
        for p, f in sorted(mods.items()):
            for fn, line, length in long_functions(f, a.max_fn_lines):
                bad += 1
                print(f"  long function: {os.path.relpath(f, ROOT)}:{line} {fn} ({length} lines)")
    print("house check:", "ok" if bad == 0 else f"{bad} problem(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
