"""Cameras (perspective, the chosen one only) and KHR_lights_punctual directional lights."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from scenes.gltf.reader import GltfReader
from scenes.model import (
    Camera,
    DirectionalLight,
)


class CameraLightReader(GltfReader):
    """The chosen camera and the directional lights."""

    def _choose_camera(self) -> None:
        """Only the chosen camera is read: a broken camera the render does not use is no error."""
        choice = self.camera_choice
        if choice == "auto" or (not self._camera_nodes and choice is None):
            return
        nodes = self.doc["nodes"]
        if choice is None:
            chosen = self._camera_nodes[0]
        elif choice.isdigit():
            cam = int(choice)
            count = len(self.doc.get("cameras", []))
            if cam >= count:
                raise self._error(f"--camera {cam}: out of range ({count} cameras)")
            matches = [c for c in self._camera_nodes if nodes[c[0]]["camera"] == cam]
            if not matches:
                raise self._error(f"--camera {cam}: no node of the scene carries camera {cam}")
            chosen = matches[0]
        else:
            cameras = self.doc.get("cameras", [])

            def name_of(c: tuple[int, np.ndarray]) -> list[Any]:
                cam = nodes[c[0]]["camera"]
                own = cameras[cam].get("name") if isinstance(cam, int) and 0 <= cam < len(
                    cameras) and isinstance(cameras[cam], dict) else None
                return [own, nodes[c[0]].get("name")]

            matches = [c for c in self._camera_nodes if choice in name_of(c)]
            if not matches:
                known = sorted({str(n) for c in self._camera_nodes for n in name_of(c) if n})
                raise self._error(f"--camera {choice!r}: no camera or camera node of that name "
                                  f"(named: {', '.join(known) or 'none'})")
            chosen = matches[0]
        index, to_world = chosen
        self.scene.camera = self._camera(nodes[index]["camera"], index, to_world)

    def _camera(self, cam_index: Any, node_index: int, to_world: np.ndarray) -> Camera:
        cam = self._item("cameras", cam_index, f"node {node_index}")
        label = f"camera {cam_index} ({cam.get('name', 'unnamed')}) on node {node_index}"
        if cam.get("type") != "perspective":
            kind = cam.get("type")
            raise self._error(f"{label}: {kind!r} cameras unsupported (perspective only)")
        persp = cam.get("perspective", {})
        yfov = float(persp.get("yfov", float("nan")))
        znear = float(persp.get("znear", float("nan")))
        if not 0.0 < yfov < math.pi:
            raise self._error(f"{label}: yfov {yfov} must be in (0, pi) radians")
        if not znear > 0.0 or not math.isfinite(znear):
            raise self._error(f"{label}: znear {znear} must be positive")
        if "zfar" in persp and not float(persp["zfar"]) > znear:
            raise self._error(f"{label}: zfar {persp['zfar']} must be greater than znear {znear}")
        # Cameras ignore the node's scale (glTF spec); keep only the rotation and translation.
        linear = to_world[:3, :3]
        u, sigma, vt = np.linalg.svd(linear)
        if sigma[-1] < 1e-12 * max(sigma[0], 1e-300):
            raise self._error(f"{label}: degenerate (zero-scale) camera transform")
        rotation = u @ vt
        if np.linalg.det(rotation) < 0.0:
            raise self._error(f"{label}: camera transform mirrors the image (negative scale)")
        matrix = np.eye(4)
        matrix[:3, :3] = rotation
        matrix[:3, 3] = to_world[:3, 3]
        return Camera(to_world=matrix, yfov=yfov, znear=znear)

    def _light(self, light_index: Any, node_index: int, to_world: np.ndarray) -> None:
        lights = self.doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
        if not isinstance(light_index, int) or not 0 <= light_index < len(lights):
            raise self._error(
                f"node {node_index} refers to KHR_lights_punctual light {light_index}, "
                f"out of range ({len(lights)} lights)"
            )
        light = lights[light_index]
        kind = light.get("type")
        label = f"light {light_index} ({light.get('name', 'unnamed')}, {kind})"
        if kind != "directional":
            self._warn(f"{label} on node {node_index} ignored: only directional lights supported")
            return
        color = self._vector(light.get("color", [1, 1, 1]), 3, f"{label} color")
        intensity = float(light.get("intensity", 1.0))
        if not math.isfinite(intensity) or intensity < 0.0 or np.any(color < 0.0):
            raise self._error(f"{label}: colour and intensity must be finite and non-negative")
        direction = to_world[:3, :3] @ np.array([0.0, 0.0, -1.0])
        norm = float(np.linalg.norm(direction))
        if not norm > 1e-12:
            raise self._error(f"{label} on node {node_index}: degenerate transform")
        irradiance = tuple(float(c) * intensity for c in color)
        self.scene.lights.append(
            DirectionalLight(direction=direction / norm, irradiance=irradiance)
        )
