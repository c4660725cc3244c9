"""The GLSL BRDF's directional albedo against the Mitsuba side's "gltf_pbr" plugin, by the
plugin's own sampler: the mean of sample() weights (f cos / pdf, zero where rejected) at a real
hit of a z-up plane. The plugin samples differently from the GLSL (its own lobe choice), so
agreement binds the two BRDFs, not two copies of one sampler.

The plugin reads the shading normal from a mesh attribute, hence the intersected plane rather
than a hand-made SurfaceInteraction. Tolerance per channel: z * standard error (Šidák over
3 x the points' channel tests at the family level LEVELS["brdf_albedo"]) + brdf_checks.ALBEDO_RTOL
relative (the quadrature).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from oracle.shader_checks import brdf_checks
from oracle.shader_checks.chi2_grid import COLOURS, GridPoint
from oracle.stats.checks import CheckResult
from oracle.stats.corrections import sidak_z
from oracle.stats.levels import LEVELS

SAMPLES = 200_000  # plugin samples per albedo point


class PluginUnavailableError(RuntimeError):
    """The Mitsuba plugin (reference/gltf_bsdf.py, through mitsuba) cannot be imported."""


@dataclass
class PluginAlbedo:
    mean: np.ndarray  # (3,)
    se: np.ndarray  # standard error of the mean, (3,)


def _albedo(probe, point: GridPoint, n: int) -> PluginAlbedo:
    c = COLOURS[point.colour]
    bsdf = probe.bsdf_from({"base_color_r": c[0], "base_color_g": c[1], "base_color_b": c[2],
                            "metallic": point.metallic, "roughness": point.roughness})
    mean, se = probe.directional_albedo(probe.Probe(bsdf, probe.direction(point.theta_deg)), n,
                                        point.seed)
    return PluginAlbedo(mean, se)


@cache
def plugin_albedos(samples: int = SAMPLES) -> dict[GridPoint, PluginAlbedo]:
    """The plugin's albedo at every brdf_checks.albedo_points() point (independent of the
    shaders under test, so computed once per process). Raises PluginUnavailableError."""
    try:
        from reference import bsdf_probe
    except ImportError as e:
        raise PluginUnavailableError(
            f"the Mitsuba plugin reference/gltf_bsdf.py is not importable: {e}") from e
    return {p: _albedo(bsdf_probe, p, samples) for p in brdf_checks.albedo_points()}


def compare(glsl: dict[GridPoint, np.ndarray], plugin: dict[GridPoint, PluginAlbedo],
            n_tests: int) -> CheckResult:
    """Every GLSL albedo in ``glsl`` against the plugin's, at the Šidák level of ``n_tests``
    points."""
    z = sidak_z(LEVELS["brdf_albedo"].alpha, 3 * n_tests)
    worst, where, fails = 0.0, "", []
    for p, a in glsl.items():
        ref = plugin[p]
        tol = z * ref.se + brdf_checks.ALBEDO_RTOL * np.abs(ref.mean) + 1e-7
        score = float(np.max(np.abs(np.asarray(a) - ref.mean) / tol))
        if not score <= 1.0:
            fails.append(p.key)
        if score > worst:
            worst = score
            where = f"{p.key} (GLSL {np.round(a, 5)}, Mitsuba {np.round(ref.mean, 5)})"
    return CheckResult("albedo_mitsuba", not fails,
                       f"worst |GLSL - Mitsuba| / tolerance = {worst:.3f} at {where}; failing: "
                       f"{fails[:5]}", worst)
