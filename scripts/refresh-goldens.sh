#!/usr/bin/env bash
# Deliberately re-renders the golden frames in tests/golden (tests never write
# them): the grasp goldens (`simrun golden`) and a few frames of the
# pick-and-place and tower scenes at the reduced settings tests/tasks.rs uses,
# and those two runs' whole frame folders (tests/golden/*_run/).
# Review the new PNGs (e.g. `simrun diff OLD NEW --out d.png`) before
# committing. Usage: scripts/refresh-goldens.sh [--backend auto|vulkan|gl]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ensure-deps.sh
cargo build --release --locked --bin simrun
./target/release/simrun golden tests/golden "$@"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/simrun scenes/pick_place.ron --out "$tmp/pp" --fps 2 --size 320x240 --quiet "$@"
./target/release/simrun scenes/tower.ron --out "$tmp/tower" --fps 0.1 --size 320x240 --quiet "$@"
last() { ls "$1"/frame_*.png | sort | tail -1; }
cp "$tmp/pp/frames/frame_000008.png" tests/golden/pick_place_carry.png
cp "$(last "$tmp/pp/frames")" tests/golden/pick_place_end.png
cp "$tmp/tower/frames/frame_000008.png" tests/golden/tower_mid.png
cp "$(last "$tmp/tower/frames")" tests/golden/tower_end.png
# Whole runs at the reduced rate, compared folder to folder (`simrun diff A_DIR B_DIR`).
rm -rf tests/golden/pick_place_run tests/golden/tower_run
cp -r "$tmp/pp/frames" tests/golden/pick_place_run
cp -r "$tmp/tower/frames" tests/golden/tower_run
echo "goldens written to tests/golden"
