"""Reading a scene file: TOML -> validated `Scene` (docs/scene-format.md describes the format).

Validation happens here, once (the size and `[shading]` with scene.py's checks): every later stage trusts the
Scene. Every problem is a `SceneError` whose message
starts with the scene file's name and then names the key, e.g.
`scene.toml: light[2].attenuation: expected 3 numbers, got 2`.
"""
from __future__ import annotations

import math
import operator
import os
import re
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np

from clshade import values as read
from clshade.errors import SceneError, UsageError
from clshade.meshes import NORMALS, check_matrix, make_mesh, normalize_rows, read_mesh_file
# the size and [shading] checks live with the Scene, whose with_options() uses them; the file's output and
# [shading] tables are read with them too, and callers find them here beside the other validators
from clshade.scene import (PROJECTIONS, Camera, Light, Material, Mesh, Output, Scene, Vec3, opencv_camera,
                           validate_samples, validate_shading, validate_size)

MIN_UP_SINE = 1e-6        # |unit(up) x unit(target - eye)| must be at least this
MAX_ROTATION_ERROR = 1e-6   # every entry of |R R^T - I| of camera.world_to_camera must be at most this

_TOP_KEYS = ("output", "camera", "shading", "mesh", "light")
_OUTPUT_KEYS = ("width", "height", "background", "samples")
# The keys of each [camera] form. OpenCV's is the form of a table with intrinsics or world_to_camera; otherwise
# `projection` says which. eye, target and up of an OpenCV Camera are derived, so they are no keys of its form.
_CAMERA_FORMS = {
    "perspective": ("projection", "eye", "target", "up", "fov_y", "near", "far"),
    "orthographic": ("projection", "eye", "target", "up", "ortho_height", "near", "far"),
    "OpenCV": ("intrinsics", "world_to_camera", "near", "far"),
}
_CAMERA_KEYS = tuple(dict.fromkeys(key for keys in _CAMERA_FORMS.values() for key in keys))
_MESH_KEYS = ("path", "vertices", "faces", "vertex_normals", "normals", "fit", "matrix", "material")
_INLINE_KEYS = ("vertices", "faces", "vertex_normals")
_MATERIAL_KEYS = ("ka", "kd", "ks", "shininess", "blinn_shininess")
_LIGHT_KEYS = {
    "ambient": ("type", "color"),
    "point": ("type", "position", "color", "diffuse", "specular", "attenuation"),
    "directional": ("type", "direction", "color", "diffuse", "specular"),
}
_ANY_LIGHT_KEY = tuple(dict.fromkeys(key for keys in _LIGHT_KEYS.values() for key in keys))
_LIGHT_ARTICLES = {"ambient": "an", "point": "a", "directional": "a"}

_SIZE_TEXT = re.compile(r"([0-9]+)[xX]([0-9]+)", re.ASCII)


# ---------------------------------------------------------------------------------------------------------------
# Public validators, also used by `Renderer` and `Renderer.update`


def validate_camera(scene_name: str, camera: Any) -> Camera:
    """A code-built `Camera` (e.g. for `Renderer.update`, or from `Camera.from_opencv`) checked by the scene
    file's rules, as the `[camera]` table of its own form.

    An OpenCV camera's table is its intrinsics, world_to_camera, near and far: its eye, target and up are derived
    again from them. fov_y, which every Camera has, is left out where the form has none (OpenCV's, orthographic).
    A `projection` or `ortho_height` its form does not take stays in the table, to be refused (an OpenCV camera
    that is also orthographic, a perspective one with an ortho_height).
    """
    if not isinstance(camera, Camera):
        raise read.error(scene_name, "camera", f"expected a Camera, got {read.show(camera)}")
    if camera.intrinsics is not None or camera.world_to_camera is not None:
        unused = ("eye", "target", "up", "fov_y") + (("projection",) if camera.projection == "perspective" else ())
    else:
        unused = ("fov_y",) if camera.projection == "orthographic" else ()
    table = {field: value for field, value in camera.__dict__.items() if value is not None and field not in unused}
    return _camera(scene_name, table)


