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
