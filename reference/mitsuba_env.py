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


def init_mitsuba(prefer: str = "llvm_ad_rgb") -> str:
    """Set ``prefer`` as the Mitsuba variant (falling back to scalar_rgb) and return the one in use.

    Idempotent: when a variant is already set it is kept (switching variants mid-process would
    invalidate every Mitsuba object already built, including registered plugins).
    """
    if "DRJIT_LIBLLVM_PATH" not in os.environ and LIBLLVM_19.exists():
        os.environ["DRJIT_LIBLLVM_PATH"] = str(LIBLLVM_19)

    import mitsuba as mi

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
