"""`clshade render --outputs NAMES --npz OUT.npz --sheet OUT.png`: the per-pixel outputs from the command line, in
their contract dtypes (docs/scene-format.md, Outputs), the colour from the same render, and the contact sheet."""
import numpy as np
import pytest
from PIL import Image

import clshade
from clshade.cli import main
from clshade.images import to_uint8
from clshade.sheet import NO_TRIANGLE_GREY, id_colors, output_sheet

# two meshes, the second (a smaller triangle nearer the eye) in front of part of the first; the background shows
# round both, so every output has covered and uncovered pixels and both mesh ids
SCENE = """
[output]
width = 32
height = 24
background = [0.1, 0.2, 0.3]
[camera]
eye = [0, 0, 3]
target = [0, 0, 0]
[[mesh]]
vertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, -1]]
faces = [[0, 1, 2], [0, 2, 3]]
[[mesh]]
vertices = [[-0.5, -0.5, 0.5], [0.5, -0.3, 0.6], [0, 0.4, 0.4]]
faces = [[0, 1, 2]]
[[light]]
type = "directional"
direction = [0.3, 0.2, 1]
"""
HEIGHT, WIDTH = 24, 32
PLANES = ("depth", "normal", "position", "triangle_id", "mesh_id", "barycentrics", "mask")
CONTRACT = {   # name: (dtype, components)
    "color": (np.float32, 3), "depth": (np.float32, 1), "normal": (np.float32, 3), "position": (np.float32, 3),
    "triangle_id": (np.int32, 1), "mesh_id": (np.int32, 1), "barycentrics": (np.float32, 3), "mask": (np.bool_, 1),
}


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "two.toml"
    path.write_text(SCENE)
    return path


@pytest.fixture(scope="module")
def everything(scene_file, tmp_path_factory):
    """One render of every output and the colour (-o and --npy): (npz arrays, PNG, .npy)."""
    out = tmp_path_factory.mktemp("everything")
    assert main(["render", str(scene_file), "--outputs", ",".join(PLANES), "--npz", str(out / "f.npz"),
                 "-o", str(out / "c.png"), "--npy", str(out / "c.npy")]) == 0
    with np.load(out / "f.npz") as npz:
        arrays = dict(npz)
    return arrays, np.asarray(Image.open(out / "c.png")), np.load(out / "c.npy")


def load_npz(path) -> dict:
    with np.load(path, allow_pickle=False) as npz:
        return dict(npz)


@pytest.mark.parametrize("names", ["depth,normal,triangle_id", "mask", "mesh_id, depth", ",".join(PLANES)])
def test_npz_holds_exactly_the_outputs_asked_in_their_contract_dtypes(scene_file, tmp_path, names):
    path = tmp_path / "f.npz"
    assert main(["render", str(scene_file), "--outputs", names, "--npz", str(path)]) == 0
    arrays = load_npz(path)
    assert set(arrays) == {name.strip() for name in names.split(",")}   # no colour: -o was not given
    for name, array in arrays.items():
        dtype, components = CONTRACT[name]
        assert array.dtype == dtype, name
        assert array.shape == ((HEIGHT, WIDTH, 3) if components == 3 else (HEIGHT, WIDTH)), name


def test_npz_triangle_ids_are_the_renderers(everything, scene_file):
    arrays, _, _ = everything
    expected = clshade.Renderer(clshade.load_scene(scene_file)).triangle_ids()
    np.testing.assert_array_equal(arrays["triangle_id"], expected)
    assert set(np.unique(expected)) == {-1, 0, 1, 2}   # the scene shows the background and all three triangles
    np.testing.assert_array_equal(arrays["mesh_id"], np.where(expected < 0, -1, np.where(expected == 2, 1, 0)))


def test_backgrounds_are_where_no_triangle_is(everything):
    arrays, _, _ = everything
    none = arrays["triangle_id"] == -1
    np.testing.assert_array_equal(np.isposinf(arrays["depth"]), none)
    assert np.isfinite(arrays["depth"][~none]).all() and (arrays["depth"][~none] > 0).all()
    np.testing.assert_array_equal(arrays["mask"], ~none)
    for name in ("normal", "position", "barycentrics"):
        assert (arrays[name][none] == 0).all(), name
    np.testing.assert_allclose(np.linalg.norm(arrays["normal"][~none], axis=-1), 1.0, atol=1e-5)
    np.testing.assert_allclose(arrays["barycentrics"][~none].sum(axis=-1), 1.0, atol=1e-5)


def test_npz_colour_is_the_png_and_the_npy_and_a_plain_render(everything, scene_file):
    arrays, png, npy = everything
    color = arrays["color"]
    assert color.dtype == np.float32 and color.shape == (HEIGHT, WIDTH, 3)
    np.testing.assert_array_equal(to_uint8(color), png)
    np.testing.assert_array_equal(color, npy)
    # the colour of the outputs' render is the one a render without outputs gives
    np.testing.assert_array_equal(color, clshade.render(scene_file))
    assert len(np.unique(png.reshape(-1, 3), axis=0)) > 3   # shaded triangles on the background, not one fill


def test_npz_is_written_at_the_name_given(scene_file, tmp_path):
    # np.savez_compressed alone would write "frame.data.npz"
    assert main(["render", str(scene_file), "--outputs", "mask", "--npz", str(tmp_path / "frame.data")]) == 0
    assert [path.name for path in tmp_path.iterdir()] == ["frame.data"]
    assert set(load_npz(tmp_path / "frame.data")) == {"mask"}


