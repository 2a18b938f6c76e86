#!/usr/bin/env bash
# Runs every test of grasplab (each benchmark once in test mode, then unit,
# integration, CLI and doc tests), after installing what the build needs.
# Usage: scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ensure-deps.sh
# Headless Chromium for the batch report test and ffmpeg for the MP4 preview
# test (tests/batch.rs), Debian's packages.
if ! command -v ffmpeg >/dev/null 2>&1 && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
  echo "grasplab: installing ffmpeg with apt-get (the MP4 preview test)" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends ffmpeg >/dev/null \
    || echo "grasplab: SKIPPED installing ffmpeg: apt-get failed; the video test will say it skipped its MP4 half" >&2
fi
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "grasplab: installing chromium with apt-get (the report test loads the page in it)" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null \
      || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null; } \
      || echo "grasplab: SKIPPED installing chromium: apt-get failed; the report test will say it skipped its Chromium half" >&2
  else
    echo "grasplab: chromium is not installed (not root with apt-get): the report test will skip its Chromium half" >&2
  fi
fi
# three.js from npm (pinned) for the glTF viewer test in headless Chromium
# (tests/outputs.rs): installed under target/viewer/, never committed.
if ! command -v npm >/dev/null 2>&1 && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
  echo "grasplab: installing npm with apt-get (three.js for the glTF viewer test)" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends npm >/dev/null \
    || echo "grasplab: SKIPPED installing npm: apt-get failed; the glTF viewer test will say it skipped" >&2
fi
if command -v npm >/dev/null 2>&1; then
  if [ ! -f target/viewer/node_modules/three/build/three.module.js ]; then
    mkdir -p target/viewer
    npm install --no-audit --no-fund --silent --prefix target/viewer three@0.170.0 >/dev/null \
      || echo "grasplab: SKIPPED installing three.js from npm: the glTF viewer test will say it skipped" >&2
  fi
else
  echo "grasplab: npm is not installed: the glTF viewer test will skip (it needs three.js)" >&2
fi
cargo --version
# Python with numpy + scipy (PyPI, in a venv under target/) for the Qhull
# cross-check of `simrun quality --jsonl` (benches/quality_jsonl.rs).
venv=target/pyvenv
if command -v python3 >/dev/null 2>&1; then
  if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import numpy, scipy" >/dev/null 2>&1; then
    { python3 -m venv "$venv" && "$venv/bin/pip" install --quiet numpy scipy; } \
      || echo "grasplab: SKIPPED the scipy baseline: could not install numpy + scipy into $venv" >&2
  fi
  [ -x "$venv/bin/python" ] && export GRASPLAB_PYTHON="$PWD/$venv/bin/python"
else
  echo "grasplab: python3 is not installed: the scipy baseline of quality --jsonl is SKIPPED" >&2
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# Benchmarks compile and run once (criterion's test mode) so they cannot rot.
cargo test --benches --locked
# The test profile is optimised (Cargo.toml) so the randomised cross-checks are quick.
cargo test --locked 2>&1 | tee "$log"
if cargo fmt --version >/dev/null 2>&1; then
  cargo fmt --all -- --check
else
  echo "grasplab: SKIPPED the format check: rustfmt is not installed (rustup component add rustfmt)" >&2
fi
# Lints are errors (library, binary, tests, benches).
if cargo clippy --version >/dev/null 2>&1; then
  cargo clippy --locked --all-targets -- -D warnings
else
  echo "grasplab: SKIPPED clippy: it is not installed (rustup component add clippy)" >&2
fi
# A real one-node Slurm: a 4-task job array, one task killed, the missing
# shard resubmitted, the merge compared with one process (skips with a
# message where Slurm cannot be installed).
bash scripts/slurm-test.sh target/debug/simrun 2>&1 | tee -a "$log"
# The Python package (python/): built by pip with maturin from PyPI (an abi3
# wheel), tested with pytest against the CLI.
if [ -x "$venv/bin/python" ]; then
  "$venv/bin/pip" install --quiet pytest ./python
  SIMRUN="$PWD/target/debug/simrun" "$venv/bin/python" -m pytest -q python/tests 2>&1 | tee -a "$log"
else
  echo "grasplab: SKIPPED the Python package tests: no Python venv (python3 -m venv failed)" >&2
fi
passed=$(grep -Eo 'test result: [a-zA-Z]+\. [0-9]+ passed' "$log" | awk '{s+=$4} END {print s+0}')
passed=$((passed + $(grep -Eo '^[0-9]+ passed' "$log" | awk '{s+=$1} END {print s+0}')))
failed=$(grep -Eo '[0-9]+ failed' "$log" | awk '{s+=$1} END {print s+0}')
echo "tests: $passed passed, $failed failed"
