#!/usr/bin/env bash
# The Python bindings' overhead: sidm.simplify on a mesh's arrays vs the in-process Rust
# call, interleaved (Rust, Python, Rust, ...) ROUNDS times, each run the median of REPS.
#   bash python/bench/interleave.sh [MESH] [RATIO] [ROUNDS] [REPS] [PYTHON]
# Needs a release build (cargo build --release --example simplify_timing) and the package
# installed in PYTHON's environment (pip install ./python).
set -euo pipefail
cd "$(dirname "$0")/../.."
mesh=${1:-../shared/meshes/igea.obj}; ratio=${2:-0.1}; rounds=${3:-5}; reps=${4:-5}; py=${5:-python3}
cargo build --release --quiet --example simplify_timing
for _ in $(seq "$rounds"); do
  target/release/examples/simplify_timing "$mesh" "$ratio" "$reps"
  "$py" python/bench/simplify_timing.py "$mesh" "$ratio" "$reps"
done