def validate_lights(scene_name: str, lights: Any) -> tuple[Light, ...]:
    """Code-built `Light`s (e.g. for `Renderer.update`) checked by the scene file's rules.

    A light's keys are those of its type; `position` or `direction` set on a light of another type is an error.
    """
    checked = []
    for index, light in enumerate(read.array(scene_name, "light", lights, "Lights")):
        if not isinstance(light, Light):
            raise read.error(scene_name, f"light[{index}]", f"expected a Light, got {read.show(light)}")
        allowed = _LIGHT_KEYS.get(light.type, ()) if isinstance(light.type, str) else ()
        table = {field: value for field, value in light.__dict__.items()
                 if value is not None and (field in ("type", "position", "direction") or field in allowed)}
        checked.append(_light(scene_name, index, table))
    return tuple(checked)


def validate_crop(crop: Any, width: int, height: int) -> tuple[int, int, int, int]:
    """(x0, y0, width, height) of a rectangle inside a width x height image; None is the whole image."""
    if crop is None:
        return 0, 0, width, height
    try:
        if isinstance(crop, (str, bytes)) or len(crop) != 4 or any(isinstance(c, bool) for c in crop):
            raise TypeError
        x0, y0, w, h = (operator.index(c) for c in crop)
    except TypeError:
        raise UsageError(f"crop: expected 4 integers (x0, y0, width, height), got {crop!r}") from None
    if w <= 0 or h <= 0:
        raise UsageError(f"crop: width and height must be positive, got {crop!r}")
    if x0 < 0 or y0 < 0 or x0 + w > width or y0 + h > height:
        raise UsageError(f"crop: {crop!r} is not inside the {width}x{height} image")
    return x0, y0, w, h


def validate_built_scene(scene: Scene) -> Scene:
    """A Scene built in code (meshes by `meshes.make_mesh`), its output, camera, lights and shading checked by
    the scene file's rules."""
    width, height = validate_size(scene.name, (scene.output.width, scene.output.height), key_prefix="output.")
    background = scene.output.background
    if len(background) != 3 or not all(read.is_number(c) and 0.0 <= c <= 1.0 for c in background):
        raise read.error(scene.name, "output.background",
                         f"expected 3 numbers in [0, 1], got {read.show(background)}")
    samples = validate_samples(scene.name, scene.output.samples, "output.samples")
    if not scene.meshes:
        raise read.error(scene.name, "mesh", "at least one mesh is required")
    return replace(scene, output=Output(width, height, tuple(float(c) for c in background), samples),
                   camera=validate_camera(scene.name, scene.camera),
                   lights=validate_lights(scene.name, scene.lights),
                   shading=validate_shading(scene.name, dict(scene.shading.__dict__)))


def parse_size(text: str) -> tuple[int, int]:
    """A CLI size such as "640x480" -> (640, 480). Only the form is checked here; `validate_size` checks range."""
    match = _SIZE_TEXT.fullmatch(text.strip()) if isinstance(text, str) else None
    try:
        if match is not None:
            return int(match[1]), int(match[2])
    except ValueError:   # more digits than int() converts: no size is that large anyway
        pass
    raise SceneError(f"--size: expected WIDTHxHEIGHT in pixels, such as 640x480, got {read.show(text)}")


# ---------------------------------------------------------------------------------------------------------------
# Sections


def _output(name: str, table: dict) -> Output:
    read.check_keys(name, "output.", table, _OUTPUT_KEYS)
    size = (read.required(name, "output.", table, "width"), read.required(name, "output.", table, "height"))
    width, height = validate_size(name, size, key_prefix="output.")
    samples = validate_samples(name, table["samples"], "output.samples") if "samples" in table else 1
    if "background" not in table:
        return Output(width, height, samples=samples)
    background = read.vec3(name, "output.background", table["background"])
    for i, channel in enumerate(background):
        if not 0.0 <= channel <= 1.0:
            raise read.error(name, f"output.background[{i}]",
                             f"must be in [0, 1], got {read.show(table['background'][i])}")
    return Output(width, height, background, samples)


