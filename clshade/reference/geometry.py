"""The reference renderer's camera and scene preparation: GLU matrices, every triangle to eye-relative world
space in float64, normals by the inverse transpose, clip coordinates."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clshade.scene import Material, Scene


# --------------------------------------------------------------------------------------------------------
# Camera


def look_at(eye, target, up) -> np.ndarray:
    """gluLookAt(eye, target, up) as a (4, 4) float64 matrix (column vectors: p_eye = V p_world)."""
    eye = np.asarray(eye, dtype=np.float64)
    rotation = look_at_rotation(eye, target, up)
    view = np.eye(4)
    view[:3, :3] = rotation
    view[:3, 3] = -rotation @ eye
    return view


def look_at_rotation(eye, target, up) -> np.ndarray:
    """The (3, 3) rotation of gluLookAt: rows s, u, -f. Applied to eye-relative points (p - eye)."""
    eye, target, up = (np.asarray(a, dtype=np.float64) for a in (eye, target, up))
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    return np.array([s, u, -f])


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective(fov_y degrees, aspect, near, far) as a (4, 4) float64 matrix (eye -> clip space)."""
    f = 1.0 / np.tan(np.radians(fov_y) / 2.0)
    return np.array([
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
        [0.0, 0.0, -1.0, 0.0],
    ])


# --------------------------------------------------------------------------------------------------------
# Geometry: all triangles of the scene in one set of arrays


@dataclass(frozen=True)
class _Triangles:
    """Every triangle of the scene, numbered across meshes in file order (T triangles).

    positions: (T, 3, 3) world positions relative to the eye; normals: (T, 3, 3) world vertex normals, unit,
    with "no direction" already replaced by the face normal; face_normals: (T, 3) world, unit or zero
    (degenerate); clip: (T, 3, 4) clip coordinates; material: (T,) index into `materials`.
    """

    positions: np.ndarray
    normals: np.ndarray
    face_normals: np.ndarray
    clip: np.ndarray
    material: np.ndarray
    materials: tuple[Material, ...]


def _normalize_rows(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors along the last axis; exactly-zero vectors stay zero (they mean "no direction")."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


def _prepare(scene: Scene) -> _Triangles:
    """Transform every mesh to eye-relative world space and clip space (float64)."""
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    cam = scene.camera
    width, height = scene.output.width, scene.output.height
    view_rotation = look_at_rotation(cam.eye, cam.target, cam.up)
    projection = perspective(cam.fov_y, width / height, cam.near, cam.far)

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
    eye_space = positions @ view_rotation.T                         # eye-relative, so no translation
    homogeneous = np.concatenate([eye_space, np.ones(eye_space.shape[:-1] + (1,))], axis=-1)
    clip = homogeneous @ projection.T
    return _Triangles(
        positions=positions,
        normals=np.concatenate(normals) if normals else np.zeros((0, 3, 3)),
        face_normals=np.concatenate(face_normals) if face_normals else np.zeros((0, 3)),
        clip=clip,
        material=np.concatenate(materials_idx) if materials_idx else np.zeros(0, dtype=np.int64),
        materials=tuple(mesh.material for mesh in scene.meshes),
    )
