#!/usr/bin/env bash
# Are two sidm binaries' outputs on the shared glTF/OBJ assets byte for byte the same?
# (issue 23: the sidm-io / scene refactors must not change a single output byte.)
#
#   scripts/assets-identical.sh SIDM_A SIDM_B [OUT_DIR]
#
# Per file of ../shared/assets (glb, gltf, obj), output in the input's format (an OBJ
# input's compressed output is a .glb): `simplify --ratio 0.5` and `--ratio 0.1`,
# `simplify --budget 0.05` (mesh and report), `lod --budgets 0.02,0.05` with `--format glb`
# and `--format gltf` (every level, the MSFT_lod file, the summary JSON), `simplify
# --compress --ratio 0.5`; and the flattened reader: `simplify --ratio 0.5` to .obj and
# .ply, `info`, `compare --json --geometric` of the input against its 10 % output. Each
# command's exit code and stderr are compared too (an input a command refuses must be
# refused the same way). Reports and summaries are compared with their `time_ms` objects
# removed and the output folder's name replaced. ASSETS="a.glb b.obj" picks files;
# REUSE_A=1 keeps side a's outputs of an earlier run into the same OUT_DIR. Prints one
# line per output (same / DIFFERENT) and exits 1 if any differs.
set -euo pipefail
a=$1
b=$2
out=${3:-$(mktemp -d)}
assets="$(cd "$(dirname "$0")/.." && pwd)/../shared/assets"
only=${ASSETS:-$(cd "$assets" && ls *.glb *.gltf *.obj)}
export RAYON_NUM_THREADS=2
status=0

# A JSON file without its time_ms objects and with its side's folder named OUT, keys sorted.
untimed() {
  python3 "$(dirname "$0")/untimed-json.py" "$1" "$2"
}

# Run one command of side $side, keeping its exit code and stderr (folder named OUT) as $d/$tag.rc.
run() {
  local tag=$1
  shift
  local rc=0
  "$@" > "$d/$tag.stdout" 2> "$d/$tag.stderr" || rc=$?
  echo "$rc" > "$d/$tag.rc"
  sed -i "s|$d|OUT|g; s|$bin|SIDM|g" "$d/$tag.stderr"
}

for f in $only; do
  src="$assets/$f"
  [ -f "$src" ] || { echo "skipping $f: $src not found"; continue; }
  stem=${f%.*}
  ext=${f##*.}
  cext=$ext
  [ "$ext" = obj ] && cext=glb
  for side in a b; do
    bin=$a
    [ $side = b ] && bin=$b
    d=$out/$side/$stem.$ext
    [ $side = a ] && [ "${REUSE_A:-0}" = 1 ] && [ -f "$d/done" ] && continue
    rm -rf "$d"
    mkdir -p "$d/lod_glb" "$d/lod_gltf"
    run r05 "$bin" simplify "$src" "$d/r05.$ext" --ratio 0.5 --quiet
    run r01 "$bin" simplify "$src" "$d/r01.$ext" --ratio 0.1 --quiet
    run budget "$bin" simplify "$src" "$d/budget.$ext" --budget 0.05 --report "$d/budget.json" --quiet
    run lod_glb "$bin" lod "$src" --budgets 0.02,0.05 --out-dir "$d/lod_glb" --format glb --quiet
    run lod_gltf "$bin" lod "$src" --budgets 0.02,0.05 --out-dir "$d/lod_gltf" --format gltf --quiet
    run compress "$bin" simplify "$src" "$d/compress.$cext" --ratio 0.5 --compress --quiet
    run flat_obj "$bin" simplify "$src" "$d/flat.obj" --ratio 0.5 --quiet
    run flat_ply "$bin" simplify "$src" "$d/flat.ply" --ratio 0.5 --quiet
    run flat_r01 "$bin" simplify "$src" "$d/flat_r01.obj" --ratio 0.1 --quiet
    run info "$bin" info "$src"
    run compare "$bin" compare "$src" "$d/flat_r01.obj" --json --geometric
    touch "$d/done"
  done
  for x in $(cd "$out/a/$stem.$ext" && find . -type f ! -name done | sort); do
    x=${x#./}
    p=$out/a/$stem.$ext/$x
    q=$out/b/$stem.$ext/$x
    if [ ! -f "$q" ]; then
      echo "DIFFERENT  $f/$x (missing on side b)"
      status=1
      continue
    fi
    case $x in
      *.json) if [ "$(untimed "$p" "$out/a/$stem.$ext")" = "$(untimed "$q" "$out/b/$stem.$ext")" ]; then
          echo "same       $f/$x (times aside)"
          continue
        fi ;;
      *.stdout) if [ "$(sed "s|$out/a|OUT|g" "$p")" = "$(sed "s|$out/b|OUT|g" "$q")" ]; then
          echo "same       $f/$x ($(stat -c %s "$p") bytes)"
          continue
        fi ;;
      *) if cmp -s "$p" "$q"; then
          echo "same       $f/$x ($(stat -c %s "$p") bytes)"
          continue
        fi ;;
    esac
    echo "DIFFERENT  $f/$x"
    status=1
  done
  extra=$(cd "$out/b/$stem.$ext" && find . -type f ! -name done | sort | while read -r x; do [ -f "$out/a/$stem.$ext/$x" ] || echo "$x"; done)
  [ -z "$extra" ] || { echo "DIFFERENT  $f: only on side b: $extra"; status=1; }
done
exit $status
