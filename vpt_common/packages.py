"""The project's own packages and source files, named once: what the provenance digest covers
(oracle/executor/provenance.py), what the concept map lists (scripts/concept_map.py) and what the
architecture and wheel tests walk. pyproject.toml's ``wheel.packages`` must name the same
packages (tests/vpt_common/test_packages.py compares them)."""

from __future__ import annotations

# In the order data flows (scene input, the engine contract, the two renderers, the oracle),
# then the leaf every one of them imports.
PROJECT_PACKAGES: tuple[str, ...] = ("scenes", "engines", "vulkan_pt", "reference", "oracle",
                                     "vpt_common")
# The suffixes of the project's source files: Python, the C++ host and the GLSL stages and
# includes.
SOURCE_SUFFIXES: frozenset[str] = frozenset(
    {".py", ".h", ".cpp", ".glsl", ".comp", ".rgen", ".rchit", ".rahit", ".rmiss"})
