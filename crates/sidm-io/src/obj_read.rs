//! Wavefront OBJ reader (SPEC §1).
//!
//! A single pass over the text, one record per line:
//!
//! ```text
//! require UTF-8 (error: the line of the first invalid byte)
//! for each line (a token starting with '#' starts a comment):
//!     v x y z [w | r g b]   -> positions.push(xyz / w)     (finite, w != 0)
//!     vt u [v [w]]          -> uv_values.push(u, v)
//!     vn x y z              -> normal_values.push(xyz)
//!     f c0 c1 ... cn        -> c = v[/vt][/vn]; 1-based, negative = relative to the records
//!                              read so far, 0 invalid; fan (c0, ck, ck+1), k = 1..n-2;
//!                              each triangle gets the current material slot
//!     usemtl NAME           -> current slot = slot of NAME (new slots in first-use order)
//!     mtllib A.mtl [B.mtl]  -> libraries += names (as written, relative to the file)
//!     o NAME / g NAME       -> current group = group of NAME (new groups in first-use order)
//!     anything else (s, l, p, ...) -> ignored
//! every index < its record count (forward references are allowed), else error
//! materials = None without usemtl, else Materials { names, face, MaterialSource::Obj }
//! groups    = None without o / g,  else Groups { names, face }
//! colour    = Color(0) stream (3 channels, corners = the faces) when every v has r g b
//! ```
//!
//! Faces before the first `usemtl` of a file that has one go to a slot named `default`, and
//! faces before the first `o` / `g` to a group named `default`. `o` and `g` both start a
//! group (the last one read names the faces that follow; `g a b` keeps `a b`). The `.mtl`
//! files are not read: their names are kept for the writer. Vertex colours (`v x y z r g
//! b`, the common extension) are kept only when every `v` record has them, as a
//! [`sidm_mesh::Semantic::Color`] stream whose corners are the faces (per vertex).
//!
//! Why not tobj: with `single_index: false` tobj renumbers positions per model in order of
//! first use and drops unreferenced `v` records (bunny.obj comes out with 34,834 of its
//! 35,947 vertices), which breaks SPEC §1 "line k of a per-vertex output is the k-th `v`
//! record"; it also maps index 0 to "missing" and silently reuses the previous UV for a
//! corner without `vt`. This reader keeps positions in file order across all `o`/`g` groups
//! and is faster than tobj (see benches/load.rs). tobj remains the cross-check in tests.
//!
//! Attribute streams: a stream (UV or normal) is kept only when *every* face gives it for
//! every corner; if only some faces have `vt` (or `vn`) the stream is dropped with a note,
//! because inventing values would create false seams.
//!
//! Line numbers are not tracked on the fast path; on an error found after parsing (an index
//! past the end, or a validation error from [`sidm_mesh::clean`]) the text is parsed once
//! more with a [`LineMap`] to name the line.
//!
//! Files of at least 1 MB are cut after newlines into parts parsed in parallel: a first
//! parallel pass counts each part's `v`/`vt`/`vn` records (the base of its relative
//! indices), the parts are parsed with those bases and joined in order (streams by the
//! same "every face so far" rule; a part's faces before its first `o` / `g` take the group
//! current at the end of the parts before it). The result is the one pass's. A file with
//! `usemtl` or `mtllib`, or a part that fails, takes the one pass, which reports the first error with
//! its line (what the parts save: docs/decisions/144-own-obj-parser.md).

use crate::error::Failure;
use rayon::prelude::*;
use sidm_mesh::{Attribute, Encoding, Groups, MaterialSource, Materials, Mesh, Semantic, Wedges};
use std::collections::HashMap;

/// Where each record came from: `vertex[k]` is the 1-based line of the k-th `v` record,
/// `face[t]` the line of the `f` record that produced triangle `t`.
#[derive(Debug, Default, Clone)]
pub(crate) struct LineMap {
    pub vertex: Vec<u32>,
    pub face: Vec<u32>,
}

/// Whether an attribute stream is given by every face so far.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stream {
    /// No face read yet.
    Unknown,
    /// Every face so far has it on every corner.
    Present,
    /// No face so far has it.
    Absent,
    /// Some faces have it, some do not: dropped.
    Partial,
}

impl Stream {
    fn update(&mut self, has: bool) {
        *self = match (*self, has) {
            (Stream::Unknown, true) | (Stream::Present, true) => Stream::Present,
            (Stream::Unknown, false) | (Stream::Absent, false) => Stream::Absent,
            _ => Stream::Partial,
        };
    }
}

/// One face corner as written: 0-based indices, `u32::MAX` = not given.
#[derive(Debug, Clone, Copy)]
struct Corner {
    v: u32,
    vt: u32,
    vn: u32,
}

