"""The command line: render, compare, info, and one-line errors with exit code 2."""
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from clshade.cli import main

SCENE = """
[output]
width = 24
height = 16
[camera]
eye = [0, 0, 3]
target = [0, 0, 0]
[[mesh]]
vertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]
faces = [[0, 1, 2]]
[[light]]
type = "directional"
direction = [0, 0, 1]
"""


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return path


def run_cli(*args):
    """Runs `python -m clshade` as a user would: (exit code, stdout, stderr)."""
    done = subprocess.run([sys.executable, "-m", "clshade", *map(str, args)], capture_output=True, text=True,
                          timeout=300)
    return done.returncode, done.stdout, done.stderr


def test_render_without_a_scene_draws_the_built_in_one(tmp_path):
    code, _, err = run_cli("render", "-o", tmp_path / "out.png", "--size", "64x48")
    assert code == 0, err
    image = np.asarray(Image.open(tmp_path / "out.png"))
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50   # shaded, not a flat fill


def test_render_writes_png_and_npy_that_agree(scene_file, tmp_path, capsys):
    png, npy = tmp_path / "a.png", tmp_path / "a.npy"
    assert main(["render", str(scene_file), "-o", str(png), "--npy", str(npy), "--method", "gouraud",
                 "--model", "blinn-phong", "--size", "30x20", "--no-renormalize", "--cull", "back"]) == 0
    image = np.load(npy)
    assert image.shape == (20, 30, 3) and image.dtype == np.float32
    from clshade.images import to_uint8
    np.testing.assert_array_equal(np.asarray(Image.open(png)), to_uint8(image))


def test_compare_prints_ssim_psnr_and_max_error(scene_file, tmp_path, capsys):
    a, b = tmp_path / "a.png", tmp_path / "b.npy"
    assert main(["render", str(scene_file), "-o", str(a)]) == 0
    assert main(["render", str(scene_file), "--npy", str(b), "--method", "flat"]) == 0
    capsys.readouterr()
    assert main(["compare", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    assert "SSIM" in out and "PSNR" in out and "max abs error" in out


def test_info_lists_devices_and_the_chosen_one(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "[0]" in out and "chosen: [" in out and "CLSHADE_DEVICE" in out


@pytest.mark.parametrize("args, message", [
    (["render", "missing.toml", "-o", "x.png"], "missing.toml: cannot read scene file"),
    (["render", "-o", "x.png", "--size", "0x10"], "size"),
    (["render", "-o", "x.png", "--size", "wide"], "size"),
    (["render", "-o", "x.png", "--method", "toon"], "invalid choice"),
    (["render"], "nothing to write"),
    (["compare", "nope.png", "nope.npy"], "nope.png"),
    (["info", "--device", "no-such-device"], "no-such-device"),
    (["frobnicate"], "invalid choice"),
])
def test_mistakes_get_one_line_and_exit_code_2(tmp_path, args, message):
    code, out, err = run_cli(*args)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err


def test_bad_scene_file_names_file_and_key(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.replace("width = 24", "width = 24.5"))
    code, _, err = run_cli("render", path, "-o", tmp_path / "x.png")
    assert code == 2
    assert err.startswith("scene.toml: output.width")