def camera_from_table(name: str, table: Any) -> Camera:
    """A camera given as a `[camera]` table of any of its forms (a views file's entry, say); name: the prefix
    of its error messages."""
    if not isinstance(table, dict):
        raise read.error(name, "camera", f"expected a table, got {read.show(table)}")
    return _camera(name, table)


def _unit(vector: Sequence[float]) -> np.ndarray:
    return normalize_rows(np.array([vector], dtype=np.float64))[0]


def _camera(name: str, table: dict) -> Camera:
    """A `[camera]` table of any form; near and far are read alike in all three, eye, target and up alike in the
    two OpenGL forms."""
    read.check_keys(name, "camera.", table, _CAMERA_KEYS)
    form = _camera_form(name, table)
    near, far = _clip_distances(name, table)
    if form == "OpenCV":
        return _opencv_camera(name, table, near, far)
    values: dict[str, Any] = {field: read.vec3(name, f"camera.{field}", read.required(name, "camera.", table, field))
                              for field in ("eye", "target")}
    if "up" in table:
        values["up"] = read.vec3(name, "camera.up", table["up"])
    if form == "orthographic":
        height = read.number(name, "camera.ortho_height", read.required(name, "camera.", table, "ortho_height"))
        if not height > 0.0:
            raise read.error(name, "camera.ortho_height", f"must be > 0, got {read.show(table['ortho_height'])}")
        values.update(projection=form, ortho_height=height)
    elif "fov_y" in table:
        values["fov_y"] = read.number(name, "camera.fov_y", table["fov_y"])
    camera = Camera(**values, near=near, far=far)

    if not 0.0 < camera.fov_y < 180.0:
        raise read.error(name, "camera.fov_y", f"must be in (0, 180) degrees, got {read.show(table['fov_y'])}")
    if camera.eye == camera.target:
        raise read.error(name, "camera.target", "must differ from camera.eye")
    with np.errstate(over="ignore"):   # checked just below
        view = np.subtract(camera.target, camera.eye)
    if not np.isfinite(view).all():
        raise read.error(name, "camera.target", "target - eye overflows float64")
    read.nonzero(name, "camera.up", camera.up)
    sine = float(np.linalg.norm(np.cross(_unit(camera.up), _unit(view))))
    if not sine >= MIN_UP_SINE:
        raise read.error(name, "camera.up", f"parallel to target - eye "
                                        f"(|unit(up) x unit(target - eye)| = {sine:.3g} < {MIN_UP_SINE:g})")
    return camera


def _camera_form(name: str, table: dict) -> str:
    """Which of the three forms a `[camera]` table is; a key of another form is an error, so that a camera is
    never half one form and half another (an fov_y beside intrinsics would be silently ignored)."""
    if "intrinsics" in table or "world_to_camera" in table:
        form = "OpenCV"
    else:
        form = read.choice(name, "camera.projection", table.get("projection", "perspective"), PROJECTIONS)
    for field in table:
        if field not in _CAMERA_FORMS[form]:
            needs = field == "ortho_height" and form == "perspective"
            hint = '; it needs projection = "orthographic"' if needs else ""
            raise read.error(name, f"camera.{field}",
                             f"not a key of the {form} camera form ({', '.join(_CAMERA_FORMS[form])}){hint}")
    return form


def _clip_distances(name: str, table: dict) -> tuple[float, float]:
    """near and far, the same keys and rules in every camera form."""
    near, far = (read.number(name, f"camera.{field}", table[field]) if field in table else getattr(Camera, field)
                 for field in ("near", "far"))
    if not near > 0.0:
        raise read.error(name, "camera.near", f"must be > 0, got {read.show(table['near'])}")
    if not far > near:
        raise read.error(name, "camera.far", f"must be > camera.near ({near!r}), got {far!r}")
    return near, far