const MISSING: u32 = u32::MAX;

/// Parse OBJ bytes. Returns the raw mesh (not cleaned) and notes about what was dropped.
pub(crate) fn parse_obj(bytes: &[u8]) -> Result<(Mesh, Vec<String>), Failure> {
    let text = to_text(bytes)?;
    if text.trim().is_empty() {
        return Err(Failure::msg("file is empty"));
    }
    match parse_text(text, None) {
        Ok(r) => Ok(r),
        Err(Failure { line: None, message }) => {
            // found after the pass: parse again, this time tracking lines, to name the record
            let mut map = LineMap::default();
            match parse_text(text, Some(&mut map)) {
                Err(f) => Err(f),
                Ok(_) => Err(Failure::msg(message)),
            }
        }
        Err(f) => Err(f),
    }
}

/// The line map of an OBJ file (used to put a line on a [`sidm_mesh::MeshError`]).
pub(crate) fn line_map(bytes: &[u8]) -> Option<LineMap> {
    let text = to_text(bytes).ok()?;
    let mut map = LineMap::default();
    parse_text(text, Some(&mut map)).ok()?;
    Some(map)
}

/// The text of the file, without a leading byte-order mark.
fn to_text(bytes: &[u8]) -> Result<&str, Failure> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        Failure::at(line, format!("invalid UTF-8 at byte {at} (OBJ must be a UTF-8/ASCII text file)"))
    })?;
    Ok(text.strip_prefix('\u{feff}').unwrap_or(text))
}

struct Builder {
    /// `v`, `vt` and `vn` records before this part of the file (relative indices count
    /// them); zero for a whole file.
    base: [usize; 3],
    /// A whole file or its first part (no records before it).
    first: bool,
    positions: Vec<[f64; 3]>,
    uv_values: Vec<[f64; 2]>,
    normal_values: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    uv_corners: Vec<[u32; 3]>,
    normal_corners: Vec<[u32; 3]>,
    uv: Stream,
    normal: Stream,
    max_v: u32,
    max_vt: u32,
    max_vn: u32,
    short_faces: usize,
    /// Material slot names in first-use order, and the slot of each face.
    slots: Labels,
    face_slot: Vec<u32>,
    /// The slot of the last `usemtl` (None before the first one).
    current: Option<u32>,
    libraries: Vec<String>,
    /// Group names in first-use order, the group of each face (after `group_lead`), the
    /// group of the last `o` / `g` (None before the first one).
    groups: Labels,
    face_group: Vec<u32>,
    group: Option<u32>,
    /// Faces of this part before its first `o` / `g` (a part after the first: their group
    /// is the one current at the end of the parts before; a whole file: 0, they go to
    /// `default`).
    group_lead: usize,
    /// Vertex colours (`v x y z r g b`), and whether every `v` record so far has one.
    colors: Vec<[f64; 3]>,
    color: Stream,
}

/// Names numbered in first-use order (material slots, groups).
#[derive(Default)]
struct Labels {
    names: Vec<String>,
    index: HashMap<String, u32>,
}

impl Labels {
    /// The number of `name`, new or given before.
    fn slot(&mut self, name: &str) -> u32 {
        if let Some(&s) = self.index.get(name) {
            return s;
        }
        let s = self.names.len() as u32;
        self.names.push(name.to_owned());
        self.index.insert(name.to_owned(), s);
        s
    }
}

impl Builder {
    /// An empty part after `base` records, with room for about `guess` vertices.
    fn new(base: [usize; 3], first: bool, guess: usize) -> Self {
        Builder {
            base,
            first,
            positions: Vec::with_capacity(guess),
            uv_values: Vec::new(),
            normal_values: Vec::new(),
            faces: Vec::with_capacity(2 * guess),
            uv_corners: Vec::new(),
            normal_corners: Vec::new(),
            uv: Stream::Unknown,
            normal: Stream::Unknown,
            max_v: 0,
            max_vt: 0,
            max_vn: 0,
            short_faces: 0,
            slots: Labels::default(),
            face_slot: Vec::new(),
            current: None,
            libraries: Vec::new(),
            groups: Labels::default(),
            face_group: Vec::new(),
            group: None,
            group_lead: 0,
            colors: Vec::new(),
            color: Stream::Unknown,
        }
    }

    /// A `v` record: its position, and its colour while every `v` so far has one.
    #[inline]
    fn add_vertex(&mut self, p: [f64; 3], rgb: Option<[f64; 3]>) {
        self.positions.push(p);
        self.color.update(rgb.is_some());
        match rgb {
            Some(c) if self.color == Stream::Present => self.colors.push(c),
            _ if self.color == Stream::Partial => self.colors = Vec::new(),
            _ => {}
        }
    }

