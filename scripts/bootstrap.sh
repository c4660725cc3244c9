#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian 12 machine, idempotently:
# bookworm-backports Mesa (lavapipe with ray tracing), glslang, Vulkan headers/loader/validation
# layers, libLLVM 19 for Mitsuba's LLVM variant, then a virtualenv with the project (editable).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
venv="${VPT_VENV:-$here/.venv}"

need_apt=()
have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
for p in glslang-tools libvulkan-dev spirv-tools vulkan-validationlayers vulkan-tools \
         python3-venv python3-dev cmake ninja-build g++; do
  have_pkg "$p" || need_apt+=("$p")
done
mesa_ok=0
if have_pkg mesa-vulkan-drivers; then
  case "$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)" in 2[5-9].*) mesa_ok=1 ;; esac
fi
llvm_ok=0; have_pkg libllvm19 && llvm_ok=1

if [ ${#need_apt[@]} -gt 0 ] || [ $mesa_ok = 0 ] || [ $llvm_ok = 0 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  # bookworm-backports on the same mirror as the machine's existing Debian entries.
  if ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
    mirror=$(grep -rhoE "https?://[^ ]+/debian/?( |$)" /etc/apt/sources.list /etc/apt/sources.list.d/ 2>/dev/null \
             | grep -v security | head -n1 | tr -d ' ')
    mirror="${mirror:-http://deb.debian.org/debian}"
    echo "deb ${mirror%/} bookworm-backports main" | $SUDO tee /etc/apt/sources.list.d/vpt-backports.list >/dev/null
  fi
  $SUDO apt-get update -qq
  export DEBIAN_FRONTEND=noninteractive
  [ ${#need_apt[@]} -gt 0 ] && $SUDO apt-get install -y -qq "${need_apt[@]}"
  [ $mesa_ok = 0 ] && $SUDO apt-get install -y -qq -t bookworm-backports mesa-vulkan-drivers
  if [ $llvm_ok = 0 ]; then
    $SUDO apt-get install -y -qq libllvm19 || $SUDO apt-get install -y -qq -t bookworm-backports libllvm19
  fi
fi

if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --upgrade pip
# Build deps installed up front so the editable install can run without build isolation
# (faster rebuilds, and the build dir persists).
"$venv/bin/python" -m pip install -q "scikit-build-core>=0.10" "nanobind>=2.0"
# The editable install of the project itself is the Makefile's job (it rebuilds on C++ changes).
