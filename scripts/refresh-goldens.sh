#!/usr/bin/env bash
# Deliberately re-renders the golden frames in tests/golden (tests never write
# them). Review the new PNGs (e.g. `simrun diff OLD NEW --out d.png`) before
# committing. Usage: scripts/refresh-goldens.sh [--backend auto|vulkan|gl]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ensure-deps.sh
cargo build --release --locked --bin simrun
exec ./target/release/simrun golden tests/golden "$@"