    /// A `usemtl NAME` record (the faces before the first one get slot 0, `default`).
    fn use_material(&mut self, name: &str) {
        if self.current.is_none() && !self.faces.is_empty() {
            self.slots.slot("default");
            self.face_slot.resize(self.faces.len(), 0);
        }
        self.current = Some(self.slots.slot(name));
    }

    /// An `mtllib A.mtl B.mtl` record (each library named once).
    fn add_libraries<'a>(&mut self, names: impl Iterator<Item = &'a str>) {
        for name in names {
            if !self.libraries.iter().any(|l| l == name) {
                self.libraries.push(name.to_owned());
            }
        }
    }

    /// An `o NAME` / `g NAME` record.
    fn start_group(&mut self, name: &str) {
        if self.group.is_none() && !self.faces.is_empty() {
            if self.first {
                // the faces so far: group 0, `default`
                let d = self.groups.slot("default");
                self.face_group.resize(self.faces.len(), d);
            } else {
                // a later part: their group is decided when the parts are joined
                self.group_lead = self.faces.len();
            }
        }
        self.group = Some(self.groups.slot(name));
    }
}

/// Files from this size on are parsed in parts in parallel when every record allows it.
const PARALLEL_MIN_BYTES: usize = 1 << 20;

fn parse_text(text: &str, mut lines: Option<&mut LineMap>) -> Result<(Mesh, Vec<String>), Failure> {
    if lines.is_none() && text.len() >= PARALLEL_MIN_BYTES && rayon::current_num_threads() > 1 {
        if let Some(b) = parse_parts(text) {
            return finish(b, None);
        }
    }
    let b = parse_records(text, [0; 3], true, lines.as_deref_mut())?;
    finish(b, lines.as_deref())
}

/// The whole-line parts of `text` parsed in parallel and joined in order: the same
/// records as one pass, since a part only needs the `v`/`vt`/`vn` counts before it (for
/// relative indices), counted first. `None` (parse in one pass) when a record carries
/// state across lines that this does not join (`usemtl`, `mtllib`), or when a part fails:
/// the one pass then reports the first error with its line.
fn parse_parts(text: &str) -> Option<Builder> {
    let parts = split_lines(text, 4 * rayon::current_num_threads());
    let counts: Vec<Option<[usize; 3]>> = parts.par_iter().map(|p| record_counts(p)).collect();
    let mut bases = Vec::with_capacity(parts.len());
    let mut base = [0usize; 3];
    for c in counts {
        let c = c?;
        bases.push(base);
        base = [base[0] + c[0], base[1] + c[1], base[2] + c[2]];
    }
    let built: Vec<Result<Builder, Failure>> = parts
        .par_iter()
        .zip(bases)
        .enumerate()
        .map(|(i, (p, base))| parse_records(p, base, i == 0, None))
        .collect();
    let mut built = built.into_iter();
    let mut b = built.next()?.ok()?;
    for part in built {
        join(&mut b, part.ok()?);
    }
    Some(b)
}

/// `text` cut after a newline into about `n` parts.
fn split_lines(text: &str, n: usize) -> Vec<&str> {
    let bytes = text.as_bytes();
    let step = text.len().div_ceil(n.max(1)).max(1);
    let mut parts = Vec::with_capacity(n);
    let mut start = 0;
    while start < text.len() {
        let mut end = (start + step).min(text.len());
        while end < text.len() && bytes[end - 1] != b'\n' {
            end += 1;
        }
        parts.push(&text[start..end]);
        start = end;
    }
    parts
}

/// `v`, `vt` and `vn` records of `text` (as the one pass counts them when it succeeds);
/// `None` for a record the parts cannot be joined across.
fn record_counts(text: &str) -> Option<[usize; 3]> {
    let mut c = [0usize; 3];
    for raw in text.split('\n') {
        match (Tokens { s: raw, i: 0 }).next() {
            Some("v") => c[0] += 1,
            Some("vt") => c[1] += 1,
            Some("vn") => c[2] += 1,
            Some("usemtl" | "mtllib") => return None,
            _ => {}
        }
    }
    Some(c)
}