def _opencv_camera(name: str, table: dict, near: float, far: float) -> Camera:
    """The OpenCV form: both `intrinsics` and `world_to_camera` are needed once either is given."""
    values = read.array(name, "camera.intrinsics", read.required(name, "camera.", table, "intrinsics"), "4 numbers")
    if len(values) != 4:
        raise read.error(name, "camera.intrinsics", f"expected 4 numbers (fx, fy, cx, cy), got {len(values)}")
    intrinsics = tuple(read.number(name, f"camera.intrinsics[{i}]", value) for i, value in enumerate(values))
    for i, focal in enumerate(("fx", "fy")):
        if not intrinsics[i] > 0.0:
            raise read.error(name, f"camera.intrinsics[{i}]", f"{focal} must be > 0, got {read.show(values[i])}")
    key = "camera.world_to_camera"
    rows = _rows4x4(name, key, read.required(name, "camera.", table, "world_to_camera"))
    if rows[3] != [0.0, 0.0, 0.0, 1.0]:
        raise read.error(name, key, f"bottom row must be [0, 0, 0, 1], got {rows[3]}")
    _check_rotation(name, key, np.array(rows)[:3, :3])
    camera = opencv_camera(intrinsics, tuple(tuple(row) for row in rows), near, far)
    if not np.isfinite([camera.eye, camera.target]).all():
        raise read.error(name, key, "the camera centre -R^T t overflows float64")
    return camera


def _check_rotation(name: str, key: str, rotation: np.ndarray) -> None:
    """R of [R | t] must be a rotation: the view is R itself, and a scale, shear or mirror in it would distort
    or flip the image that the intrinsics describe."""
    with np.errstate(all="ignore"):   # huge entries overflow to inf or nan, which the test below refuses
        deviation = float(np.max(np.abs(rotation @ rotation.T - np.eye(3))))
    if not deviation <= MAX_ROTATION_ERROR:
        raise read.error(name, key, f"R (the upper 3x3) is not a rotation "
                                    f"(|R R^T - I| = {deviation:.3g} > {MAX_ROTATION_ERROR:g})")
    determinant = float(np.linalg.det(rotation))
    if not determinant > 0.0:
        raise read.error(name, key, f"det R = {determinant:.3g}: a reflection, not a rotation")


def _light(name: str, index: int, value: Any) -> Light:
    key = f"light[{index}]"
    table = read.table(name, key, value)
    read.check_keys(name, f"{key}.", table, _ANY_LIGHT_KEY)
    kind = read.choice(name, f"{key}.type", read.required(name, f"{key}.", table, "type"), tuple(_LIGHT_KEYS))
    for field in table:
        if field not in _LIGHT_KEYS[kind]:
            raise read.error(name, f"{key}.{field}", f"not a key of {_LIGHT_ARTICLES[kind]} {kind} light")

    color = read.nonnegative_vec3(name, f"{key}.color", table["color"]) if "color" in table else (1.0, 1.0, 1.0)
    values: dict[str, Any] = {"type": kind, "color": color, "diffuse": color, "specular": color}
    values.update({field: read.nonnegative_vec3(name, f"{key}.{field}", table[field])
                   for field in ("diffuse", "specular") if field in table})
    if kind == "point":
        values["position"] = read.vec3(name, f"{key}.position", read.required(name, f"{key}.", table, "position"))
        if "attenuation" in table:
            attenuation = read.nonnegative_vec3(name, f"{key}.attenuation", table["attenuation"])
            if attenuation == (0.0, 0.0, 0.0):
                raise read.error(name, f"{key}.attenuation", "must not be all zero (att(d) would be infinite)")
            values["attenuation"] = attenuation
    elif kind == "directional":
        direction = read.vec3(name, f"{key}.direction", read.required(name, f"{key}.", table, "direction"))
        values["direction"] = read.nonzero(name, f"{key}.direction", direction)
    return Light(**values)


