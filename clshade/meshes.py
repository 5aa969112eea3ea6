"""Meshes: reading mesh files with trimesh, and the normals a `Mesh` carries.

Everything here works in float64. Errors are `SceneError`s whose message starts with a caller-given prefix
(`where`), so the scene loader can name the scene file and key (`scene.toml: mesh[0]`) and code-built scenes can
name the mesh.

trimesh (and SciPy with it) is imported only where a file is read: its import takes about half a second, which a
scene of inline or generated meshes, such as the built-in one, never needs.
"""
from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple, Optional

import numpy as np
from numpy.typing import ArrayLike

from clshade.errors import SceneError
from clshade.scene import Material, Mesh

if TYPE_CHECKING:
    import trimesh

NORMALS = ("vertex", "face", "file")

# np.linalg.cond of the model matrix's upper 3x3 must stay below this (the scene-file contract).
MAX_CONDITION = 1e12


class MeshArrays(NamedTuple):
    """Geometry read from a mesh file, in object space.

    positions: (V, 3) float64, finite; faces: (F, 3) int64, F >= 1, each index in [0, V);
    vertex_normals: (V, 3) float64, finite, as the file gives them (not normalized), or None if not asked for.
    """

    positions: np.ndarray
    faces: np.ndarray
    vertex_normals: Optional[np.ndarray]


# ---------------------------------------------------------------------------------------------------------------
# Normals


def normalize_rows(vectors: np.ndarray) -> np.ndarray:
    """Each row of an (N, 3) float64 array scaled to unit length; rows of length 0 stay exactly 0.

    Each row is first divided by the power of two nearest its largest component: that is exact, so the result
    equals the plain v / |v| wherever that is representable, and the squares can neither overflow nor underflow.
    """
    _, exponent = np.frexp(np.max(np.abs(vectors), axis=1))
    scaled = np.ldexp(vectors, -exponent[:, None])
    length = np.sqrt(np.einsum("ij,ij->i", scaled, scaled))
    unit = np.zeros_like(scaled)
    nonzero = length > 0
    unit[nonzero] = scaled[nonzero] / length[nonzero, None]
    return unit