/// Appends the next part's records to `b` (no material records in either).
fn join(b: &mut Builder, p: Builder) {
    let both = |a: Stream, c: Stream| match (a, c) {
        (Stream::Unknown, x) | (x, Stream::Unknown) => x,
        (x, y) if x == y => x,
        _ => Stream::Partial,
    };
    join_groups(b, &p);
    b.color = both(b.color, p.color);
    if b.color == Stream::Present {
        b.colors.extend(p.colors);
    } else {
        b.colors = Vec::new();
    }
    b.positions.extend(p.positions);
    b.uv_values.extend(p.uv_values);
    b.normal_values.extend(p.normal_values);
    b.faces.extend(p.faces);
    b.uv = both(b.uv, p.uv);
    b.normal = both(b.normal, p.normal);
    // As in add_face: a stream's corners are kept only while every face so far has it.
    if b.uv == Stream::Present {
        b.uv_corners.extend(p.uv_corners);
    } else {
        b.uv_corners = Vec::new();
    }
    if b.normal == Stream::Present {
        b.normal_corners.extend(p.normal_corners);
    } else {
        b.normal_corners = Vec::new();
    }
    b.max_v = b.max_v.max(p.max_v);
    b.max_vt = b.max_vt.max(p.max_vt);
    b.max_vn = b.max_vn.max(p.max_vn);
    b.short_faces += p.short_faces;
}

/// The groups of the next part `p` joined to `b` (before `b` takes `p`'s faces): `p`'s faces
/// before its first `o` / `g` are in `b`'s current group, as one pass would have them.
fn join_groups(b: &mut Builder, p: &Builder) {
    let before = b.faces.len();
    let lead = if p.group.is_some() { p.group_lead } else { p.faces.len() };
    match b.group {
        Some(g) => b.face_group.extend(std::iter::repeat_n(g, lead)),
        None if p.group.is_some() && before + lead > 0 => {
            let d = b.groups.slot("default");
            b.face_group.resize(before + lead, d);
        }
        None => {}
    }
    if p.group.is_some() {
        let remap: Vec<u32> = p.groups.names.iter().map(|n| b.groups.slot(n)).collect();
        b.face_group.extend(p.face_group.iter().map(|&g| remap[g as usize]));
        b.group = p.group.map(|g| remap[g as usize]);
    }
}

/// The records of `text` (a whole file, or whole lines after `base` records).
fn parse_records(
    text: &str,
    base: [usize; 3],
    first: bool,
    mut lines: Option<&mut LineMap>,
) -> Result<Builder, Failure> {
    // a rough guess that avoids most reallocations: ~30 bytes per v line, ~2 faces per vertex
    let mut b = Builder::new(base, first, text.len() / 90);
    let mut corners: Vec<Corner> = Vec::with_capacity(8);
    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let at = |m: String| Failure::at(line_no, m);
        let mut tok = Tokens { s: raw, i: 0 };
        let Some(key) = tok.next() else { continue };
        match key {
            "v" => {
                let (p, rgb) = parse_position(&mut tok).map_err(at)?;
                b.add_vertex(p, rgb);
                if let Some(map) = lines.as_deref_mut() {
                    map.vertex.push(line_no as u32);
                }
            }
            "vt" => b.uv_values.push(parse_uv(&mut tok).map_err(at)?),
            "vn" => b.normal_values.push(parse_normal(&mut tok).map_err(at)?),
            "f" => {
                corners.clear();
                for s in tok {
                    corners.push(parse_corner(s, &b).map_err(at)?);
                }
                if corners.len() < 3 {
                    b.short_faces += 1;
                    continue;
                }
                add_face(&mut b, &corners);
                if let Some(map) = lines.as_deref_mut() {
                    map.face.resize(b.faces.len(), line_no as u32);
                }
            }
            "usemtl" => b.use_material(&tok.collect::<Vec<_>>().join(" ")),
            "mtllib" => b.add_libraries(tok),
            "o" | "g" => b.start_group(&tok.collect::<Vec<_>>().join(" ")),
            _ => {}
        }
    }
    Ok(b)
}

/// The texture coordinate of a `vt` record (u [v [w]]; w is dropped).
#[inline]
fn parse_uv(tok: &mut Tokens<'_>) -> Result<[f64; 2], String> {
    let mut t = [0.0f64; 2];
    let mut n = 0;
    for (k, s) in tok.by_ref().take(3).enumerate() {
        let x = number(s, "vt")?;
        if k < 2 {
            t[k] = x;
        }
        n += 1;
    }
    if n == 0 {
        return Err("vt record without a coordinate".into());
    }
    if !(t[0].is_finite() && t[1].is_finite()) {
        return Err("texture coordinate is not finite".into());
    }
    Ok(t)
}

/// The normal of a `vn` record.
#[inline]
fn parse_normal(tok: &mut Tokens<'_>) -> Result<[f64; 3], String> {
    let mut v = [0.0f64; 3];
    for x in v.iter_mut() {
        let s = tok.next().ok_or("vn record needs 3 coordinates")?;
        *x = number(s, "vn")?;
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err("normal is not finite".into());
    }
    Ok(v)
}

