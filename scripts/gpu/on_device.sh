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
export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
mkdir -p /tmp/site && tar -xJf .gpu/site.tar.xz -C /tmp/site
export PYTHONPATH="/tmp/site:$PWD" PATH="$PWD/.gpu/bin:$PATH" VPT_MITSUBA_VARIANT=cuda_ad_rgb
cmake -S . -B /tmp/vpt-build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$(command -v python3)" \
  -DVulkan_INCLUDE_DIR="$PWD/.gpu/include" -DVulkan_LIBRARY=/usr/lib/x86_64-linux-gnu/libvulkan.so.1 \
  >/tmp/vpt-cmake.log 2>&1 || { tail -20 /tmp/vpt-cmake.log; exit 1; }
cmake --build /tmp/vpt-build -j16 >/tmp/vpt-build.log 2>&1 || { tail -30 /tmp/vpt-build.log; exit 1; }
cp /tmp/vpt-build/_core*.so vulkan_pt/
set +e
