"""Sampler tables shared by the GPU and its numpy references: Sobol' and blue noise."""

from vulkan_pt.sampler.blue_noise import (
    BLUE_NOISE_VERSION,
    blue_noise_offsets_u32,
    blue_noise_texture,
    generate_blue_noise,
)
from vulkan_pt.sampler.sobol_table import (
    SOBOL_BITS,
    SOBOL_DIMS,
    sobol_direction_numbers,
    sobol_points_uint32,
    sobol_table_bytes,
)

__all__ = [
    "BLUE_NOISE_VERSION",
    "SOBOL_BITS",
    "SOBOL_DIMS",
    "blue_noise_offsets_u32",
    "blue_noise_texture",
    "generate_blue_noise",
    "sobol_direction_numbers",
    "sobol_points_uint32",
    "sobol_table_bytes",
]