/// The mesh of a whole file's records.
fn finish(b: Builder, lines: Option<&LineMap>) -> Result<(Mesh, Vec<String>), Failure> {
    if b.positions.is_empty() {
        return Err(Failure::msg("no v records (not a mesh)"));
    }
    check_ranges(&b, lines)?;

    let mut notes = Vec::new();
    if b.short_faces > 0 {
        notes.push(format!("{} f records with fewer than 3 corners ignored", b.short_faces));
    }
    let uv = match b.uv {
        Stream::Present => Some(Wedges { values: b.uv_values, corners: b.uv_corners }),
        Stream::Partial => {
            notes.push("UVs dropped: only some faces have vt indices".into());
            None
        }
        _ => None,
    };
    let normals = match b.normal {
        Stream::Present => Some(Wedges { values: b.normal_values, corners: b.normal_corners }),
        Stream::Partial => {
            notes.push("normals dropped: only some faces have vn indices".into());
            None
        }
        _ => None,
    };
    let materials = b.current.map(|_| Materials {
        names: b.slots.names,
        face: b.face_slot,
        source: MaterialSource::Obj { libraries: b.libraries },
    });
    let groups = b.group.map(|_| Groups { names: b.groups.names, face: b.face_group });
    let mut extra = Vec::new();
    match b.color {
        Stream::Present => extra.push(Attribute {
            semantic: Semantic::Color(0),
            encoding: Encoding::F32,
            dim: 3,
            values: b.colors.into_iter().flatten().collect(),
            corners: b.faces.clone(),
        }),
        Stream::Partial => notes.push("vertex colours dropped: only some v records have r g b".into()),
        _ => {}
    }
    let mesh = Mesh { positions: b.positions, faces: b.faces, uv, normals, materials, groups, extra };
    Ok((mesh, notes))
}

fn add_face(b: &mut Builder, corners: &[Corner]) {
    let has_vt = corners.iter().all(|c| c.vt != MISSING);
    let has_vn = corners.iter().all(|c| c.vn != MISSING);
    b.uv.update(has_vt);
    b.normal.update(has_vn);
    if b.uv == Stream::Partial {
        b.uv_corners = Vec::new();
    }
    if b.normal == Stream::Partial {
        b.normal_corners = Vec::new();
    }
    if let Some(slot) = b.current {
        b.face_slot.extend(std::iter::repeat_n(slot, corners.len() - 2));
    }
    if let Some(g) = b.group {
        b.face_group.extend(std::iter::repeat_n(g, corners.len() - 2));
    }
    let c0 = corners[0];
    for k in 1..corners.len() - 1 {
        let (c1, c2) = (corners[k], corners[k + 1]);
        b.faces.push([c0.v, c1.v, c2.v]);
        if b.uv == Stream::Present {
            b.uv_corners.push([c0.vt, c1.vt, c2.vt]);
        }
        if b.normal == Stream::Present {
            b.normal_corners.push([c0.vn, c1.vn, c2.vn]);
        }
    }
    for c in corners {
        b.max_v = b.max_v.max(c.v);
        if c.vt != MISSING {
            b.max_vt = b.max_vt.max(c.vt);
        }
        if c.vn != MISSING {
            b.max_vn = b.max_vn.max(c.vn);
        }
    }
}

/// Every index must name an existing record (positive indices may point forward).
fn check_ranges(b: &Builder, lines: Option<&LineMap>) -> Result<(), Failure> {
    let v_bad = !b.faces.is_empty() && b.max_v as usize >= b.positions.len();
    let vt_bad = b.uv == Stream::Present && b.max_vt as usize >= b.uv_values.len();
    let vn_bad = b.normal == Stream::Present && b.max_vn as usize >= b.normal_values.len();
    if !(v_bad || vt_bad || vn_bad) {
        return Ok(());
    }
    let check = |name: &str, corners: &[[u32; 3]], count: usize| -> Result<(), Failure> {
        for (t, c) in corners.iter().enumerate() {
            if let Some(&i) = c.iter().find(|&&i| i as usize >= count) {
                let message = format!(
                    "face refers to {name} {} but the file has only {count} {name} records",
                    i as u64 + 1
                );
                return Err(Failure { line: lines.map(|m| m.face[t] as usize), message });
            }
        }
        Ok(())
    };
    check("v", &b.faces, b.positions.len())?;
    if b.uv == Stream::Present {
        check("vt", &b.uv_corners, b.uv_values.len())?;
    }
    if b.normal == Stream::Present {
        check("vn", &b.normal_corners, b.normal_values.len())?;
    }
    Ok(())
}

