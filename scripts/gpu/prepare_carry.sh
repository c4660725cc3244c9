#!/usr/bin/env bash
# Here (Debian 12): fill the ignored folder .gpu/ with what the NVIDIA machine lacks — the Vulkan
# loader deb, Vulkan C headers, glslangValidator, and one .tar.xz of cp312 site-packages
# (mitsuba 3.9.1 trimmed to its cuda_ad_rgb and scalar_rgb variants, drjit, nanobind, tqdm,
# OpenEXR, and Dask distributed with its pure-Python needs for GPU workers): about 45 MB,
# inside what one device call carries. With --lavapipe it fills .lvp/ instead: this machine's
# lavapipe ICD and the libraries it links beyond glibc and libstdc++ (about 42 MB), for the
# lavapipe-against-NVIDIA check on that machine (which needs no Mitsuba). Then run there with
# carry [".gpu"] and `source scripts/gpu/on_device.sh; vpt ...` (see docs/performance.md).
set -euo pipefail
cd "$(dirname "$0")/../.."
mkdir -p .git/info && touch .git/info/exclude
if [ "${1:-}" = "--lavapipe" ]; then
  grep -qx "/.lvp/" .git/info/exclude || echo "/.lvp/" >> .git/info/exclude
  stage=$(mktemp -d) && mkdir -p "$stage/lib" .lvp
  lvp=/usr/lib/x86_64-linux-gnu/libvulkan_lvp.so
  cp -L "$lvp" "$stage/lib/"
  ldd "$lvp" | awk '{print $3}' | grep -v -E 'libc\.so|libm\.so|libstdc\+\+|libgcc_s|ld-linux' \
    | xargs -I{} cp -L {} "$stage/lib/"
  printf '{"ICD": {"api_version": "1.4.305", "library_path": "/tmp/lvp/lib/libvulkan_lvp.so"},
 "file_format_version": "1.0.0"}\n' > "$stage/lvp_icd.json"
  tar -cf - -C "$stage" . | xz -T2 -6 > .lvp/lvp.tar.xz
  # What the cross-device run needs of Python beyond the machine's (no Mitsuba): the build's
  # nanobind, tqdm, OpenEXR and the engine.
  rm -rf "$stage" && mkdir -p "$stage/whl" "$stage/site"
  python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 \
    --implementation cp --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 \
    --platform manylinux2014_x86_64 -d "$stage/whl" "nanobind==$(.venv/bin/python -c \
    'import nanobind; print(nanobind.__version__)')" tqdm OpenEXR distributed dask cloudpickle \
    msgpack psutil sortedcontainers tblib toolz tornado zict partd locket click pyyaml fsspec
  for w in "$stage"/whl/*.whl; do unzip -q -o "$w" -d "$stage/site"; done
  tar -cJf .lvp/site_min.tar.xz -C "$stage/site" .
  rm -rf "$stage"; du -sh .lvp; exit 0
fi
grep -qx "/.gpu/" .git/info/exclude || echo "/.gpu/" >> .git/info/exclude
rm -rf .gpu && mkdir -p .gpu/debs .gpu/include .gpu/bin /tmp/amd64/partial
o=(-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64)
apt-get "${o[@]}" update >/dev/null
(cd .gpu/debs && apt-get "${o[@]}" download libvulkan1 libglvnd0 libegl1 libgl1 libglx0 libopengl0 \
  libgles2 2>/dev/null)
cp -r /usr/include/vulkan /usr/include/vk_video .gpu/include/
rm -f .gpu/include/vulkan/*.hpp .gpu/include/vulkan/*.cppm  # the C API is what we build with
cp "$(command -v glslangValidator)" .gpu/bin/
py=.venv/bin/python
ver() { "$py" -c "import $1; print($1.__version__)"; }
whl=$(mktemp -d) site=$(mktemp -d)
python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
  --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 -d "$whl" \
  "mitsuba==$(ver mitsuba)" "drjit==$(ver drjit)" "nanobind==$(ver nanobind)" tqdm \
  "OpenEXR==$(ver OpenEXR)" "distributed==$(ver distributed)" "dask==$(ver dask)" cloudpickle \
  msgpack psutil sortedcontainers tblib toolz tornado zict partd locket click pyyaml fsspec
for w in "$whl"/*.whl; do unzip -q -o "$w" -d "$site"; done
(cd "$site/mitsuba" && rm -rf include mitsuba_stubs ./*_mono*.so ./*_spectral*.so llvm_ad_rgb*.so)
tar -cJf .gpu/site.tar.xz -C "$site" .
rm -rf "$whl" "$site"
du -sh .gpu
