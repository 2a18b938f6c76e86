#!/usr/bin/env bash
# The main job of grasplab: builds simrun (release) and runs the Ch. 7 tower,
# `simrun scenes/tower.ron`: frames in out/tower/frames/, verdicts in
# out/tower/result.json, exit 0 only when every check passes. Extra arguments
# pass through to `simrun run` (e.g. --no-render, --fps 2, --size 320x240).
# `scripts/main.sh experiments` runs the ten grasp-synthesis experiments
# instead (table + target/experiments.json); `scripts/main.sh quality FILE`
# evaluates a contacts file (`-` reads standard input).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ensure-deps.sh
cargo build --release --locked --bin simrun
case "${1:-}" in
  experiments) exec ./target/release/simrun experiments --json target/experiments.json ;;
  quality) shift; exec ./target/release/simrun quality "$@" ;;
esac
exec ./target/release/simrun run scenes/tower.ron "$@"
