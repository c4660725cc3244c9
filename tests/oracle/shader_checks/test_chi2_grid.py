"""The chi-square grid's point filter (oracle/shader_checks/chi2_grid.py): a filter on a parameter
a lobe does not depend on keeps the point; the colour filter picks the combined lobe's material."""

from __future__ import annotations

from oracle.shader_checks.chi2_grid import CHI2_MATERIALS, full_grid, select


def test_the_grid_has_185_points():
    assert len(full_grid()) == 185


def test_colour_filter_keeps_the_single_lobes_and_one_material():
    grid = full_grid()
    for metallic, colour in CHI2_MATERIALS:
        points = select(grid, metallic=metallic, colour=colour)
        combined = [p for p in points if p.lobe == "combined"]
        assert {(p.metallic, p.colour) for p in combined} == {(metallic, colour)}
        assert len(combined) == 30  # 6 roughnesses x 5 incidences
        assert len(points) - len(combined) == 35  # diffuse 5, specular 30


def test_colour_filter_alone_keeps_every_metallic_of_that_colour():
    points = select(full_grid(), lobe="combined", colour="white")
    assert {p.metallic for p in points} == {0.0, 1.0}
    assert select(full_grid(), lobe="combined", colour="no such colour") == []
