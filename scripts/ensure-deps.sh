#!/usr/bin/env bash
# Makes sure what grasplab needs to build is present: a Rust toolchain (cargo,
# rustc) and a C compiler/linker. Missing system packages are installed with
# apt-get when running as root; otherwise the script says what to install.
set -euo pipefail

need_apt=()
command -v cc >/dev/null 2>&1 || need_apt+=(build-essential)
command -v pkg-config >/dev/null 2>&1 || need_apt+=(pkg-config)
if ! command -v cargo >/dev/null 2>&1; then
  if [ -x "$HOME/.cargo/bin/cargo" ]; then
    export PATH="$HOME/.cargo/bin:$PATH"
  else
    need_apt+=(cargo rustc)
  fi
fi

if [ ${#need_apt[@]} -gt 0 ]; then
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "grasplab: installing ${need_apt[*]} with apt-get" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${need_apt[@]}" >/dev/null
  else
    echo "grasplab: please install: ${need_apt[*]}" >&2
    exit 2
  fi
fi