def _material(name: str, key: str, value: Any) -> Material:
    table = read.table(name, key, value)
    read.check_keys(name, f"{key}.", table, _MATERIAL_KEYS)
    values: dict[str, Any] = {field: read.nonnegative_vec3(name, f"{key}.{field}", table[field])
                              for field in ("ka", "kd", "ks") if field in table}
    values.update({field: read.nonnegative(name, f"{key}.{field}", table[field])
                   for field in ("shininess", "blinn_shininess") if field in table})
    if "blinn_shininess" not in values:
        # The default beta = 4 alpha keeps Blinn-Phong's highlight about the size of Phong's.
        beta = 4.0 * values.get("shininess", Material.shininess)
        if not math.isfinite(beta):
            raise read.error(name, f"{key}.shininess",
                         f"4 * shininess (the default blinn_shininess) overflows float64, got {table['shininess']!r}")
        values["blinn_shininess"] = beta
    return Material(**values)


def _matrix(name: str, key: str, value: Any) -> np.ndarray:
    """4 rows of 4 numbers, row-major, then the affine and conditioning checks."""
    return check_matrix(f"{name}: {key}", _rows4x4(name, key, value))


def _rows4x4(name: str, key: str, value: Any) -> list[list[float]]:
    """4 rows of 4 finite numbers (a mesh's matrix, a camera's world_to_camera), each wrong one named."""
    rows = read.array(name, key, value, "4 rows of 4 numbers")
    if len(rows) != 4:
        raise read.error(name, key, f"expected 4 rows of 4 numbers, got {len(rows)} rows")
    matrix_rows = []
    for i, row in enumerate(rows):
        items = read.array(name, f"{key}[{i}]", row, "4 numbers")
        if len(items) != 4:
            raise read.error(name, f"{key}[{i}]", f"expected 4 numbers, got {len(items)}")
        matrix_rows.append([read.number(name, f"{key}[{i}][{j}]", item) for j, item in enumerate(items)])
    return matrix_rows


def _rows(name: str, key: str, value: Any) -> list[Vec3]:
    """An inline array of [x, y, z] rows (vertices or vertex normals)."""
    items = read.array(name, key, value, "[x, y, z] arrays")
    return [read.vec3(name, f"{key}[{i}]", row) for i, row in enumerate(items)]


def _faces(name: str, key: str, value: Any, vertex_count: int) -> list[list[int]]:
    """An inline array of [i, j, k] vertex-index triples, 0-based."""
    items = read.array(name, key, value, "[i, j, k] arrays")
    if not items:
        raise read.error(name, key, "must have at least one face")
    faces = []
    for i, row in enumerate(items):
        corners = read.array(name, f"{key}[{i}]", row, "3 vertex indices")
        if len(corners) != 3:
            raise read.error(name, f"{key}[{i}]", f"expected 3 vertex indices, got {len(corners)}")
        face = [read.integer(name, f"{key}[{i}][{j}]", corner) for j, corner in enumerate(corners)]
        for j, index in enumerate(face):
            if not 0 <= index < vertex_count:
                raise read.error(name, f"{key}[{i}][{j}]",
                             f"vertex index {index} out of range for {vertex_count} vertices")
        faces.append(face)
    return faces


