"""The reference renderer's scene preparation: every triangle to eye-relative world space in float64, normals by
the inverse transpose, view depths and clip coordinates through the camera's own matrices (camera.py)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clshade.reference.camera import _View, camera_view
from clshade.scene import Material, Scene


# --------------------------------------------------------------------------------------------------------
# Geometry: all triangles of the scene in one set of arrays


@dataclass(frozen=True)
class _Triangles:
    """Every triangle of the scene, numbered across meshes in file order (T triangles).

    positions: (T, 3, 3) world positions relative to the eye; normals: (T, 3, 3) world vertex normals, unit,
    with "no direction" already replaced by the face normal; face_normals: (T, 3) world, unit or zero
    (degenerate); depths: (T, 3) each vertex's distance from the eye along the viewing axis (eye-space -z,
    OpenCV's Xc.z); clip: (T, 3, 4) clip coordinates; material: (T,) index into `materials`, which is the
    index of the triangle's mesh; view: the camera's `_View`.
    """

    positions: np.ndarray
    normals: np.ndarray
    face_normals: np.ndarray
    depths: np.ndarray
    clip: np.ndarray
    material: np.ndarray
    materials: tuple[Material, ...]
    view: _View


def _normalize_rows(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors along the last axis; exactly-zero vectors stay zero (they mean "no direction")."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


def _prepare(scene: Scene) -> _Triangles:
    """Transform every mesh to eye-relative world space, view space and clip space (float64), for any of the
    camera forms (perspective, orthographic, OpenCV): all of them relative to `camera.eye`."""
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    view = camera_view(scene.camera, scene.output.width, scene.output.height)

    positions, normals, face_normals, materials_idx = [], [], [], []
    for index, mesh in enumerate(scene.meshes):
        linear = np.asarray(mesh.matrix, dtype=np.float64)[:3, :3]
        # Subtract the eye from the translation before adding to the (small) object coordinates: a mesh and
        # camera both 1e5 from the origin then lose no more precision than a scene at the origin.
        offset = np.asarray(mesh.matrix, dtype=np.float64)[:3, 3] - eye
        normal_matrix = np.linalg.inv(linear).T
        faces = np.asarray(mesh.faces, dtype=np.int64)
        world = np.asarray(mesh.positions, dtype=np.float64) @ linear.T + offset
        vertex_n = _normalize_rows(np.asarray(mesh.vertex_normals, dtype=np.float64) @ normal_matrix.T)
        face_n = _normalize_rows(np.asarray(mesh.face_normals, dtype=np.float64) @ normal_matrix.T)
        corner_n = vertex_n[faces]                                  # (F, 3, 3)
        # Vertex normal with no direction: use the face normal of the triangle being drawn.
        no_direction = ~np.any(corner_n != 0.0, axis=-1)
        corner_n = np.where(no_direction[..., None], face_n[:, None, :], corner_n)
        positions.append(world[faces])
        normals.append(corner_n)
        face_normals.append(face_n)
        materials_idx.append(np.full(len(faces), index, dtype=np.int64))

    positions = np.concatenate(positions) if positions else np.zeros((0, 3, 3))
    eye_space = positions @ view.rotation.T                         # eye-relative, so no translation
    homogeneous = np.concatenate([eye_space, np.ones(eye_space.shape[:-1] + (1,))], axis=-1)
    clip = homogeneous @ view.projection.T
    return _Triangles(
        positions=positions,
        normals=np.concatenate(normals) if normals else np.zeros((0, 3, 3)),
        face_normals=np.concatenate(face_normals) if face_normals else np.zeros((0, 3)),
        depths=view.depth_sign * eye_space[..., 2],
        clip=clip,
        material=np.concatenate(materials_idx) if materials_idx else np.zeros(0, dtype=np.int64),
        materials=tuple(mesh.material for mesh in scene.meshes),
        view=view,
    )
