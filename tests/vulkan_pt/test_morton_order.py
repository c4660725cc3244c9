"""Primitives are submitted to lavapipe's BVH builder in Morton order (it splits at the median in
submission order): the order is a permutation, spatially coherent, and rendering does not
depend on the order a mesh arrives in."""

from __future__ import annotations

import numpy as np

from oracle.bench.scaling import sphere_mesh
from scenes.model import Camera, EnvMap, Instance, Material, Scene
from scenes.settings import RenderSettings
from vulkan_pt import _core
from vulkan_pt.renderer import PassOptions, Renderer


def centroids(mesh) -> np.ndarray:
    return mesh.positions[mesh.indices].mean(axis=1).astype(np.float32)


def test_morton_order_is_a_coherent_permutation():
    c = centroids(sphere_mesh(20_000))  # triangles arrive shuffled
    order = _core.morton_order(np.ascontiguousarray(c))
    np.testing.assert_array_equal(np.sort(order), np.arange(len(c)))
    step_before = np.linalg.norm(np.diff(c, axis=0), axis=1).mean()
    step_after = np.linalg.norm(np.diff(c[order], axis=0), axis=1).mean()
    assert step_after < 0.1 * step_before  # neighbours in submission order are near in space


def scene_with(mesh) -> Scene:
    to_world = np.eye(4)
    to_world[2, 3] = -3.0
    sky = np.ones((8, 16, 3), dtype=np.float32)
    sky[:4] *= 3.0  # brighter above: the sphere is shaded, not flat
    return Scene(meshes=[mesh], instances=[Instance(0, to_world)],
                 materials=[Material(metallic=0.0, roughness=0.5)],
                 camera=Camera(np.eye(4), 0.8), env=EnvMap(sky))


def test_rendering_does_not_depend_on_submission_order(vk_context):
    shuffled = sphere_mesh(20_000)
    ordered = sphere_mesh(20_000)
    ordered.indices = ordered.indices[np.argsort(ordered.indices[:, 0], kind="stable")]
    images = []
    for mesh in (shuffled, ordered):
        r = Renderer(scene_with(mesh), RenderSettings(width=32, height=32, spp=4),
                     PassOptions(max_clamp=0.0), context=vk_context)
        r.render(4)
        images.append(r.accumulation())
    assert images[0].max() > 0
    np.testing.assert_allclose(images[0], images[1], rtol=1e-5, atol=1e-6)


def test_median_split_order_cuts_along_the_longest_axis():
    """The first ceil(n / 2) points (lavapipe's left child) lie on one side of the cut along
    the longest axis, recursively at the root's children too."""
    rng = np.random.default_rng(3)
    c = (rng.random((1001, 3)) * [4.0, 1.0, 2.0]).astype(np.float32)  # x is the longest axis
    order = _core.median_split_order(np.ascontiguousarray(c))
    np.testing.assert_array_equal(np.sort(order), np.arange(len(c)))
    left, right = c[order[:501]], c[order[501:]]
    assert left[:, 0].max() <= right[:, 0].min()
    axis = int(np.argmax(np.ptp(left, axis=0)))  # the left child's own cut: 251 | 250
    assert left[:251, axis].max() <= left[251:, axis].min()


def test_rendering_is_the_same_in_either_primitive_order(vk_context):
    images = []
    for order in ("median", "morton"):
        r = Renderer(scene_with(sphere_mesh(20_000)), RenderSettings(width=32, height=32, spp=4),
                     PassOptions(max_clamp=0.0, primitive_order=order), context=vk_context)
        r.render(4)
        images.append(r.accumulation())
    assert images[0].max() > 0
    np.testing.assert_allclose(images[0], images[1], rtol=1e-5, atol=1e-6)
