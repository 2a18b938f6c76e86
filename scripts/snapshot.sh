#!/usr/bin/env bash
# Runs a fixed set of simrun jobs with one binary and keeps every output, so
# that a refactor can be checked by comparing two snapshots field by field
# (scripts/compare-snapshots.py) and every PNG byte by byte.
# Usage: scripts/snapshot.sh BIN OUT_DIR
# Jobs: the experiments; plan + validate on Rowdy × rook and robot16 (URDF) ×
# sphere; the example batch and the pick-and-place template batch; the tower
# and pick-and-place scenes with frames.
set -euo pipefail
bin=$(realpath "$1"); out=$2
cd "$(dirname "$0")/.."
rm -rf "$out"; mkdir -p "$out"
run() { echo "+ $*" >&2; "$@" || echo "exit $? : $*" >> "$out/exits.txt"; }
run "$bin" experiments --json "$out/experiments.json" > "$out/experiments.txt"
run "$bin" plan --hand hands/rowdy.ron --object objects/rook.stl --grasps 5 --attempts 48 --threads 2 --json "$out/plan_rowdy.json"
run "$bin" validate --hand hands/rowdy.ron --object objects/rook.stl --grasps "$out/plan_rowdy.json" --threads 2 --json "$out/validate_rowdy.json"
run "$bin" plan --hand hands/robot16/robot16.urdf --object objects/sphere.stl --scale 0.009 --grasps 3 --attempts 32 --steps 4 --threads 2 --json "$out/plan_r16.json"
run "$bin" validate --hand hands/robot16/robot16.urdf --object objects/sphere.stl --scale 0.009 --grasps "$out/plan_r16.json" --threads 2 --json "$out/validate_r16.json"
run "$bin" batch run --manifest scenes/batch/example.ron --out "$out/batch_example"
run "$bin" batch run --manifest scenes/batch/pick_place.ron --out "$out/batch_pick_place"
run "$bin" batch merge --manifest scenes/batch/example.ron --out "$out/batch_example"
run "$bin" run scenes/pick_place.ron --out "$out/pick_place"
run "$bin" run scenes/tower.ron --out "$out/tower"
echo "snapshot done: $out" >&2
