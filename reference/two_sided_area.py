"""A two-sided area emitter as the Mitsuba 3 Python plugin "two_sided_area".

Mitsuba's ``area`` emitter is one-sided (it emits only where ``cos_theta(si.wi) > 0``). The
contract follows glTF's ``doubleSided``: a double-sided emissive material emits its radiance
from both sides, so the exporter attaches this plugin to those meshes instead of ``area``.
A duplicated, flipped mesh would do the same job with two coincident surfaces, which ray
tracers resolve arbitrarily.

Semantics are those of ``src/emitters/area.cpp`` with the side test dropped:
- ``eval``: radiance on either side (zero only exactly edge-on);
- ``sample_direction`` / ``pdf_direction``: the shape's own area sampling converted to solid
  angle with ``|cos|`` (``Shape::sample_direction`` already uses ``abs_dot``), so NEE reaches
  both sides and the integrator's MIS weights see the same density. A textured radiance is
  sampled by area too (not by texel): still unbiased, only with a different variance;
- ``sample_position`` / ``pdf_position``: by area, as ``area`` does for uniform radiance;
- ``sample_ray``: a position, then a side chosen with probability 1/2 by the first direction
  sample and a cosine lobe on that side (``area`` samples the front hemisphere only).

Properties: ``radiance``, an ``rgb`` value (unbounded) or any texture (a raw bitmap).
"""

from __future__ import annotations

from reference.mitsuba_env import init_mitsuba, register_plugin

init_mitsuba()  # mi.Emitter exists only once a variant is set; the class binds to that variant

import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402

PLUGIN_NAME = "two_sided_area"
# The variant's wavelength array (Color0f in RGB variants); Python has no alias for it.
_WAVELENGTH = type(mi.SurfaceInteraction3f().wavelengths)


def _radiance_texture(value) -> mi.Texture:
    if isinstance(value, mi.Texture):
        return value
    # An rgb property arrives as a colour; srgb with unbounded keeps radiance above 1.
    return mi.load_dict({"type": "srgb", "color": [float(c) for c in value], "unbounded": True})


class TwoSidedAreaEmitter(mi.Emitter):
    """Diffuse emission of ``radiance`` from both sides of its shape."""

    def __init__(self, props: mi.Properties) -> None:
        super().__init__(props)
        if "to_world" in props:
            raise ValueError("two_sided_area inherits its transform from its shape")
        self.radiance = _radiance_texture(props.get("radiance", [1.0, 1.0, 1.0]))
        flags = mi.EmitterFlags.Surface
        if self.radiance.is_spatially_varying():
            flags |= mi.EmitterFlags.SpatiallyVarying
        self.m_flags = flags

    def eval(self, si: mi.SurfaceInteraction3f, active: mi.Bool = True) -> mi.Spectrum:
        active = mi.Bool(active) & (mi.Frame3f.cos_theta(si.wi) != 0.0)
        return dr.select(active, self.radiance.eval(si, active), 0.0)

    def sample_direction(self, it: mi.Interaction3f, sample: mi.Point2f,
                         active: mi.Bool = True) -> tuple[mi.DirectionSample3f, mi.Spectrum]:
        ds = self.get_shape().sample_direction(it, sample, active)
        active = mi.Bool(active) & (dr.dot(ds.d, ds.n) != 0.0) & (ds.pdf != 0.0)
        si = mi.SurfaceInteraction3f(ds, it.wavelengths)
        spec = self.radiance.eval(si, active) / ds.pdf
        ds.emitter = mi.EmitterPtr(self)
        return ds, dr.select(active, spec, 0.0)

    def pdf_direction(self, it: mi.Interaction3f, ds: mi.DirectionSample3f,
                      active: mi.Bool = True) -> mi.Float:
        active = mi.Bool(active) & (dr.dot(ds.d, ds.n) != 0.0)
        return dr.select(active, self.get_shape().pdf_direction(it, ds, active), 0.0)

    def eval_direction(self, it: mi.Interaction3f, ds: mi.DirectionSample3f,
                       active: mi.Bool = True) -> mi.Spectrum:
        active = mi.Bool(active) & (dr.dot(ds.d, ds.n) != 0.0)
        si = mi.SurfaceInteraction3f(ds, it.wavelengths)
        return dr.select(active, self.radiance.eval(si, active), 0.0)

    def sample_position(self, time: mi.Float, sample: mi.Point2f,
                        active: mi.Bool = True) -> tuple[mi.PositionSample3f, mi.Float]:
        ps = self.get_shape().sample_position(time, sample, active)
        ok = mi.Bool(active) & (ps.pdf > 0.0)
        return ps, dr.select(ok, dr.rcp(ps.pdf), 0.0)

    def pdf_position(self, ps: mi.PositionSample3f, active: mi.Bool = True) -> mi.Float:
        return self.get_shape().pdf_position(ps, active)

    def sample_wavelengths(self, si: mi.SurfaceInteraction3f, sample: mi.Float,
                           active: mi.Bool = True) -> tuple[mi.UnpolarizedSpectrum, mi.Spectrum]:
        # RGB variants only (the contract's): no wavelengths, the weight is the radiance itself,
        # which is what sample_spectrum returns there.
        return dr.zeros(_WAVELENGTH), self.radiance.eval(si, active)

    def sample_ray(self, time: mi.Float, sample1: mi.Float, sample2: mi.Point2f,
                   sample3: mi.Point2f, active: mi.Bool = True) -> tuple[mi.Ray3f, mi.Spectrum]:
        ps, pos_weight = self.sample_position(time, sample2, active)
        back = sample3.x >= 0.5  # side choice, then the sample reused for the lobe
        u = dr.select(back, 2.0 * sample3.x - 1.0, 2.0 * sample3.x)
        local = mi.warp.square_to_cosine_hemisphere(mi.Point2f(u, sample3.y))
        local.z = dr.select(back, -local.z, local.z)
        si = mi.SurfaceInteraction3f(ps, dr.zeros(_WAVELENGTH))
        wavelengths, wav_weight = self.sample_wavelengths(si, sample1, active)
        si.time = time
        si.wavelengths = wavelengths
        # cosine pdf |cos| / pi, halved by the side choice
        weight = pos_weight * wav_weight * (2.0 * dr.pi)
        return si.spawn_ray(si.to_world(local)), weight

    def bbox(self) -> mi.ScalarBoundingBox3f:
        return self.get_shape().bbox()

    def to_string(self) -> str:
        return f"TwoSidedAreaEmitter[radiance = {self.radiance}]"


def register() -> None:
    """Register "two_sided_area" for the current variant (plugins are per variant)."""
    register_plugin("emitter", PLUGIN_NAME, TwoSidedAreaEmitter)
