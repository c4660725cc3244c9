"""host_device.h is the one definition of the host/device layouts: the offsets GLSL gives its
structs (glslang's reflection), the offsets C++ gives them (_core.layouts(), by offsetof) and the
numpy packing of gpu_scene agree field by field; a drifted dtype is refused when packing."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest

from scenes.model import Material
from vulkan_pt import gpu_scene
from vulkan_pt.shader_compiler import DEFAULT_SHADER_DIR, TARGET_FLAGS

# How each struct reaches the shaders: std430 buffers, except Globals (a std140 uniform buffer)
# and the push constants (std430, one record).
ARRAY_STRUCTS = ("DirectionalLight", "Material", "InstanceInfo", "GeometryInfo",
                 "EnvAliasEntry", "Stats")
PROBE = """#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "host_device.h"
layout(local_size_x = 1) in;
layout(set = 0, binding = 0) uniform GlobalsBlock { Globals g_Globals; };
layout(push_constant) uniform PushConstantsBlock { PushConstants g_PushConstants; };
{buffers}
void main() {  // every block used, or glslang reflects nothing of it
{copies}
  g_Stats[0].rays = g_PushConstants.sample_count + g_Globals.counts.x;
}
"""
_MEMBER = re.compile(r"^g_(\w+?)(?:\[0\])?\.(\w+): offset (\d+).*?(?:topLevelArrayStride (\d+))?$",
                     re.MULTILINE)
_BLOCK = re.compile(r"^(\w+)Block: offset -1, type \w+, size (\d+)", re.MULTILINE)


@pytest.fixture(scope="module")
def layouts() -> dict:
    from vulkan_pt import _core

    return _core.layouts()


def glsl_layouts(tmp_path) -> dict[str, dict]:
    buffers = "\n".join(
        f"layout(set = 1, binding = {i}, std430) buffer {s}Block {{ {s} g_{s}[]; }};"
        for i, s in enumerate(ARRAY_STRUCTS))
    probe = tmp_path / "layouts.comp"
    copies = "\n".join(f"  g_{s}[0] = g_{s}[1];" for s in ARRAY_STRUCTS)
    probe.write_text(PROBE.replace("{buffers}", buffers).replace("{copies}", copies))
    out = subprocess.run(
        ["glslangValidator", *TARGET_FLAGS, f"-I{DEFAULT_SHADER_DIR / 'include'}", "-l", "-q",
         "--reflect-all-block-variables", "-o", str(tmp_path / "layouts.spv"), str(probe)],
        capture_output=True, text=True, check=True).stdout
    result: dict[str, dict] = {}
    for struct, field, offset, stride in _MEMBER.findall(out):
        entry = result.setdefault(struct, {"size": 0, "fields": {}})
        entry["fields"][field] = int(offset)
        if stride:
            entry["size"] = int(stride)
    for block, size in _BLOCK.findall(out):
        if block in ("Globals", "PushConstants"):
            result[block]["size"] = int(size)
    return result


def test_glsl_and_cpp_agree(tmp_path, layouts):
    glsl = glsl_layouts(tmp_path)
    assert set(glsl) == set(layouts)
    for struct, expected in layouts.items():
        assert glsl[struct] == expected, struct


@pytest.mark.parametrize(("struct", "dtype"), [("Material", gpu_scene.MATERIAL_DTYPE),
                                               ("DirectionalLight", gpu_scene.LIGHT_DTYPE)])
def test_numpy_packing_matches_the_extension(struct, dtype, layouts):
    assert dtype.itemsize == layouts[struct]["size"]
    assert {n: dtype.fields[n][1] for n in dtype.names} == layouts[struct]["fields"]
    gpu_scene.check_layout(struct, dtype)  # what packing runs


def test_constants_match_the_packing():
    c = gpu_scene.device_constants()
    assert c["VERTEX_FLOATS"] == gpu_scene.VERTEX_FLOATS
    gpu_scene.check_alpha_modes()


def test_a_drifted_dtype_fails_loudly(monkeypatch):
    names = [n for n in gpu_scene.MATERIAL_DTYPE.names if n != "pad2"]
    shifted = np.dtype({"names": names,
                        "formats": [gpu_scene.MATERIAL_DTYPE.fields[n][0] for n in names],
                        "offsets": [gpu_scene.MATERIAL_DTYPE.fields[n][1] + (n == "roughness") * 4
                                    for n in names],
                        "itemsize": gpu_scene.MATERIAL_DTYPE.itemsize})
    monkeypatch.setattr(gpu_scene, "MATERIAL_DTYPE", shifted)
    with pytest.raises(gpu_scene.LayoutError, match="Material"):
        gpu_scene.pack_materials([Material()])
