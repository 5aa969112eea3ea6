"""The command line: render, compare, info, and one-line errors with exit code 2."""
import re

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


def test_render_without_a_scene_draws_the_built_in_one(tmp_path, run_cli):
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


def render_npy(tmp_path, *args) -> np.ndarray:
    path = tmp_path / f"frame{len(list(tmp_path.iterdir()))}.npy"
    assert main(["render", *map(str, args), "--npy", str(path)]) == 0
    return np.load(path)


@pytest.mark.parametrize("flags, options", [
    (["--method", "flat"], {"method": "flat"}),
    (["--method", "gouraud"], {"method": "gouraud"}),
    (["--model", "blinn-phong"], {"model": "blinn-phong"}),
    (["--no-renormalize"], {"renormalize": False}),
])
def test_each_shading_flag_changes_the_image_as_its_option_does(tmp_path, flags, options):
    # the built-in scene at a size where the torus's facets show, so every one of these options shows
    from clshade import render
    from clshade.default_scene import default_scene
    default = render_npy(tmp_path, "--size", "96x72")
    flagged = render_npy(tmp_path, "--size", "96x72", *flags)
    np.testing.assert_array_equal(flagged, render(default_scene(96, 72), **options))
    assert np.abs(flagged - default).max() > 0.02, f"{flags} left the image as it was"


# a counter-clockwise triangle in front of a clockwise one (seen from its back): culling removes the second
CULL_SCENE = SCENE.replace("""vertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]
faces = [[0, 1, 2]]""", """vertices = [[-1, -1, 0], [0, -1, 0], [-0.5, 1, 0], [0, -1, 0], [1, -1, 0], [0.5, 1, 0]]
faces = [[0, 1, 2], [3, 5, 4]]""").replace("height = 16", "height = 16\nbackground = [0.2, 0.3, 0.4]") + """
[[light]]
type = "ambient"
color = [0.3, 0.3, 0.3]
"""


def test_cull_back_removes_the_back_facing_triangle(tmp_path):
    path = tmp_path / "cull.toml"
    path.write_text(CULL_SCENE)
    from clshade import Renderer, load_scene
    ids = {cull: Renderer(load_scene(path), cull=cull).triangle_ids() for cull in ("none", "back")}
    images = {cull: render_npy(tmp_path, path, "--cull", cull) for cull in ("none", "back")}
    assert {0, 1} <= set(np.unique(ids["none"])) and 1 not in np.unique(ids["back"])
    np.testing.assert_array_equal(images["back"][ids["none"] == 0], images["none"][ids["none"] == 0])
    back_facing = ids["none"] == 1
    assert (images["back"][back_facing] == images["back"][0, 0]).all(), "culled pixels show the background"
    assert (images["none"][back_facing] != images["back"][0, 0]).any()


def test_compare_prints_the_values_of_ssim_psnr_and_max_error(tmp_path, capsys):
    # two flat images 0.1 apart: PSNR 20 log10(1 / 0.1) = 20 dB, max error 0.1, and SSIM with no variance is
    # (2 mu_a mu_b + C1) / (mu_a^2 + mu_b^2 + C1), C1 = 0.01^2: 0.6001 / 0.6101
    a, b = tmp_path / "a.npy", tmp_path / "b.npy"
    np.save(a, np.full((16, 16, 3), 0.5, dtype=np.float32))
    np.save(b, np.full((16, 16, 3), 0.6, dtype=np.float32))
    capsys.readouterr()
    assert main(["compare", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    ssim, psnr, max_abs = (float(value) for value in re.findall(r"[-+]?\d+\.\d+", out))
    assert abs(ssim - 0.6001 / 0.6101) < 1e-5 and abs(psnr - 20.0) < 1e-3 and abs(max_abs - 0.1) < 1e-6, out
    assert main(["compare", str(a), str(a)]) == 0
    assert "SSIM 1.000000" in capsys.readouterr().out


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
def test_mistakes_get_one_line_and_exit_code_2(tmp_path, cli_error, args, message):
    assert message in cli_error(*args, as_user=True)


def test_bad_scene_file_names_file_and_key(tmp_path, cli_error):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.replace("width = 24", "width = 24.5"))
    assert cli_error("render", path, "-o", tmp_path / "x.png", as_user=True).startswith("scene.toml: output.width")


def test_render_anti_aliased(scene_file, tmp_path, cli_error):
    plain, smooth = tmp_path / "a.npy", tmp_path / "b.npy"
    assert main(["render", str(scene_file), "--npy", str(plain), "--size", "40x30"]) == 0
    assert main(["render", str(scene_file), "--npy", str(smooth), "--size", "40x30", "--samples", "16",
                 "--sample-shading", "pixel"]) == 0
    difference = np.abs(np.load(smooth) - np.load(plain)).max(axis=-1)
    assert 0 < np.count_nonzero(difference > 0.01) < difference.size // 4   # the edges, not the whole image
    assert "invalid choice: 3" in cli_error("render", str(scene_file), "-o", str(tmp_path / "x.png"), "--samples", "3")
    assert "invalid choice: 'edge'" in cli_error("render", str(scene_file), "-o", str(tmp_path / "x.png"),
                                                 "--sample-shading", "edge")