def _mesh(name: str, base_dir: Path, index: int, value: Any) -> Mesh:
    key = f"mesh[{index}]"
    table = read.table(name, key, value)
    read.check_keys(name, f"{key}.", table, _MESH_KEYS)
    normals = read.choice(name, f"{key}.normals", table.get("normals", "vertex"), NORMALS)
    fit = read.boolean(name, f"{key}.fit", table["fit"]) if "fit" in table else False
    matrix = _matrix(name, f"{key}.matrix", table["matrix"]) if "matrix" in table else None
    material = _material(name, f"{key}.material", table.get("material", {}))
    where = f"{name}: {key}"
    inline = [field for field in _INLINE_KEYS if field in table]

    if "path" in table:
        if inline:
            raise read.error(name, f"{key}.{inline[0]}", f"not allowed with {key}.path: give a path or inline data")
        text = table["path"]
        if not isinstance(text, str) or not text:
            raise read.error(name, f"{key}.path", f"expected a file name, got {read.show(text)}")
        arrays = read_mesh_file(base_dir / text, f"{name}: {key}.path: {text}", with_normals=normals == "file")
        return make_mesh(text, arrays.positions, arrays.faces, normals=normals, vertex_normals=arrays.vertex_normals,
                         matrix=matrix, material=material, fit=fit, where=where)

    if not inline:
        raise read.error(name, f"{key}.path", "required key missing (or give vertices and faces inline)")
    vertices = _rows(name, f"{key}.vertices", read.required(name, f"{key}.", table, "vertices"))
    faces = _faces(name, f"{key}.faces", read.required(name, f"{key}.", table, "faces"), len(vertices))
    vertex_normals: Optional[list[Vec3]] = None
    if "vertex_normals" in table:
        vertex_normals = _rows(name, f"{key}.vertex_normals", table["vertex_normals"])
        if len(vertex_normals) != len(vertices):
            raise read.error(name, f"{key}.vertex_normals",
                         f"expected {len(vertices)} normals (one per vertex), got {len(vertex_normals)}")
    # make_mesh refuses vertex_normals without normals = "file", and requires them with it.
    return make_mesh(key, vertices, faces, normals=normals, vertex_normals=vertex_normals, matrix=matrix,
                     material=material, fit=fit, where=where)


def _array_of_tables(name: str, key: str, value: Any) -> Sequence[Any]:
    return read.array(name, key, value, f"tables ([[{key}]])")


# ---------------------------------------------------------------------------------------------------------------
# Entry points


def scene_from_table(table: Any, path: str | os.PathLike[str]) -> Scene:
    """A validated Scene from an already-parsed TOML document (a dict, as tomllib returns it).

    path: the scene file the table came from (or would have): its name starts every message and mesh paths are
    relative to its directory. Raises SceneError for any invalid input, and nothing else.
    """
    path = Path(path)
    name = path.name or str(path)
    if not isinstance(table, dict):
        raise SceneError(f"{name}: expected a TOML document (a table), got {read.show(table)}")
    read.check_keys(name, "", table, _TOP_KEYS)
    # Cheap sections first, meshes (which may read large files) last.
    output = _output(name, read.table(name, "output", table.get("output", {})))
    camera = _camera(name, read.table(name, "camera", table.get("camera", {})))
    shading = validate_shading(name, read.table(name, "shading", table.get("shading", {})))
    lights = tuple(_light(name, i, light)
                   for i, light in enumerate(_array_of_tables(name, "light", table.get("light", []))))
    mesh_tables = _array_of_tables(name, "mesh", read.required(name, "", table, "mesh"))
    if not mesh_tables:
        raise read.error(name, "mesh", "at least one [[mesh]] is required")
    meshes = tuple(_mesh(name, path.parent, i, mesh) for i, mesh in enumerate(mesh_tables))
    return Scene(output=output, camera=camera, meshes=meshes, lights=lights, shading=shading, path=path)


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read and validate a scene file (TOML). Raises SceneError, and nothing else, for any bad input."""
    path = Path(path)
    name = path.name or str(path)
    try:
        data = path.read_bytes()
    except (OSError, ValueError) as exc:   # ValueError: a path with a NUL byte
        raise SceneError(f"{name}: cannot read scene file: {getattr(exc, 'strerror', None) or exc}") from exc
    try:
        table = tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SceneError(f"{name}: invalid TOML: not UTF-8 text (byte {exc.start})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{name}: invalid TOML: {exc}") from exc
    except RecursionError as exc:   # tomllib parses nested arrays and inline tables recursively
        raise SceneError(f"{name}: invalid TOML: nested too deeply") from exc
    return scene_from_table(table, path)