def _face_crosses(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(p1 - p0) x (p2 - p0) per face, (F, 3) float64, up to one power-of-two factor shared by all faces.

    The positions are scaled by a power of two so the largest coordinate is below 1: exact, and it keeps the
    edges and their cross products finite for any finite input (directions and relative sizes are unchanged).
    """
    largest = np.max(np.abs(positions)) if positions.size else 0.0
    _, exponent = np.frexp(largest)
    scaled = np.ldexp(positions, -exponent)
    p0, p1, p2 = (scaled[faces[:, k]] for k in range(3))
    return np.cross(p1 - p0, p2 - p0)


def face_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """normalize((p1 - p0) x (p2 - p0)) per face: (F, 3) float64, exactly zero for degenerate faces.

    positions: (V, 3) float64; faces: (F, 3) int64.
    """
    return normalize_rows(_face_crosses(positions, faces))


def welded_vertex_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Smooth vertex normals: (V, 3) float64, unit length or exactly zero.

    Each vertex gets the normalized sum of the unnormalized face normals (area-weighted) of every face around
    its position, where all vertices at exactly the same position count as one (so a vertex split along a
    texture seam makes no crease). Zero where that sum is zero or where no face uses the vertex.
    """
    # np.unique compares by value, so -0.0 and 0.0 are the same position.
    _, group = np.unique(positions, axis=0, return_inverse=True)
    group = group.reshape(-1)
    group_count = int(group.max()) + 1 if group.size else 0
    crosses = _face_crosses(positions, faces)
    corner_group = group[faces].reshape(-1)
    corner_cross = np.repeat(crosses, 3, axis=0)
    sums = np.stack([np.bincount(corner_group, weights=corner_cross[:, c], minlength=group_count)
                     for c in range(3)], axis=1)
    normals = normalize_rows(sums[group])
    used = np.zeros(len(positions), dtype=bool)
    used[faces.reshape(-1)] = True
    normals[~used] = 0.0
    return normals


# ---------------------------------------------------------------------------------------------------------------
# Checks shared by code-built and file-read meshes. `prefix` is the message's start, up to its ": ".


def _check_rows(prefix: str, rows: ArrayLike, what: str = "vertex coordinates") -> np.ndarray:
    """rows (positions or normals) as a finite (N, 3) float64 array."""
    try:
        array = np.array(rows, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise SceneError(f"{prefix}: expected an (N, 3) array of numbers ({exc})") from exc
    if array.ndim != 2 or array.shape[1] != 3:
        raise SceneError(f"{prefix}: expected an (N, 3) array of numbers, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise SceneError(f"{prefix}: {what} must be finite")
    return array


def _check_faces(prefix: str, faces: ArrayLike, vertex_count: int) -> np.ndarray:
    """faces as an (F, 3) int64 array, F >= 1, each index in [0, vertex_count)."""
    try:
        array = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise SceneError(f"{prefix}: expected an (F, 3) array of vertex indices ({exc})") from exc
    if array.size == 0:
        raise SceneError(f"{prefix}: has no triangles")
    if array.ndim != 2 or array.shape[1] != 3:
        raise SceneError(f"{prefix}: expected an (F, 3) array of vertex indices, got shape {array.shape}")
    if array.dtype.kind not in "iu":
        raise SceneError(f"{prefix}: face indices must be integers, got {array.dtype}")
    if array.min() < 0:
        raise SceneError(f"{prefix}: face index {array.min()} is negative")
    if array.max() >= vertex_count:
        raise SceneError(f"{prefix}: face index {array.max()} out of range for {vertex_count} vertices")
    return array.astype(np.int64)


def _check_vertex_normals(prefix: str, normals: ArrayLike, vertex_count: int) -> np.ndarray:
    """normals as a finite (vertex_count, 3) float64 array."""
    array = _check_rows(prefix, normals, "vertex normals")
    if len(array) != vertex_count:
        raise SceneError(f"{prefix}: expected {vertex_count} normals (one per vertex), got {len(array)}")
    return array


def check_matrix(prefix: str, matrix: ArrayLike) -> np.ndarray:
    """A model matrix as a (4, 4) float64 array: finite, affine (bottom row exactly 0 0 0 1), and invertible in
    practice (condition number of the upper 3x3 below 1e12)."""
    try:
        array = np.array(matrix, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise SceneError(f"{prefix}: expected 4 rows of 4 numbers ({exc})") from exc
    if array.shape != (4, 4):
        raise SceneError(f"{prefix}: expected 4 rows of 4 numbers, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise SceneError(f"{prefix}: must be finite")
    if not np.array_equal(array[3], [0.0, 0.0, 0.0, 1.0]):
        raise SceneError(f"{prefix}: bottom row must be [0, 0, 0, 1] (affine), got {array[3].tolist()}")
    try:
        condition = float(np.linalg.cond(array[:3, :3]))
    except np.linalg.LinAlgError:
        condition = np.inf
    # `not <` also catches a NaN condition number.
    if not condition < MAX_CONDITION:
        raise SceneError(f"{prefix}: upper 3x3 is singular or nearly so "
                         f"(condition number {condition:.3g}, must be < {MAX_CONDITION:.0e})")
    return array


# ---------------------------------------------------------------------------------------------------------------
# Building a Mesh


def used_bounds(positions: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) corners of the bounding box of the vertices that faces use (unused ones do not count)."""
    used = positions[np.unique(faces)]
    return used.min(axis=0), used.max(axis=0)


def _fit(where: str, positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """positions moved and uniformly scaled so the bounding box of the vertices faces use is centred at the
    origin with its longest side 2."""
    low, high = used_bounds(positions, faces)
    # Halves first, so neither the centre nor the extent overflows for coordinates near the float64 limit.
    centre = low * 0.5 + high * 0.5
    half_extent = float(np.max(high * 0.5 - low * 0.5))
    if half_extent == 0.0:
        raise SceneError(f"{where}.fit: the vertices faces use are all at one point, so there is nothing to fit")
    with np.errstate(over="ignore", invalid="ignore"):   # checked just below
        fitted = (positions - centre) / half_extent
    if not np.isfinite(fitted).all():
        # Only vertices no face uses can land here (used ones end in [-1, 1]).
        raise SceneError(f"{where}.fit: vertices that no face uses are too far away to scale")
    return fitted


def make_mesh(name: str, positions: ArrayLike, faces: ArrayLike, *, normals: str = "vertex",
              vertex_normals: Optional[ArrayLike] = None, matrix: Optional[ArrayLike] = None,
              material: Optional[Material] = None, fit: bool = False, where: Optional[str] = None) -> Mesh:
    """A validated `Mesh` with its normals computed.

    positions: (V, 3) numbers, finite; faces: (F, 3) integers, F >= 1, each in [0, V), counter-clockwise front;
    normals: "vertex" (smooth, welded by exact position), "face" (flat: the mesh is unwelded so each triangle
    has its own three vertices) or "file" (the given `vertex_normals`, (V, 3), normalized; required for "file"
    and refused otherwise); matrix: (4, 4) affine model matrix for column vectors (default identity);
    fit: first centre the used vertices' bounding box at the origin and scale its longest side to 2.
    where: start of error messages (default `name`), e.g. "scene.toml: mesh[0]"; keys are appended with ".".
    Raises SceneError for any invalid value.
    """
    where = name if where is None else where
    if normals not in NORMALS:
        raise SceneError(f'{where}.normals: expected one of "vertex", "face", "file", got {normals!r}')
    if not isinstance(fit, bool):
        raise SceneError(f"{where}.fit: expected true or false, got {fit!r}")
    positions = _check_rows(f"{where}.vertices", positions)
    faces = _check_faces(f"{where}.faces", faces, len(positions))
    if normals == "file" and vertex_normals is None:
        raise SceneError(f'{where}.vertex_normals: required key missing (normals = "file")')
    if normals != "file" and vertex_normals is not None:
        raise SceneError(f'{where}.vertex_normals: given, but normals is not "file"')
    model = np.eye(4) if matrix is None else check_matrix(f"{where}.matrix", matrix)
    if fit:
        positions = _fit(where, positions, faces)

    flat = face_normals(positions, faces)
    if normals == "face":
        positions = positions[faces].reshape(-1, 3)
        faces = np.arange(3 * len(faces), dtype=np.int64).reshape(-1, 3)
        per_vertex = np.repeat(flat, 3, axis=0)
    elif normals == "file":
        per_vertex = normalize_rows(_check_vertex_normals(f"{where}.vertex_normals", vertex_normals,
                                                           len(positions)))
    else:
        per_vertex = welded_vertex_normals(positions, faces)
    return Mesh(name=name, positions=positions, faces=faces, vertex_normals=per_vertex, face_normals=flat,
                matrix=model, material=Material() if material is None else material)


# ---------------------------------------------------------------------------------------------------------------
# Reading mesh files


def _file_normals(geometry: trimesh.Trimesh) -> Optional[np.ndarray]:
    """The vertex normals stored in the file, or None when it has none.

    trimesh computes `vertex_normals` on first access when the file gave none, so ask its cache whether the
    loader stored some (trimesh's own exporters decide the same way).
    """
    if "vertex_normals" not in geometry._cache:
        return None
    return np.asarray(geometry.vertex_normals, dtype=np.float64)


def _unused_visuals(geometry: trimesh.Trimesh) -> set[str]:
    """Names of the appearance data a geometry carries that clshade does not use."""
    import trimesh
    visual = geometry.visual
    if isinstance(visual, trimesh.visual.TextureVisuals):
        return {"textures or materials"}
    if visual is not None and visual.kind in ("vertex", "face"):
        return {"colours"}
    return set()


def _instances_in_file_order(scene: trimesh.Scene, file_type: str) -> list[tuple[np.ndarray, trimesh.Trimesh]]:
    """(4x4 transform, triangle geometry) per instance, in the order the file lists them.

    trimesh 5.2.4 keeps the file's mesh (and primitive) order in `scene.geometry`, except for OBJ, whose
    sections it builds last first; its node graph lists glTF nodes last first (it walks them with a stack).
    So instances are ordered by their geometry's place in the file, then by node in file order.
    Geometry without triangles (points, lines, an empty mesh) is left out.
    """
    import trimesh
    geometry_names = list(scene.geometry)
    if file_type == "obj":
        geometry_names.reverse()
    rank = {name: index for index, name in enumerate(geometry_names)}
    nodes = list(reversed(scene.graph.nodes_geometry))
    instances = [scene.graph[node] for node in nodes]
    instances = [(transform, name) for transform, name in instances
                 if isinstance(scene.geometry.get(name), trimesh.Trimesh) and len(scene.geometry[name].faces)]
    instances.sort(key=lambda instance: rank[instance[1]])   # stable: ties keep node order
    return [(np.asarray(transform, dtype=np.float64), scene.geometry[name]) for transform, name in instances]


def _load_trimesh_scene(path: Path, file_type: str, where: str) -> trimesh.Scene:
    """The file as a trimesh.Scene, loaded without any processing that would alter its geometry."""
    import trimesh
    if file_type not in trimesh.available_formats():
        raise SceneError(f"{where}: not a mesh file type trimesh reads (.{file_type})")
    if path.is_dir():
        raise SceneError(f"{where}: is a directory, not a mesh file")
    try:
        stream = path.open("rb")
    except FileNotFoundError as exc:
        raise SceneError(f"{where}: no such file") from exc
    except (OSError, ValueError) as exc:   # ValueError: a path with a NUL byte
        raise SceneError(f"{where}: cannot read: {getattr(exc, 'strerror', None) or exc}") from exc
    with stream:
        try:
            # process=False and maintain_order=True: no merging, no removed faces, no reordering;
            # group_material=False: OBJ faces are not regrouped by material.
            # Materials are loaded (not skipped) only so that we can say they are unused.
            return trimesh.load_scene(stream, file_type=file_type,
                                      resolver=trimesh.resolvers.FilePathResolver(str(path.absolute())),
                                      process=False, maintain_order=True, group_material=False)
        except Exception as exc:   # trimesh's parsers raise anything (IndexError, KeyError, struct.error...)
            raise SceneError(f"{where}: not a mesh trimesh can read") from exc


def read_mesh_file(path: Path, where: str, *, with_normals: bool) -> MeshArrays:
    """Read a mesh file (any format trimesh loads) as one triangle mesh in object space.

    Several geometries are joined in file order with their node transforms applied (a transform that mirrors
    reverses its triangles' winding, so their front stays front, as glTF specifies). File normals are taken only
    when `with_normals` (normals = "file"); it is then an error if the file has none. Vertex colours, textures
    and materials are not used: one warning says so. where: message prefix, e.g.
    "scene.toml: mesh[0].path: bunny.obj".
    """
    import trimesh
    file_type = trimesh.util.split_extension(path.name).lower()
    scene = _load_trimesh_scene(path, file_type, where)
    instances = _instances_in_file_order(scene, file_type)
    if not instances:
        raise SceneError(f"{where}: has no triangles")

    positions, faces, normals, unused = [], [], [], set()
    offset = 0
    for transform, geometry in instances:
        vertices = np.asarray(geometry.vertices, dtype=np.float64)
        # Checked per geometry: once offset, an index past its own vertices would land in the next geometry's.
        triangles = _check_faces(where, np.asarray(geometry.faces).reshape(-1, 3), len(vertices))
        linear = transform[:3, :3]
        if np.linalg.det(linear) < 0:
            triangles = triangles[:, ::-1]
        with np.errstate(over="ignore", invalid="ignore"):   # _check_rows below refuses non-finite results
            positions.append(vertices @ linear.T + transform[:3, 3])
        faces.append(triangles + offset)
        offset += len(vertices)
        unused |= _unused_visuals(geometry)
        if with_normals:
            normals.append(_transformed_file_normals(where, geometry, linear))

    if unused:
        warnings.warn(f"{where}: has {' and '.join(sorted(unused))}, which clshade does not use", stacklevel=2)
    all_positions = _check_rows(where, np.concatenate(positions))
    all_normals = None
    if with_normals:
        all_normals = _check_vertex_normals(where, np.concatenate(normals), len(all_positions))
    return MeshArrays(all_positions, np.concatenate(faces), all_normals)


def _transformed_file_normals(where: str, geometry: trimesh.Trimesh, linear: np.ndarray) -> np.ndarray:
    """The geometry's file normals taken to the joined mesh's space by the inverse transpose of its node's
    linear part (not normalized: that happens once, for the whole mesh)."""
    file_normals = _file_normals(geometry)
    if file_normals is None:
        raise SceneError(f'{where}: has no vertex normals, which normals = "file" needs')
    try:
        inverse = np.linalg.inv(linear)
    except np.linalg.LinAlgError as exc:
        raise SceneError(f"{where}: a node transform is singular, so its normals cannot be transformed") from exc
    # Row vectors: (inverse^T n^T)^T = n inverse.
    return file_normals @ inverse