/// The position of a `v` record and its colour (`v x y z r g b`), if it has one.
fn parse_position(tok: &mut Tokens<'_>) -> Result<([f64; 3], Option<[f64; 3]>), String> {
    let mut p = [0.0f64; 3];
    for x in p.iter_mut() {
        let s = tok.next().ok_or("v record needs 3 coordinates")?;
        *x = number(s, "v")?;
    }
    // optional: w (one value) or a colour (three values)
    let extra: [Option<&str>; 3] = [tok.next(), tok.next(), tok.next()];
    let mut rgb = None;
    if let [Some(r), Some(g), Some(b)] = extra {
        let c = [number(r, "v")?, number(g, "v")?, number(b, "v")?];
        if !c.iter().all(|x| x.is_finite()) {
            return Err("vertex colour is not finite".into());
        }
        rgb = Some(c);
    }
    if let (Some(w), None) = (extra[0], extra[1]) {
        let w = number(w, "v")?;
        if w == 0.0 || !w.is_finite() {
            return Err(format!("vertex weight w = {w} is invalid"));
        }
        if w != 1.0 {
            for x in p.iter_mut() {
                *x /= w;
            }
        }
    }
    if let Some(x) = p.iter().find(|x| !x.is_finite()) {
        let what = if x.is_nan() { "NaN" } else { "inf" };
        return Err(format!("vertex has a non-finite coordinate ({what})"));
    }
    Ok((p, rgb))
}

/// Whitespace-separated tokens of one line (a leaner `split_ascii_whitespace`); a token
/// starting with `#` starts a comment that ends the line.
struct Tokens<'a> {
    s: &'a str,
    i: usize,
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a str;
    #[inline]
    fn next(&mut self) -> Option<&'a str> {
        let b = self.s.as_bytes();
        let mut i = self.i;
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == b.len() {
            self.i = i;
            return None;
        }
        if b[i] == b'#' {
            // a comment runs to the end of the line
            self.i = b.len();
            return None;
        }
        let start = i;
        while i < b.len() && !b[i].is_ascii_whitespace() {
            i += 1;
        }
        self.i = i;
        Some(&self.s[start..i])
    }
}

fn number(s: &str, record: &str) -> Result<f64, String> {
    s.parse::<f64>().map_err(|_| format!("cannot parse '{s}' as a number in a {record} record"))
}

fn parse_corner(s: &str, b: &Builder) -> Result<Corner, String> {
    // split at '/' by hand: v, v/vt, v//vn, v/vt/vn
    let mut fields = ["", "", ""];
    let (mut n, mut start) = (0, 0);
    for (i, &c) in s.as_bytes().iter().enumerate() {
        if c == b'/' {
            if n == 2 {
                return Err(format!("face corner '{s}' has more than three indices"));
            }
            fields[n] = &s[start..i];
            n += 1;
            start = i + 1;
        }
    }
    fields[n] = &s[start..];
    let v = resolve(fields[0], b.base[0] + b.positions.len(), "v", s)?;
    let vt = match fields[1] {
        "" => MISSING,
        t => resolve(t, b.base[1] + b.uv_values.len(), "vt", s)?,
    };
    let vn = match fields[2] {
        "" => MISSING,
        t => resolve(t, b.base[2] + b.normal_values.len(), "vn", s)?,
    };
    Ok(Corner { v, vt, vn })
}

/// 1-based (or negative, relative to the `count` records read so far) to 0-based.
fn resolve(t: &str, count: usize, name: &str, corner: &str) -> Result<u32, String> {
    let i: i64 =
        parse_int(t).ok_or_else(|| format!("cannot parse face corner '{corner}': '{t}' is not an index"))?;
    let r = match i {
        0 => {
            return Err(format!("face corner '{corner}': {name} index 0 is invalid (OBJ indices start at 1)"))
        }
        i if i > 0 => i - 1,
        i => {
            let r = count as i64 + i;
            if r < 0 {
                return Err(format!(
                    "face corner '{corner}': relative {name} index {i} points before the first {name} record ({count} read so far)"
                ));
            }
            r
        }
    };
    if r >= MISSING as i64 {
        return Err(format!("face corner '{corner}': {name} index {i} is too large"));
    }
    Ok(r as u32)
}

