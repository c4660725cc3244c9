"""Directional albedo of the Mitsuba side's "gltf_pbr" plugin, by its own sampler: the mean of
sample() weights (f cos / pdf, zero where rejected) at a real hit of a z-up plane. The plugin
samples differently from the GLSL (its own lobe choice), so agreement binds the two BRDFs, not
two copies of one sampler.

The plugin reads the shading normal from a mesh attribute, hence the intersected plane rather
than a hand-made SurfaceInteraction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PluginAlbedo:
    mean: np.ndarray  # (3,)
    se: np.ndarray  # standard error of the mean, (3,)


class MitsubaAlbedo:
    def __init__(self) -> None:
        from reference import bsdf_probe  # ImportError: the plugin is not there yet

        self.probe = bsdf_probe

    def albedo(self, base_color, metallic: float, roughness: float, theta_deg: float,
               n: int, seed: int) -> PluginAlbedo:
        p = self.probe
        bsdf = p.bsdf_from({"base_color_r": base_color[0], "base_color_g": base_color[1],
                            "base_color_b": base_color[2], "metallic": metallic,
                            "roughness": roughness})
        mean, se = p.directional_albedo(p.Probe(bsdf, p.direction(theta_deg)), n, seed)
        return PluginAlbedo(mean, se)
