#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian 12 machine, idempotently:
# bookworm-backports Mesa (lavapipe with ray tracing), glslang, Vulkan headers/loader/validation
# layers, libLLVM 19 for Mitsuba's LLVM variant, Chromium for the report tests, then a virtualenv
# with the build requirements (the editable install of the project is the Makefile's job).
#
# Every step that can fail runs through `step` (scripts/steps.sh): one line names the step and why
# it failed (the last line of its output; the full log is kept in a file), and the exit is non-zero.
# A second run installs nothing: each step is skipped when what it makes is already there.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
venv="${VPT_VENV:-$here/.venv}"
apt_dir="${VPT_APT_DIR:-/etc/apt}"
# shellcheck source=scripts/apt_sources.sh
source "$here/scripts/apt_sources.sh"
# shellcheck source=scripts/steps.sh
source "$here/scripts/steps.sh"

have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

need_apt=()
for p in glslang-tools libvulkan-dev spirv-tools vulkan-validationlayers vulkan-tools \
         python3-venv python3-dev cmake ninja-build g++ chromium; do
  have_pkg "$p" || need_apt+=("$p")
done
mesa_ok=0
if have_pkg mesa-vulkan-drivers; then
  case "$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)" in 2[5-9].*) mesa_ok=1 ;; esac
fi
llvm_ok=0; have_pkg libllvm19 && llvm_ok=1

if [ ${#need_apt[@]} -gt 0 ] || [ $mesa_ok = 0 ] || [ $llvm_ok = 0 ]; then
  SUDO=""
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || fail "apt packages are missing (${need_apt[*]:-mesa/llvm}) and this user is not root and has no sudo: install them as root, or run this script as root"
    SUDO="sudo"
  fi
  export DEBIAN_FRONTEND=noninteractive
  if ! vpt_has_backports "$apt_dir"; then
    # bookworm-backports on the same mirror as the machine's existing Debian entries.
    entry=$(vpt_backports_entry "$apt_dir" 2>&1) || fail "step 'find the Debian mirror' failed: $entry"
    step "add bookworm-backports ($entry)" \
      $SUDO sh -c "echo '$entry' > '$apt_dir/sources.list.d/vpt-backports.list'"
  fi
  step "apt-get update" $SUDO apt-get update -q
  if [ ${#need_apt[@]} -gt 0 ]; then
    step "install ${need_apt[*]}" $SUDO apt-get install -y -q "${need_apt[@]}"
  fi
  if [ $mesa_ok = 0 ]; then
    step "install Mesa 25 lavapipe from bookworm-backports" \
      $SUDO apt-get install -y -q -t bookworm-backports mesa-vulkan-drivers
  fi
  if [ $llvm_ok = 0 ]; then
    step "install libllvm19" sh -c \
      "$SUDO apt-get install -y -q libllvm19 || $SUDO apt-get install -y -q -t bookworm-backports libllvm19"
  fi
fi

if [ ! -x "$venv/bin/python" ]; then
  step "create the virtualenv $venv" python3 -m venv "$venv"
fi
# Build requirements up front so the editable install can run without build isolation (faster
# rebuilds, and the build dir persists). Skipped when they import already.
if ! "$venv/bin/python" -c "import scikit_build_core, nanobind" 2>/dev/null; then
  step "upgrade pip in the virtualenv" "$venv/bin/python" -m pip install -q --upgrade pip
  step "install scikit-build-core and nanobind" \
    "$venv/bin/python" -m pip install -q "scikit-build-core>=0.10" "nanobind>=2.0"
fi
exit 0
