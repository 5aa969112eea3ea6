"""Every kind of bad input gets one line on stderr, starting with the scene file's name and naming the key or
value, and exit code 2 from the CLI: never a traceback, a hang or a wrong image."""
import pytest

from clshade.cli import main

GOOD = """
[output]
width = 16
height = 12
[camera]
eye = [0, 0, 3]
target = [0, 0, 0]
[[mesh]]
path = "tri.obj"
[[light]]
type = "point"
position = [1, 1, 2]
"""
TRIANGLE = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n"

CASES = [
    # (label, change to the scene text, files to write, expected start of the message)
    ("malformed TOML", lambda s: s + "[[[", {}, "scene.toml: invalid TOML"),
    ("unknown key", lambda s: s.replace("[camera]", "[camera]\nzoom = 2"), {}, "scene.toml: camera.zoom"),
    ("missing key", lambda s: s.replace("height = 12", ""), {}, "scene.toml: output.height"),
    ("wrong type", lambda s: s.replace("width = 16", 'width = "16"'), {}, "scene.toml: output.width"),
    ("boolean as number", lambda s: s.replace("width = 16", "width = true"), {}, "scene.toml: output.width"),
    ("vector length", lambda s: s.replace("eye = [0, 0, 3]", "eye = [0, 3]"), {}, "scene.toml: camera.eye"),
    ("NaN", lambda s: s.replace("eye = [0, 0, 3]", "eye = [0, nan, 3]"), {}, "scene.toml: camera.eye[1]"),
    ("Inf", lambda s: s.replace("position = [1, 1, 2]", "position = [inf, 1, 2]"), {},
     "scene.toml: light[0].position[0]"),
    ("width 0", lambda s: s.replace("width = 16", "width = 0"), {}, "scene.toml: output.width"),
    ("width past the limit", lambda s: s.replace("width = 16", "width = 16385"), {}, "scene.toml: output.width"),
    ("too many pixels", lambda s: s.replace("width = 16", "width = 16384").replace("height = 12", "height = 8192"),
     {}, "scene.toml: output.width * output.height"),
    ("near <= 0", lambda s: s.replace("[camera]", "[camera]\nnear = 0"), {}, "scene.toml: camera.near"),
    ("near >= far", lambda s: s.replace("[camera]", "[camera]\nnear = 5\nfar = 5"), {}, "scene.toml: camera.far"),
    ("fov out of range", lambda s: s.replace("[camera]", "[camera]\nfov_y = 180"), {}, "scene.toml: camera.fov_y"),
    ("up parallel", lambda s: s.replace("[camera]", "[camera]\nup = [0, 0, 1]"), {}, "scene.toml: camera.up"),
    ("eye is target", lambda s: s.replace("eye = [0, 0, 3]", "eye = [0, 0, 0]"), {}, "scene.toml: camera.target"),
    ("attenuation all zero", lambda s: s + "attenuation = [0, 0, 0]\n", {}, "scene.toml: light[0].attenuation"),
    ("negative attenuation", lambda s: s + "attenuation = [1, -1, 0]\n", {}, "scene.toml: light[0].attenuation"),
    ("zero direction", lambda s: s.replace('type = "point"\nposition = [1, 1, 2]',
                                           'type = "directional"\ndirection = [0, 0, 0]'), {},
     "scene.toml: light[0].direction"),
    ("negative colour", lambda s: s + "color = [1, -0.5, 1]\n", {}, "scene.toml: light[0].color"),
    ("missing mesh file", lambda s: s.replace("tri.obj", "nope.obj"), {}, "scene.toml: mesh[0].path: nope.obj"),
    ("directory as mesh", lambda s: s.replace("tri.obj", "folder.obj"), {"folder.obj/": ""},
     "scene.toml: mesh[0].path: folder.obj"),
    ("empty mesh file", lambda s: s.replace("tri.obj", "empty.obj"), {"empty.obj": ""},
     "scene.toml: mesh[0].path: empty.obj"),
    ("corrupt mesh file", lambda s: s.replace("tri.obj", "bad.glb"), {"bad.glb": "\x00\x01garbage" * 10},
     "scene.toml: mesh[0].path: bad.glb"),
    ("face index out of range", lambda s: s.replace("tri.obj", "oob.obj"),
     {"oob.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"}, "scene.toml: mesh[0]"),
    ("file normals missing", lambda s: s.replace('path = "tri.obj"', 'path = "tri.obj"\nnormals = "file"'), {},
     "scene.toml: mesh[0].path: tri.obj: has no vertex normals"),
    ("NaN vertex", lambda s: s.replace("tri.obj", "nan.obj"), {"nan.obj": "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n"},
     "scene.toml: mesh[0]"),
    ("singular matrix", lambda s: s.replace('path = "tri.obj"', 'path = "tri.obj"\nmatrix = [[1,0,0,0],[0,0,0,0],'
                                                                '[0,0,1,0],[0,0,0,1]]'), {},
     "scene.toml: mesh[0].matrix"),
]


@pytest.mark.parametrize("change, files, message", [case[1:] for case in CASES], ids=[case[0] for case in CASES])
def test_bad_scene_gives_one_line_and_exit_code_2(tmp_path, cli_error, change, files, message):
    (tmp_path / "tri.obj").write_text(TRIANGLE)
    for name, text in files.items():
        if name.endswith("/"):
            (tmp_path / name[:-1]).mkdir()
        else:
            (tmp_path / name).write_text(text)
    scene = tmp_path / "scene.toml"
    scene.write_text(change(GOOD))
    line = cli_error("render", scene, "-o", tmp_path / "out.png")
    assert line.startswith(message), line
    assert not (tmp_path / "out.png").exists()


def test_the_good_scene_renders(tmp_path):
    (tmp_path / "tri.obj").write_text(TRIANGLE)
    (tmp_path / "scene.toml").write_text(GOOD)
    assert main(["render", str(tmp_path / "scene.toml"), "-o", str(tmp_path / "out.png")]) == 0
