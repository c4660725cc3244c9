"""Pick and set the Mitsuba variant once per process (an RGB variant, as the contract requires)."""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

# Mitsuba 3.9's LLVM backend crashes with LLVM < 19; this is the one that works on our machines.
LIBLLVM_19 = Path("/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
FALLBACK_VARIANT = "scalar_rgb"
DEFAULT_VARIANT = "llvm_ad_rgb"
# Another RGB variant for the whole process (cuda_ad_rgb on an NVIDIA machine): the plugins
# register for the variant set first, at import, so it is chosen before any Mitsuba object.
VARIANT_ENV = "VPT_MITSUBA_VARIANT"
GPU_VARIANT = "cuda_ad_rgb"


def variant_for_device(device: str) -> str | None:
    """The variant a run on ``device`` asks for: $VPT_MITSUBA_VARIANT when set, else CUDA beside
    the pass on the GPU (``--device gpu``), else None (init_mitsuba's default)."""
    if os.environ.get(VARIANT_ENV):
        return None
    return GPU_VARIANT if device == "gpu" else None


def init_mitsuba(prefer: str | None = None) -> str:
    """Set ``prefer`` (default: $VPT_MITSUBA_VARIANT, else llvm_ad_rgb) as the Mitsuba variant
    (falling back to scalar_rgb) and return the one in use.

    Idempotent: when a variant is already set it is kept (switching variants mid-process would
    invalidate every Mitsuba object already built, including registered plugins).
    """
    if "DRJIT_LIBLLVM_PATH" not in os.environ and LIBLLVM_19.exists():
        os.environ["DRJIT_LIBLLVM_PATH"] = str(LIBLLVM_19)

    import mitsuba as mi

    chosen = os.environ.get(VARIANT_ENV)
    if prefer is None and chosen:
        if not chosen.endswith("_rgb"):
            from scenes.errors import InputError

            raise InputError(None, f"${VARIANT_ENV}={chosen!r}: the reference must be an RGB "
                                   "variant (llvm_ad_rgb, cuda_ad_rgb, scalar_rgb)")
        prefer = chosen
    prefer = prefer or DEFAULT_VARIANT
    current = mi.variant()
    if current is not None:
        return current
    try:
        mi.set_variant(prefer)
    except Exception as exc:  # the LLVM backend missing or failing to load
        if prefer == FALLBACK_VARIANT:
            raise
        warnings.warn(
            f"Mitsuba variant {prefer!r} unavailable ({exc}); falling back to "
            f"{FALLBACK_VARIANT!r}, which is about 40x slower",
            RuntimeWarning,
            stacklevel=2,
        )
        mi.set_variant(FALLBACK_VARIANT)
    return mi.variant()


_registered: set[tuple[str, str]] = set()


def register_plugin(kind: str, name: str, factory: Callable[[Any], Any]) -> None:
    """Register a Python plugin (``kind`` "bsdf" or "emitter") for the current variant, once:
    Mitsuba keeps plugins per variant."""
    import mitsuba as mi

    key = (name, mi.variant())
    if key in _registered:
        return
    getattr(mi, f"register_{kind}")(name, factory)
    _registered.add(key)
