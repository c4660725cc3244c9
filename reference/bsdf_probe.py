"""Evaluate a gltf_pbr BSDF at one real surface point (a Mitsuba mesh hit), N lanes wide: the
plugin's own sample / eval / pdf, for its tests and for the GLSL-vs-plugin albedo cross-check.

The plugin reads the shading normal from a mesh attribute, so it must be probed through a real
intersection rather than a zero-initialised SurfaceInteraction. Importing this module selects
the Mitsuba variant (reference.gltf_bsdf does).
"""

from __future__ import annotations

import math

import drjit as dr
import mitsuba as mi
import numpy as np

from reference import gltf_bsdf
from reference.gltf_bsdf import NORMAL_ATTR


def bsdf_from(params: dict, plugin: str = gltf_bsdf.PLUGIN_NAME):
    gltf_bsdf.register()
    return mi.load_dict({"type": plugin, **params})


def _plane(bsdf, shading_normal) -> mi.Scene:
    props = mi.Properties()
    props["bsdf"] = bsdf
    mesh = mi.Mesh("probe", 4, 2, props, False, True)
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float([-10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0])
    params["faces"] = mi.UInt32([0, 1, 2, 0, 2, 3])
    params["vertex_texcoords"] = mi.Float([0, 1, 1, 1, 1, 0, 0, 0])
    params.update()
    n = np.asarray(shading_normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    mesh.add_attribute(NORMAL_ATTR, 3, np.tile(n, 4).tolist())
    return mi.load_dict({"type": "scene", "plane": mesh})


def direction(theta_deg: float, phi_deg: float = 0.0) -> list[float]:
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return [math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)]


class Probe:
    """si at the origin of the z = 0 plane (ng = +z), seen from world direction ``wi``."""

    def __init__(self, bsdf, wi, shading_normal=(0.0, 0.0, 1.0)) -> None:
        self.bsdf = bsdf
        self.scene = _plane(bsdf, shading_normal)
        wi = np.asarray(wi, dtype=np.float64)
        self.wi = wi / np.linalg.norm(wi)
        self.ctx = mi.BSDFContext()
        self._si: dict[int, mi.SurfaceInteraction3f] = {}

    def si(self, n: int) -> mi.SurfaceInteraction3f:
        """The hit, n lanes wide (one intersection per width, reused)."""
        if n not in self._si:
            o = mi.Point3f(*[float(x) for x in self.wi])
            d = mi.Vector3f(*[float(-x) for x in self.wi])
            ray = mi.Ray3f(dr.zeros(mi.Point3f, n) + o, dr.zeros(mi.Vector3f, n) + d)
            self._si[n] = self.scene.ray_intersect(ray)
        return self._si[n]

    def sample(self, s1, s2):
        si = self.si(dr.width(s1))
        bs, w = self.bsdf.sample(self.ctx, si, s1, s2)
        return bs, w, si.to_world(bs.wo)

    def eval_pdf(self, wo_world):
        si = self.si(dr.width(wo_world))
        return self.bsdf.eval_pdf(self.ctx, si, si.to_local(wo_world))

    def pdf(self, wo_world):
        si = self.si(dr.width(wo_world))
        return self.bsdf.pdf(self.ctx, si, si.to_local(wo_world))

    def null_transmission(self, n: int = 1):
        return self.bsdf.eval_null_transmission(self.si(n))


def directional_albedo(probe: Probe, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error of the plugin's sample weights (f cos / pdf, zero where
    rejected): its directional albedo by its own sampler, per channel."""
    s1, s2 = uniform_samples(n, seed)
    _, w, _ = probe.sample(s1, s2)
    w = np.array(mi.Color3f(w), dtype=np.float64).reshape(3, -1).T
    w = np.where(np.isfinite(w), w, np.nan)
    return np.nanmean(w, axis=0), np.nanstd(w, axis=0) / math.sqrt(n)


def uniform_samples(n: int, seed: int = 0):
    sampler = mi.load_dict({"type": "independent"})
    sampler.seed(seed, n)
    return sampler.next_1d(), sampler.next_2d()


def chi2_functions(probe: Probe, pdf_scale: float = 1.0):
    """sample_func / pdf_func for mitsuba.chi2.ChiSquareTest (world = local: the plane is z-up)."""

    def sample_func(sample):
        _, w, wo = probe.sample(sample[0], mi.Point2f(sample[1], sample[2]))
        valid = dr.select(dr.all(mi.Color3f(w) == 0.0), 0.0, 1.0)
        return wo, valid

    def pdf_func(wo):
        return probe.pdf(wo) * pdf_scale

    return sample_func, pdf_func
