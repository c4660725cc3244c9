#!/usr/bin/env bash
# Set-up on the NVIDIA machine (no package registries there): source this from the repository
# root after scripts/gpu/prepare_carry.sh filled .gpu/ here and .gpu travelled with the tree.
# It unpacks the Vulkan loader, the trimmed Mitsuba/drjit site (cuda_ad_rgb) and the build's
# Python packages, builds the extension with CMake and puts it beside vulkan_pt/.
set -e
for f in .gpu/debs/*.deb; do dpkg -x "$f" /; done
ldconfig
# The NVIDIA ICD lives in libGLX_nvidia, which needs glvnd's dispatch libraries (the debs above).
for icd in /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json /usr/share/vulkan/icd.d/nvidia_icd.json \
           /etc/vulkan/icd.d/nvidia_icd.json; do
  [ -f "$icd" ] && { export VK_DRIVER_FILES="$icd"; break; }
done
# With .lvp/ (prepare_carry.sh --lavapipe): lavapipe beside the NVIDIA driver, for the
# cross-device check. Only the libraries the machine lacks are kept, so its own stay in use.
if [ -f .lvp/lvp.tar.xz ]; then
  mkdir -p /tmp/lvp && tar -xJf .lvp/lvp.tar.xz -C /tmp/lvp
  for lib in /tmp/lvp/lib/*.so*; do
    n=$(basename "$lib")
    [ "$n" = libvulkan_lvp.so ] || ! ldconfig -p | grep -q " $n " || rm -f "$lib"
  done
  export LD_LIBRARY_PATH="/tmp/lvp/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  export VK_DRIVER_FILES="${VK_DRIVER_FILES:+$VK_DRIVER_FILES:}/tmp/lvp/lvp_icd.json"
fi
export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
mkdir -p /tmp/site
for t in .gpu/site.tar.xz .lvp/site_min.tar.xz; do [ ! -f "$t" ] || tar -xJf "$t" -C /tmp/site; done
export PYTHONPATH="/tmp/site:$PWD" PATH="$PWD/.gpu/bin:$PATH" VPT_MITSUBA_VARIANT=cuda_ad_rgb
cmake -S . -B /tmp/vpt-build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$(command -v python3)" \
  -DVulkan_INCLUDE_DIR="$PWD/.gpu/include" -DVulkan_LIBRARY=/usr/lib/x86_64-linux-gnu/libvulkan.so.1 \
  >/tmp/vpt-cmake.log 2>&1 || { tail -20 /tmp/vpt-cmake.log; exit 1; }
cmake --build /tmp/vpt-build -j16 >/tmp/vpt-build.log 2>&1 || { tail -30 /tmp/vpt-build.log; exit 1; }
cp /tmp/vpt-build/_core*.so vulkan_pt/
vpt() { python3 -m oracle.cli.main "$@"; }
set +e
