#!/usr/bin/env bash
# Makes sure what grasplab needs is present: a Rust toolchain (cargo, rustc), a
# C compiler/linker, and software renderers for the offscreen frames (Vulkan:
# lavapipe from mesa-vulkan-drivers + libvulkan1; GL: llvmpipe via libegl1 and
# libgl1-mesa-dri). Missing system packages are installed with apt-get when
# running as root; otherwise the script says what to install.
set -euo pipefail

need_apt=()
command -v cc >/dev/null 2>&1 || need_apt+=(build-essential)
command -v pkg-config >/dev/null 2>&1 || need_apt+=(pkg-config)
have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
if command -v dpkg-query >/dev/null 2>&1; then
  for p in mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri; do
    have_pkg "$p" || need_apt+=("$p")
  done
fi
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

# lavapipe wants a private runtime directory (it only warns without one).
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "${XDG_RUNTIME_DIR:-/nonexistent}" ]; then
  export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/grasplab-xdg-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
