#!/usr/bin/env bash
# The main job of grasplab at this stage: builds simrun (release) and evaluates the
# shipped grasp tests/data/tetra_pf.json (force closure, ε, volume) as JSON.
# Extra arguments go to `simrun quality` (e.g. a different contacts file).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ensure-deps.sh
cargo build --release --locked --bin simrun
if [ $# -eq 0 ]; then
  set -- tests/data/tetra_pf.json --pretty
fi
exec ./target/release/simrun quality "$@"
