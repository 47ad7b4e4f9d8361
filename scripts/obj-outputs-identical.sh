#!/usr/bin/env bash
# Are two sidm binaries' outputs on the nine shared OBJ meshes byte for byte the same?
# (issue 20: the OBJ/PLY reader and writer changes must not alter them.)
#
#   scripts/obj-outputs-identical.sh SIDM_A SIDM_B [OUT_DIR]
#
# Per mesh: simplify --ratio 0.5 to .obj and .ply, --ratio 0.1 to .obj and .glb (the merged
# glTF writer); prints one line per output (same / DIFFERENT) and exits 1 if any differs.
set -euo pipefail
a=$1
b=$2
out=${3:-$(mktemp -d)}
meshes="$(cd "$(dirname "$0")/.." && pwd)/../shared/meshes"
mkdir -p "$out/a" "$out/b"
status=0
for m in spot fandisk human_neutral mountain bunny nefertiti sheen_cloth igea dragon; do
  src="$meshes/$m.obj"
  [ -f "$src" ] || { echo "skipping $m: $src not found"; continue; }
  for job in "0.5 obj" "0.5 ply" "0.1 obj" "0.1 glb"; do
    set -- $job
    name="${m}_$1.$2"
    for side in a b; do
      bin=$a
      [ $side = b ] && bin=$b
      RAYON_NUM_THREADS=2 "$bin" simplify "$src" "$out/$side/$name" --ratio "$1" --quiet
    done
    if cmp -s "$out/a/$name" "$out/b/$name"; then
      echo "same       $name ($(stat -c %s "$out/a/$name") bytes)"
    else
      echo "DIFFERENT  $name"
      status=1
    fi
  done
done
exit $status
