"""Smoke tests of the scans' benchmark: bench/scan_scenes.py's scene files, and bench/vs_llvmpipe.py's device list
and tables (the OpenGL peer itself needs Mesa and moderngl, which the tests do not install)."""
from __future__ import annotations

import importlib

import numpy as np
import pytest
import trimesh

import clshade
from clshade.device import list_devices

from test_tradeoff import BENCH


@pytest.fixture
def bench(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))       # bench/ is scripts, not a package
    return lambda name: importlib.import_module(name)


def mesh_file(folder, name, extents):
    """A box mesh of the given extents, written as OBJ."""
    path = folder / f"{name}.obj"
    trimesh.creation.box(extents=extents).export(path)
    return path


def test_scan_scenes_fit_each_mesh_and_stand_a_z_long_one_up(tmp_path, bench):
    scan_scenes = bench("scan_scenes")
    tall_y = mesh_file(tmp_path, "tall-y", (1.0, 3.0, 1.0))
    long_z = mesh_file(tmp_path, "long-z", (1.0, 1.0, 3.0))
    paths = scan_scenes.write_scenes([tall_y, long_z], tmp_path / "scenes", [(64, 48), (32, 24)])
    assert [p.name for p in paths] == ["tall-y-64x48.toml", "tall-y-32x24.toml", "long-z-64x48.toml",
                                       "long-z-32x24.toml"]
    heights = {}
    for path in paths:
        scene = clshade.load_scene(path)
        assert (scene.output.width, scene.output.height) == tuple(int(v) for v in path.stem.split("-")[-1].split("x"))
        assert len(scene.lights) == 3 and len(scene.meshes) == 1
        positions = scene.meshes[0].positions @ np.asarray(scene.meshes[0].matrix)[:3, :3].T
        extent = positions.max(axis=0) - positions.min(axis=0)
        assert extent.max() == pytest.approx(2.0)             # fitted: the longest side is 2
        heights[path.stem.rsplit("-", 1)[0]] = extent[1]
    assert heights["tall-y"] == pytest.approx(2.0) and heights["long-z"] == pytest.approx(2.0)   # stood up


def test_scan_scenes_subdivides_by_four_each_time(tmp_path, bench):
    scan_scenes = bench("scan_scenes")
    box = mesh_file(tmp_path, "box", (1.0, 1.0, 1.0))
    finer = scan_scenes.subdivided(box, 2, tmp_path)
    assert len(trimesh.load(finer, process=False).faces) == 12 * 16


def test_vs_llvmpipe_lists_every_device_but_a_simulator_the_default_first(bench):
    vs_llvmpipe = bench("vs_llvmpipe")
    assert vs_llvmpipe.device_arguments([]) == [None]
    assert vs_llvmpipe.device_arguments(["2"]) == ["2"]
    every = vs_llvmpipe.device_arguments(["all"])
    real = sorted(str(info.index) for info in list_devices() if not info.is_simulator)
    assert sorted(every) == real
    assert every[0] == str(clshade.Renderer(clshade.default_scene(8, 8)).device.info.index)


def test_vs_llvmpipe_table_has_a_row_per_cell_and_the_methods_costs(bench):
    vs_llvmpipe = bench("vs_llvmpipe")
    rows = [{"method": method, "clshade_ms": ms, "llvmpipe_ms": 10.0, "ratio": ms / 10.0,
             "round_ratios": [ms / 10.0], "ssim": 1.0, "stages": {"setup": 1.0, "raster+shade": ms - 2}}
            for method, ms in (("flat", 3.0), ("gouraud", 4.0), ("phong", 6.0))]
    result = {"scene": "/x/ogre-800x600.toml", "triangles": 124008, "size": "800x600", "rows": rows}
    lines = vs_llvmpipe.table([result])
    assert lines[0].endswith("| setup | raster+shade |")
    assert ("| ogre-800x600 | 124008 | 800x600 | gouraud | 4.0 | 10.0 | 0.40 | 0.40-0.40 | 1.0000 | 1.00 | 2.00 |"
            in lines)
    assert lines[-1] == "| ogre-800x600 | 800x600 | 0.50 | 0.67 | 1.00 | 1.00 |"
