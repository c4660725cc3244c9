"""Directional albedo of the Mitsuba side's "gltf_pbr" plugin, by its own sampler: the mean of
sample() weights (f cos / pdf, zero where rejected) at a real hit of a z-up plane. The plugin
samples differently from the GLSL (its own lobe choice), so agreement binds the two BRDFs, not
two copies of one sampler.

The plugin reads the shading normal from a mesh attribute, hence the intersected plane rather
than a hand-made SurfaceInteraction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class PluginAlbedo:
    mean: np.ndarray  # (3,)
    se: np.ndarray  # standard error of the mean, (3,)


class MitsubaAlbedo:
    def __init__(self) -> None:
        from reference.mitsuba_env import init_mitsuba

        init_mitsuba()
        import drjit as dr
        import mitsuba as mi

        from reference import gltf_bsdf  # ImportError: the plugin is not there yet

        gltf_bsdf.register()
        self.mi, self.dr, self.plugin = mi, dr, gltf_bsdf

    def _scene(self, bsdf):
        mi = self.mi
        props = mi.Properties()
        props["bsdf"] = bsdf
        mesh = mi.Mesh("probe", 4, 2, props, False, True)
        params = mi.traverse(mesh)
        params["vertex_positions"] = mi.Float([-10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0])
        params["faces"] = mi.UInt32([0, 1, 2, 0, 2, 3])
        params.update()
        mesh.add_attribute(self.plugin.NORMAL_ATTR, 3, [0.0, 0.0, 1.0] * 4)
        return mi.load_dict({"type": "scene", "plane": mesh})

    def albedo(self, base_color, metallic: float, roughness: float, theta_deg: float,
               n: int, seed: int) -> PluginAlbedo:
        mi, dr = self.mi, self.dr
        bsdf = mi.load_dict({"type": self.plugin.PLUGIN_NAME, "base_color_r": base_color[0],
                             "base_color_g": base_color[1], "base_color_b": base_color[2],
                             "metallic": metallic, "roughness": roughness})
        scene = self._scene(bsdf)
        t = math.radians(theta_deg)
        wo = [math.sin(t), 0.0, math.cos(t)]
        ray = mi.Ray3f(dr.zeros(mi.Point3f, n) + mi.Point3f(*wo),
                       dr.zeros(mi.Vector3f, n) + mi.Vector3f(*[-x for x in wo]))
        si = scene.ray_intersect(ray)
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(seed, n)
        _, w = bsdf.sample(mi.BSDFContext(), si, sampler.next_1d(), sampler.next_2d())
        w = np.array(mi.Color3f(w), dtype=np.float64).reshape(3, -1).T
        w = np.where(np.isfinite(w), w, np.nan)
        return PluginAlbedo(np.nanmean(w, axis=0), np.nanstd(w, axis=0) / math.sqrt(n))
