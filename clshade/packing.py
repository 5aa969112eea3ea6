"""A scene as the kernels' arrays: meshes joined and recentred, each mesh's transforms, the direct lights, and
the materials with the ambient lights folded in. NumPy only; clshade.buffers puts them on the device."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from clshade import layout
from clshade.constants import FAR_LIGHT
from clshade.meshes import used_bounds
from clshade.scene import Scene
from clshade.transforms import normal_matrix, projection, translation, view_rotation

FLOAT32_MAX = float(np.finfo(np.float32).max)


def finite32(values) -> np.ndarray:
    """Values for a float32 buffer: what exceeds float32 saturates at its maximum instead of becoming inf
    (inf * 0 would be NaN in the kernels); a shininess of 1e39 or a light of 1e300 stay what they mean."""
    return np.minimum(np.asarray(values, dtype=np.float64), FLOAT32_MAX)


def _float4(rows: np.ndarray, w: float = 0.0) -> np.ndarray:
    out = np.full((len(rows), 4), w, dtype=np.float32)
    out[:, :3] = rows
    return out


class PackedMeshes(NamedTuple):
    """The scene's meshes joined: vertices in recentred object space, faces indexing the joined vertices."""
    object_positions: np.ndarray   # (V, 4) float32, w = 1
    object_normals: np.ndarray     # (V, 4) float32
    vertex_mesh: np.ndarray        # (V,) int32: each vertex's mesh index
    faces: np.ndarray              # (T, 4) int32: vertex indices, .w = mesh index
    face_normals: np.ndarray       # (T, 4) float32
    centres: tuple[np.ndarray, ...]   # each mesh's recentring offset, float64


def pack_meshes(scene: Scene) -> PackedMeshes:
    """Each mesh recentred on its bounding-box centre in float64, so that float32 positions stay small."""
    positions, normals, vertex_mesh, faces, face_normals, centres = [], [], [], [], [], []
    base = 0
    for index, mesh in enumerate(scene.meshes):
        # an unused vertex far away must not coarsen the rest
        low, high = used_bounds(mesh.positions, mesh.faces)
        centre = low * 0.5 + high * 0.5
        centres.append(centre)
        positions.append(_float4(mesh.positions - centre, 1.0))
        normals.append(_float4(mesh.vertex_normals))
        vertex_mesh.append(np.full(len(mesh.positions), index, dtype=np.int32))
        face = np.empty((len(mesh.faces), 4), dtype=np.int32)
        face[:, :3] = mesh.faces + base
        face[:, 3] = index
        faces.append(face)
        face_normals.append(_float4(mesh.face_normals))
        base += len(mesh.positions)
    return PackedMeshes(np.concatenate(positions), np.concatenate(normals), np.concatenate(vertex_mesh),
                        np.concatenate(faces), np.concatenate(face_normals), tuple(centres))


def pack_xforms(scene: Scene, centres: tuple[np.ndarray, ...]) -> np.ndarray:
    """Each mesh's mesh_xform_t: recentred object space -> eye-relative world space and -> clip space, composed
    in float64."""
    cam = scene.camera
    eye = np.asarray(cam.eye, dtype=np.float64)
    out = scene.output
    view_projection = projection(cam, out.width, out.height) @ view_rotation(cam)
    xforms = np.zeros(len(scene.meshes), dtype=layout.mesh_xform_dtype)
    for index, (mesh, centre) in enumerate(zip(scene.meshes, centres)):
        model = translation(-eye) @ mesh.matrix @ translation(centre)
        xforms[index]["model"] = model[:3]
        xforms[index]["mvp"] = view_projection @ model
        xforms[index]["normal"][:, :3] = normal_matrix(mesh.matrix)
    return xforms


def pack_lights(scene: Scene) -> np.ndarray:
    """The direct lights' light_t records, positions relative to the eye."""
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    direct = []
    for light in scene.lights:
        if light.type == "ambient":
            continue
        record = np.zeros((), dtype=layout.light_dtype)
        if light.type == "point":
            offset = np.asarray(light.position, dtype=np.float64) - eye
            distance = np.linalg.norm(offset)
            record["type"] = layout.LIGHT_POINT
            record["position"][:3] = offset * (FAR_LIGHT / distance) if distance > FAR_LIGHT else offset
            record["attenuation"][:3] = finite32(light.attenuation)
        else:
            direction = np.asarray(light.direction, dtype=np.float64)
            record["type"] = layout.LIGHT_DIRECTIONAL
            record["position"][:3] = direction / np.linalg.norm(direction)
        record["diffuse"][:3] = finite32(light.diffuse)
        record["specular"][:3] = finite32(light.specular)
        direct.append(record)
    return np.array(direct, dtype=layout.light_dtype)


def pack_materials(scene: Scene) -> np.ndarray:
    """Each mesh's material_t, its ambient term premultiplied by the ambient lights' sum."""
    ambient = np.zeros(3)
    for light in scene.lights:
        if light.type == "ambient":
            ambient += light.color
    materials = np.zeros(len(scene.meshes), dtype=layout.material_dtype)
    for index, mesh in enumerate(scene.meshes):
        m = mesh.material
        materials[index]["ambient"][:3] = finite32(np.asarray(m.ka) * ambient)
        materials[index]["kd"][:3] = finite32(m.kd)
        materials[index]["ks"][:3] = finite32(m.ks)
        materials[index]["alpha"] = finite32(m.shininess)
        materials[index]["beta"] = finite32(m.blinn_shininess)
    return materials