def test_outputs_color_alone_writes_the_colour(scene_file, tmp_path):
    assert main(["render", str(scene_file), "--outputs", "color", "--npz", str(tmp_path / "c.npz")]) == 0
    arrays = load_npz(tmp_path / "c.npz")
    assert set(arrays) == {"color"}
    np.testing.assert_array_equal(arrays["color"], clshade.render(scene_file))


def test_sheet_shows_each_output_at_the_frames_size(scene_file, tmp_path, run_cli):
    sheet_path, npz_path = tmp_path / "sheet.png", tmp_path / "f.npz"
    code, _, err = run_cli("render", scene_file, "--outputs", "depth,mask", "--sheet", sheet_path,
                           "--npz", npz_path)
    assert code == 0, err
    arrays = load_npz(npz_path)
    with Image.open(sheet_path) as opened:
        assert opened.mode == "RGB" and opened.format == "PNG"
        sheet = np.asarray(opened)
    mask, depth = arrays["mask"], arrays["depth"]
    # the mask tile is white on black, 1:1: nothing else on the sheet is pure white, so the white pixels place it
    white = (sheet == 255).all(axis=-1)
    (sy, sx), (my, mx) = np.argwhere(white).min(axis=0), np.argwhere(mask).min(axis=0)
    top, left = sy - my, sx - mx
    tile = sheet[top:top + HEIGHT, left:left + WIDTH]
    np.testing.assert_array_equal(tile, np.where(mask[..., None], 255, 0).repeat(3, axis=-1))
    # the depth tile is in the same row, to its left: grey exactly where depth is +inf
    band = sheet[top:top + HEIGHT, :left]
    grey = (band == NO_TRIANGLE_GREY).all(axis=-1)
    gx = np.argwhere(grey)[:, 1].min() - np.argwhere(np.isinf(depth))[:, 1].min()
    depth_tile = band[:, gx:gx + WIDTH].astype(int)
    np.testing.assert_array_equal((depth_tile == NO_TRIANGLE_GREY).all(axis=-1), np.isinf(depth))
    # near is bright: the nearest pixel's tile colour is brighter than the farthest's
    finite = np.where(np.isfinite(depth), depth, np.nan)
    near, far = np.unravel_index(np.nanargmin(finite), depth.shape), np.unravel_index(np.nanargmax(finite),
                                                                                      depth.shape)
    assert depth_tile[near].sum() > depth_tile[far].sum() + 200
    # a covered pixel differs between the two tiles
    assert (depth_tile[near] != tile[near]).any()


def test_sheet_grows_by_a_tile_per_output_four_to_a_row(everything):
    arrays, _, _ = everything
    names = ["color", *PLANES]
    shapes = [output_sheet({name: arrays[name] for name in names[:count]}).shape for count in range(1, 9)]
    assert all(shape[2] == 3 for shape in shapes)
    widths, heights = [shape[1] for shape in shapes], [shape[0] for shape in shapes]
    assert widths[0] >= WIDTH and all(b - a >= WIDTH for a, b in zip(widths[:3], widths[1:4]))
    assert widths[3] == widths[4] == widths[7]   # at most four columns
    assert heights[4] - heights[3] >= HEIGHT and heights[4] == heights[7]   # a second row from the fifth tile on


def test_sheet_of_a_many_view_frame_is_refused():
    with pytest.raises(clshade.UsageError, match="one view"):
        output_sheet({"depth": np.zeros((2, 4, 5), np.float32)})


def test_neighbouring_ids_get_clearly_different_colours_and_none_is_black():
    colors = id_colors(np.arange(-1, 5000)).astype(int)
    assert (colors[0] == 0).all()
    assert colors[1:].max(axis=1).min() > 150                          # no id near the black background
    assert np.abs(np.diff(colors[1:], axis=0)).max(axis=1).min() > 60   # neighbours differ clearly


@pytest.mark.parametrize("args, message", [
    (["--outputs", "depth,colour", "--npz", "x.npz"], "'colour'"),
    (["--outputs", "depth,,normal", "--npz", "x.npz"], "empty name"),
    (["--outputs", "", "--npz", "x.npz"], "empty name"),
    (["--outputs", "depth", "-o", "x.png"], "--outputs needs --npz"),
    (["--npz", "x.npz", "-o", "x.png"], "--npz needs --outputs"),
    (["--sheet", "x.png", "-o", "y.png"], "--sheet needs --outputs"),
    (["--outputs", "depth", "--npz", "x.npz", "--min-ssim", "0.9", "--method", "flat"], "min_ssim chooses method"),
])
def test_mistakes_get_one_line_and_exit_code_2(tmp_path, monkeypatch, cli_error, args, message):
    monkeypatch.chdir(tmp_path)   # where the relative paths would be written
    line = cli_error("render", "--size", "16x12", *args)
    assert message in line
    if message == "'colour'":   # names the mistake and the valid names
        assert "triangle_id" in line and "barycentrics" in line and "--outputs" in line
    assert not list(tmp_path.iterdir())   # refused before anything is written


def test_unknown_output_as_a_user_gets_one_line(cli_error):
    assert "'dept'" in cli_error("render", "--outputs", "dept", "--npz", "x.npz", as_user=True)


@pytest.mark.parametrize("flag", ["--npz", "--sheet"])
def test_unwritable_destination_is_one_line(scene_file, tmp_path, cli_error, flag):
    path = tmp_path / "missing" / "out"
    assert cli_error("render", scene_file, "--outputs", "depth", flag, path).startswith(f"{path}: cannot write")
