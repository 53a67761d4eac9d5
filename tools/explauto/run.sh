#!/usr/bin/env bash
# explauto 1.4.0 side by side with goalbabble on explauto's 50-joint arm (docs/results.md,
# "explauto's 50-joint arm"). Installs explauto and its pinned dependencies from PyPI into
# target/explauto-venv (Python 3.11), writes goalbabble's explauto50 test targets, and runs
# explauto's nearest-neighbour goal babbling for each seed given (default 1–5):
#   tools/explauto/run.sh [SEED…]
# Optional: MODEL=WNN (explauto's weighted nearest neighbours) SAMPLES=1000.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv=target/explauto-venv
if [ ! -x "$venv/bin/python" ]; then
  python3.11 -m venv "$venv"
  "$venv/bin/pip" install -q wheel "setuptools==57.5.0" "numpy==1.23.5" "scipy==1.10.1" \
    "scikit-learn==1.2.2" "matplotlib==3.7.5"
  "$venv/bin/pip" install -q --no-build-isolation --no-deps "explauto==1.4.0"
fi
out=target/explauto-targets
rm -rf "$out"
cargo run --release -q -- run --preset explauto50 --set schedule.epochs=1 --out "$out" -q
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3 4 5)
for seed in "${seeds[@]}"; do
  "$venv/bin/python" tools/explauto/side_by_side.py "${MODEL:-nearest_neighbor}" "$seed" \
    "$out/test_targets.csv" "${SAMPLES:-10000}"
done
