#!/usr/bin/env bash
# The main job of grasplab at this stage: builds simrun (release) and runs the
# thesis's grasp-synthesis experiments (scenes/experiments/: Tables 5.3/5.5/5.7
# and the Ch. 7 block grasp), printing the table beside the thesis's values and
# writing every run to target/experiments.json.
# With arguments, evaluates a contacts file instead: `scripts/main.sh FILE` runs
# `simrun quality FILE` (e.g. tests/data/tetra_pf.json; `-` reads standard input).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ensure-deps.sh
cargo build --release --locked --bin simrun
if [ $# -eq 0 ]; then
  exec ./target/release/simrun experiments --json target/experiments.json
fi
exec ./target/release/simrun quality "$@"
