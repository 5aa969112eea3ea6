"""A valid scene as a TOML table, and ways to change it, build it, or write it as a file, for the scene loader's
tests (test_scene_file_*.py)."""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from clshade.scenefile import scene_from_table

TETRA_VERTICES = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
TETRA_FACES = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]   # counter-clockwise seen from outside

BASE: dict[str, Any] = {
    "output": {"width": 64, "height": 48},
    "camera": {"eye": [0, 0.5, 3], "target": [0, 0, 0]},
    "mesh": [{"vertices": TETRA_VERTICES, "faces": TETRA_FACES}],
    "light": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "point", "position": [2, 3, 4]},
              {"type": "directional", "direction": [-1, 1, 0.5]}],
}
DELETE = object()

MINIMAL_TOML = """
[output]
width = 64
height = 48

[camera]
eye = [0, 0.5, 3]
target = [0, 0, 0]

[[mesh]]
path = "{path}"
"""


def mutated(*changes: tuple[tuple, Any]) -> dict:
    """A deep copy of BASE with each (key path, value) set, or deleted where value is DELETE."""
    table = copy.deepcopy(BASE)
    for path, value in changes:
        parent = table
        for key in path[:-1]:
            parent = parent[key]
        if value is DELETE:
            del parent[path[-1]]
        else:
            parent[path[-1]] = value
    return table


def build(table: dict, directory: Path = Path(".")):
    return scene_from_table(table, directory / "scene.toml")


def write_scene(directory: Path, mesh_path: str, extra: str = "") -> Path:
    path = directory / "scene.toml"
    path.write_text(MINIMAL_TOML.format(path=mesh_path) + extra)
    return path