/// A decimal integer with optional sign; `None` on anything else (or beyond 18 digits).
#[inline]
fn parse_int(t: &str) -> Option<i64> {
    let b = t.as_bytes();
    let (neg, digits) = match b.first()? {
        b'-' => (true, &b[1..]),
        b'+' => (false, &b[1..]),
        _ => (false, b),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut x: i64 = 0;
    for &d in digits {
        let d = d.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        x = x * 10 + d as i64;
    }
    Some(if neg { -x } else { x })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Mesh, Failure> {
        parse_obj(s.as_bytes()).map(|(m, _)| m)
    }

    #[test]
    fn fan_negative_indices_and_wedges() {
        let m = parse(
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
             f 1/1/1 2/2/1 3/3/1 4/4/1\nf -4/-4/-1 -2/-2/-1 -1/-1/-1\n",
        )
        .unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
        let uv = m.uv.unwrap();
        assert_eq!(uv.corners, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
        assert_eq!(uv.values[2], [1.0, 1.0]);
        assert_eq!(m.normals.unwrap().corners, vec![[0, 0, 0]; 3]);
    }

    #[test]
    fn positions_keep_file_order_across_groups_and_unreferenced() {
        let m =
            parse("o a\nv 0 0 0\nv 9 9 9\nv 1 0 0\no b\nv 0 1 0\nf 4 3 1\ng c\nv 2 2 2\nf 5 1 3\n").unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.positions[1], [9.0, 9.0, 9.0]);
        assert_eq!(m.faces, vec![[3, 2, 0], [4, 0, 2]]);
    }

    #[test]
    fn crlf_and_byte_order_mark() {
        let m = parse("\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0 # c\r\nf 1 2 3\r\n").unwrap();
        assert_eq!(m.positions.len(), 3);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
    }

    #[test]
    fn w_divides_and_a_partial_colour_is_dropped() {
        let (m, notes) = parse_obj(b"v 2 4 6 2\nv 1 2 3 0.5 0.5 0.5\nv 0 0 1\nf 1 2 3\n").unwrap();
        assert_eq!(m.positions[0], [1.0, 2.0, 3.0]);
        assert_eq!(m.positions[1], [1.0, 2.0, 3.0]);
        assert!(m.extra.is_empty());
        assert_eq!(notes, vec!["vertex colours dropped: only some v records have r g b".to_string()]);
    }

    #[test]
    fn vertex_colours_are_a_per_vertex_stream() {
        let m = parse("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 1 1 0 0.5 0.5 0.5\nf 1 2 3\nf 2 4 3\n")
            .unwrap();
        let c = m.attribute(&Semantic::Color(0)).expect("a colour stream");
        assert_eq!((c.dim, c.encoding, c.len()), (3, Encoding::F32, 4));
        assert_eq!(c.corners, m.faces);
        assert_eq!(c.corner(1, 1), &[0.5, 0.5, 0.5]);
        assert!(parse("v 0 0 0 1 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").is_err());
    }

    #[test]
    fn o_and_g_records_are_groups() {
        let m = parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\no body\nf 2 4 3\ng a b\nf 1 2 4 3\ng body\nf 1 3 4\n",
        )
        .unwrap();
        let g = m.groups.expect("groups");
        assert_eq!(g.names, vec!["default".to_string(), "body".into(), "a b".into()]);
        assert_eq!(g.face, vec![0, 1, 2, 2, 1]);
        assert!(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap().groups.is_none());
    }

    #[test]
    fn partial_uv_stream_is_dropped_with_a_note() {
        let (m, notes) = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1 3 2\n").unwrap();
        assert!(m.uv.is_none());
        assert_eq!(m.faces.len(), 2);
        assert!(notes.iter().any(|n| n.contains("UVs dropped")), "{notes:?}");
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("non-finite coordinate (NaN)"), "{}", e.message);
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n").unwrap_err();
        assert_eq!(e.line, Some(4));
        assert!(e.message.contains("index 0 is invalid"), "{}", e.message);
        // an out-of-range index is found after the pass and located by the second pass
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# c\nf 1 2 3 7\n").unwrap_err();
        assert_eq!(e.line, Some(6));
        assert!(e.message.contains("v 7"), "{}", e.message);
        let e = parse("v 0 0 0\nf -2 1 1\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n").unwrap_err();
        assert_eq!(e.line, Some(4));
        let e = parse("v 0 0\n").unwrap_err();
        assert_eq!(e.line, Some(1));
        let e = parse_obj(b"v 0 0 0\n# caf\xe9\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.message.contains("UTF-8"));
        let e = parse(" \n\n").unwrap_err();
        assert_eq!(e.message, "file is empty");
    }

    #[test]
    fn line_map_counts_triangles_per_polygon() {
        let map = line_map(b"v 0 0 0\nv 1 0 0\n\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 3\n").unwrap();
        assert_eq!(map.vertex, vec![1, 2, 4, 5]);
        assert_eq!(map.face, vec![6, 6, 7]);
    }

    /// One pass over the whole text (what the parallel parts must reproduce).
    fn one_pass(text: &str) -> Result<(Mesh, Vec<String>), Failure> {
        finish(parse_records(text, [0; 3], true, None)?, None)
    }

    /// A file above `PARALLEL_MIN_BYTES`: positions, UVs and normals interleaved with
    /// quads and triangles using absolute and relative indices, comments, CRLF lines;
    /// `tail` is appended (a record that changes the result late in the file).
    fn big_obj(tail: &str) -> String {
        let mut t = String::from("# generated\r\n");
        let mut k = 0usize;
        while t.len() < PARALLEL_MIN_BYTES + 200_000 {
            let (x, y) = ((k % 97) as f64 * 0.37, (k / 97) as f64 * 0.11);
            t += &format!("v {x} {y} {}\nv {} {y} 0.5\nv {x} {} 1 # c\r\n", x * y, x + 1.0, y + 1.0);
            t += &format!("vt {} {}\nvt 0.5 0.5\nvn 0 0 1\n", x / 40.0, y / 40.0);
            let n = 3 * k + 1;
            t += &format!("f {n}/1/1 {}/{}/1 -1/-1/-1\n", n + 1, 2 * k + 1);
            if k > 0 {
                t += &format!("f -4/-3/-2 -3/-2/-1 -2/-1/-1 {}/2/{}\n", n, k + 1);
            }
            k += 1;
        }
        t + tail
    }

    #[test]
    fn parallel_parts_give_the_one_pass_result() {
        for tail in
            ["", "f 1 2 3\n", "f 1/1 2/2 3/3\n", "v 1 2\n", "f 1 2 999999999\n", "f -1 -2 -99999999\n"]
        {
            let text = big_obj(tail);
            assert!(split_lines(&text, 8).len() > 1);
            let parts = parse_parts(&text);
            let whole = one_pass(&text);
            match (&whole, parts) {
                // The tail fails: the parts give up and the one pass reports it with its line.
                (Err(_), None) => {}
                (Err(e), Some(b)) => {
                    // A range error is only found after joining: the same one.
                    let e2 = check_ranges(&b, None).expect_err("the joined parts fail the range check too");
                    assert_eq!(e.message, e2.message, "tail {tail:?}");
                }
                (Ok(w), Some(b)) => {
                    // The joined parts themselves (parse_text takes them only with > 1 thread).
                    let p = finish(b, None).unwrap();
                    assert_eq!(w.0, p.0, "tail {tail:?}");
                    assert_eq!(w.1, p.1, "tail {tail:?}");
                }
                (Ok(_), None) => panic!("tail {tail:?}: the parts failed where one pass did not"),
            }
            let a = parse_text(&text, None).map(|r| r.0);
            let b = whole.map(|r| r.0);
            assert_eq!(a.as_ref().map_err(|e| &e.message), b.as_ref().map_err(|e| &e.message));
        }
        let in_parts = |text: &str| finish(parse_parts(text).expect("parsed in parts"), None).unwrap();
        let m = in_parts(&big_obj("")).0;
        assert!(m.uv.is_some() && m.normals.is_some() && m.faces.len() > 20_000);
        // A dropped stream (one face without vt, near the end) is dropped in parts too.
        let m = in_parts(&big_obj("f 1//1 2//1 3//1\n"));
        assert!(m.0.uv.is_none() && m.0.normals.is_some());
        assert_eq!(m.1, vec!["UVs dropped: only some faces have vt indices".to_string()]);
    }

    /// A big file with groups starting late, in the middle of parts and repeated, and
    /// colours on every vertex: the parts give the one pass's groups and colours.
    #[test]
    fn parallel_parts_give_the_one_pass_groups_and_colours() {
        let mut text = String::new();
        let mut k = 0usize;
        while text.len() < PARALLEL_MIN_BYTES + 300_000 {
            let x = k as f64 * 0.01;
            text +=
                &format!("v {x} 0 0 0.1 0.2 {}\nv {x} 1 0 1 1 1\nv {x} 0 1 0 0 0\n", (k % 7) as f64 / 7.0);
            text += &format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3);
            match k {
                5000 => text += "o late start\n",
                9000 | 20000 => text += "g second\n",
                15000 => text += "g late start\n",
                _ => {}
            }
            k += 1;
        }
        let parts = finish(parse_parts(&text).expect("parsed in parts"), None).unwrap();
        let whole = one_pass(&text).unwrap();
        assert_eq!(parts.0, whole.0);
        let g = whole.0.groups.as_ref().unwrap();
        assert_eq!(g.names, vec!["default".to_string(), "late start".into(), "second".into()]);
        assert_eq!(whole.0.extra.len(), 1);
        // without any group record: no groups, in parts too
        let plain = big_obj("");
        assert!(finish(parse_parts(&plain).unwrap(), None).unwrap().0.groups.is_none());
    }

    #[test]
    fn material_records_take_the_one_pass() {
        let text = big_obj("usemtl red\nf 1 2 3\n");
        assert!(parse_parts(&text).is_none());
        let m = parse_text(&text, None).unwrap().0;
        assert_eq!(m.materials.unwrap().names, vec!["default".to_string(), "red".to_string()]);
    }
}
