"""Fuzz of the scene loader: whatever the input (random TOML text, random tables, a valid scene with random
changes), it returns a Scene or raises a SceneError of the one message shape, `scene.toml: <key path>: <what>`,
on one line, naming a key of the input."""
from __future__ import annotations

import copy
import json
import re
import tempfile
import warnings
from pathlib import Path
from typing import Any, Iterable

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clshade.errors import SceneError
from clshade.scenefile import load_scene, scene_from_table
from tests.scene_tables import mutated


FRAGMENTS = [
    "[output]", "width = 64", "height = 48", "width = 0", "height = 1.5", "background = [0, 0.5, 2]",
    "[camera]", "eye = [0, 0, 3]", "target = [0, 0, 0]", "up = [0, 0, 1]", "fov_y = inf", "near = nan",
    "far = -1", "[shading]", 'method = "flat"', "renormalize = 1", "[[mesh]]",
    "vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]", "faces = [[0, 1, 2]]", "faces = [[0, 1, 5]]",
    'normals = "file"', "vertex_normals = [[0, 0, 1], [0, 0, 1], [0, 0, 0]]", "fit = true",
    "matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]", 'path = "missing.obj"', "[mesh.material]",
    "kd = [1, 2]", "shininess = 1e308", "[[light]]", 'type = "point"', 'type = "directional"',
    "position = [1, 2, 3]", "direction = [0, 0, 0]", "attenuation = [0, 0, 0]", "color = [true, 1, 1]",
    "x = 1979-05-27T07:32:00Z", "name = { a = 1 }", "a.b.c = []",
]
SCENE_KEYS = ["output", "camera", "shading", "mesh", "light", "width", "height", "background", "eye", "target",
              "up", "fov_y", "near", "far", "method", "vertices", "faces", "normals", "vertex_normals", "path",
              "fit", "matrix", "material", "kd", "shininess", "type", "position", "direction", "attenuation"]
LEAVES = (st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8)
          | st.sampled_from(["point", "ambient", "directional", "file", "face", "flat", "a.obj", ""]))
VALUES = st.recursive(LEAVES, lambda children: st.lists(children, max_size=5)
                      | st.dictionaries(st.sampled_from(SCENE_KEYS) | st.text(max_size=4), children, max_size=5),
                      max_leaves=25)
FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# BASE with every optional key present, so mutations reach them too; mesh[1] reads a file written per example.
FUZZ_BASE = mutated((("output", "background"), [0, 0, 0.5]), (("camera", "up"), [0, 1, 0]),
                    (("camera", "fov_y"), 45), (("camera", "near"), 0.1), (("camera", "far"), 100),
                    (("shading",), {"method": "flat", "renormalize": True}), (("light", 1, "attenuation"), [1, 0, 0]),
                    (("mesh", 0, "material"), {"kd": [1, 0, 0], "shininess": 8}), (("mesh", 0, "fit"), True),
                    (("mesh", 0, "matrix"), np.eye(4).tolist()))
FUZZ_BASE["mesh"].append({"path": "tetra.obj", "normals": "vertex"})


TOP_LEVEL = ("output", "camera", "shading", "mesh", "light")
# a key path's first part: a bare key, or a quoted one (JSON spelling), which a long key has cut short by "..."
MESSAGE = re.compile(r'scene\.toml: (?P<root>"(?:[^"\\]|\\.)*(?:"|\.\.\.)|[^.\[:\n]+)[^\n]*?: \S[^\n]*')


def spelled(key: str, root: str) -> bool:
    """Whether a message's key `root` names `key`: bare, quoted, or quoted and cut short."""
    quoted = json.dumps(key)
    return root in (key, quoted) or (root.endswith("...") and quoted.startswith(root[:-3]))


def only_scene_errors(load, keys: Iterable[str]) -> None:
    """load() returns a Scene or raises a SceneError of the one message shape, `scene.toml: <key path>: <what>`,
    on one line, whose key path starts at one of `keys` (the input's), a top-level table, or "invalid TOML"."""
    try:
        load()
    except SceneError as error:
        message = str(error)
        match = MESSAGE.fullmatch(message)
        assert match, f"not one line of the shape 'scene.toml: key: what': {message!r}"
        root = match["root"]
        assert root == "invalid TOML" or any(spelled(key, root) for key in (*TOP_LEVEL, *keys)), \
            f"names no key of the input: {message!r}"
        assert "Traceback" not in message and " object at 0x" not in message, message


def toml_keys(text: str) -> list[str]:
    """The keys a TOML text spells (before each "=" of a line, and in its table headers), bare or quoted."""
    keys = []
    for line in text.splitlines():
        for part in re.split(r"[\[\].=]", line.split("=", 1)[0] if "=" in line else line):
            part = part.strip()
            keys.append(part)
            if len(part) >= 2 and part[0] == part[-1] and part[0] in "\"'":
                keys.append(part[1:-1])
    return keys


def key_paths(value: Any, path: tuple = ()) -> list[tuple]:
    """Every key path in a nested structure, inner nodes included."""
    paths = [path] if path else []
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, child in items:
        paths += key_paths(child, (*path, key))
    return paths


@FUZZ
@given(st.lists(st.sampled_from(FRAGMENTS) | st.text(max_size=12), max_size=25).map("\n".join))
def test_fuzz_toml_text(text):
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "scene.toml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            only_scene_errors(lambda: load_scene(path), toml_keys(text))


@FUZZ
@given(st.dictionaries(st.sampled_from(SCENE_KEYS[:5]) | st.text(max_size=4), VALUES, max_size=6))
def test_fuzz_random_tables(table):
    with tempfile.TemporaryDirectory() as directory:
        only_scene_errors(lambda: scene_from_table(table, Path(directory) / "scene.toml"), table)


@FUZZ
@given(st.data())
def test_fuzz_mutated_valid_scene(data):
    table = copy.deepcopy(FUZZ_BASE)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = key_paths(table)
        if not paths:
            break
        path = data.draw(st.sampled_from(paths))
        parent = table
        for key in path[:-1]:
            parent = parent[key]
        if data.draw(st.booleans()):
            del parent[path[-1]]
        else:
            parent[path[-1]] = data.draw(VALUES)
    with tempfile.TemporaryDirectory() as directory:
        (Path(directory) / "tetra.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\n"
                                                   "f 1//1 3//1 2//1\nf 1//1 2//1 4//1\n")
        only_scene_errors(lambda: scene_from_table(table, Path(directory) / "scene.toml"), table)
