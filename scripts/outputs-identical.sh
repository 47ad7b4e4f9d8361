#!/usr/bin/env bash
# Are two sidm binaries' outputs on the nine shared meshes byte for byte the same? (issue 23:
# the house-keeping refactors must not change a single output byte.)
#
#   scripts/outputs-identical.sh SIDM_A SIDM_B [OUT_DIR]
#
# Per mesh: `simplify --ratio 0.5` to .obj and .ply, `--ratio 0.1` to .glb, `simplify
# --budget 0.05` (mesh and report), `saliency` (text), `compare --json --geometric` of the
# source against the 10 % output, `lod --budgets 0.02,0.05 --format glb` (every level, the
# MSFT_lod file and the summary JSON). Reports and summaries are compared with their
# `time_ms` objects removed (wall-clock times differ between any two runs) and the output
# folder's name replaced; IGNORE_KEYS="k1 k2" drops those keys too (a key one side adds on
# purpose, e.g. IGNORE_KEYS=frozen between 1441d47 and issue 23's report); REUSE_A=1 keeps
# side a's outputs from an earlier run into the same OUT_DIR. Prints one line
# per output (same / DIFFERENT) and exits 1 if any differs. Two threads, as the CLI's
# determinism tests show the thread count does not matter.
set -euo pipefail
a=$1
b=$2
out=${3:-$(mktemp -d)}
meshes="$(cd "$(dirname "$0")/.." && pwd)/../shared/meshes"
only=${MESHES:-spot fandisk human_neutral mountain bunny nefertiti sheen_cloth igea dragon}
export RAYON_NUM_THREADS=2
status=0

# A JSON file without its time_ms objects and with its side's folder named OUT, keys sorted.
untimed() {
  python3 "$(dirname "$0")/untimed-json.py" "$1" "$2" ${IGNORE_KEYS:-}
}

same() {
  local name=$1 x=$out/a/$1 y=$out/b/$1
  case $name in
    *.json) if [ "$(untimed "$x" "$out/a")" = "$(untimed "$y" "$out/b")" ]; then echo "same       $name (times aside)"; return; fi ;;
    *) if cmp -s "$x" "$y"; then echo "same       $name ($(stat -c %s "$x") bytes)"; return; fi ;;
  esac
  echo "DIFFERENT  $name"
  status=1
}

for m in $only; do
  src="$meshes/$m.obj"
  [ -f "$src" ] || { echo "skipping $m: $src not found"; continue; }
  for side in a b; do
    bin=$a
    [ $side = b ] && bin=$b
    d=$out/$side
    # REUSE_A=1: keep side a's outputs of an earlier run into the same OUT_DIR
    [ $side = a ] && [ "${REUSE_A:-0}" = 1 ] && [ -f "$d/${m}_lod/${m}_lod.json" ] && continue
    mkdir -p "$d/${m}_lod"
    "$bin" simplify "$src" "$d/${m}_0.5.obj" --ratio 0.5 --quiet
    "$bin" simplify "$src" "$d/${m}_0.5.ply" --ratio 0.5 --quiet
    "$bin" simplify "$src" "$d/${m}_0.1.glb" --ratio 0.1 --quiet
    "$bin" simplify "$src" "$d/${m}_0.1.obj" --ratio 0.1 --quiet
    "$bin" simplify "$src" "$d/${m}_budget.obj" --budget 0.05 --report "$d/${m}_budget.json" --quiet
    "$bin" saliency "$src" --out "$d/${m}_saliency.txt"
    "$bin" compare "$src" "$d/${m}_0.1.obj" --json --geometric > "$d/${m}_compare.json"
    "$bin" lod "$src" --budgets 0.02,0.05 --out-dir "$d/${m}_lod" --format glb --quiet
  done
  for f in "${m}_0.5.obj" "${m}_0.5.ply" "${m}_0.1.glb" "${m}_0.1.obj" "${m}_budget.obj" \
    "${m}_budget.json" "${m}_saliency.txt" "${m}_compare.json"; do
    same "$f"
  done
  for f in $(cd "$out/a" && ls "${m}_lod"); do
    same "${m}_lod/$f"
  done
done
exit $status
