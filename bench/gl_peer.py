"""The peer: the same scene file drawn by OpenGL on Mesa's llvmpipe (moderngl, headless EGL), with GLSL that
implements the contract's equations specialized to the scene's lights, as a user who cares about speed writes
it: the light loop unrolled at generation time, one program per shading method, an RGBA8 framebuffer.

It runs in a process of its own (`python bench/gl_peer.py ...`, driven by vs_llvmpipe.py and views.py):
llvmpipe's LLVM and the LLVM inside PyPI's PoCL cannot live in one process (both register the same LLVM options
and abort). It may import clshade's pure-Python modules, but never makes an OpenCL context.

Two modes: `--frames N` draws the scene's own view N times per method (vs_llvmpipe.py); `--cameras FILE.npz`
(eye, target, up: (N, 3) arrays, e.g. clshade.orbit's cameras) draws N views per method in one GL context, the
programs and vertex buffers made once, per view the view-projection and eye uniforms written and the frame drawn
and read back, and prints each method's total time over the N views (views.py).
"""
from __future__ import annotations

import numpy as np

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Optional

from clshade.scene import Camera, Mesh, Scene
from clshade.timing import warm_up
from clshade.transforms import projection, translation, view_rotation


class PeerUnavailable(RuntimeError):
    """moderngl, EGL, an OpenGL 3.3 context or llvmpipe is missing, or the peer's process failed: the message
    says which."""


VERTEX = """
#version 330
uniform mat4 model;        // object -> world
uniform mat4 view_projection;
uniform mat3 normal_matrix;
uniform vec3 eye;
in vec3 in_position;
in vec3 in_normal;
out vec3 world;
out vec3 normal;
%(vertex_decls)s
%(lighting)s
void main() {
    vec4 p = model * vec4(in_position, 1.0);
    world = p.xyz;
    normal = normalize(normal_matrix * in_normal);
    gl_Position = view_projection * p;
    %(vertex_body)s
}
"""

FRAGMENT = """
#version 330
uniform vec3 eye;
in vec3 world;
in vec3 normal;
%(fragment_decls)s
out vec4 frag;
%(lighting)s
void main() {
    %(fragment_body)s
}
"""


def _vec3(values) -> str:
    return "vec3(%r, %r, %r)" % tuple(float(v) for v in values)


def lighting_glsl(scene: Scene, mesh: Mesh) -> str:
    """`vec3 illuminate(vec3 p, vec3 n)`: the scene's lights unrolled, the material's constants baked in."""
    m = mesh.material
    blinn = scene.shading.model == "blinn-phong"
    exponent = m.blinn_shininess if blinn else m.shininess
    ambient = np.sum([l.color for l in scene.lights if l.type == "ambient"], axis=0) if any(
        l.type == "ambient" for l in scene.lights) else np.zeros(3)
    lines = [f"vec3 c = {_vec3(np.multiply(m.ka, ambient))};", "vec3 v = normalize(eye - p);"]
    for light in scene.lights:
        if light.type == "ambient":
            continue
        lines.append("{")
        if light.type == "point":
            a, b, c = light.attenuation
            lines += [f"vec3 to_light = {_vec3(light.position)} - p; float d = length(to_light);",
                      "vec3 l = to_light / d;", f"float att = 1.0 / ({a!r} + d * ({b!r} + d * {c!r}));"]
        else:
            direction = np.asarray(light.direction) / np.linalg.norm(light.direction)
            lines += [f"vec3 l = {_vec3(direction)};", "float att = 1.0;"]
        if blinn:
            spec = f"pow(max(dot(n, normalize(l + v)), 0.0), {float(exponent)!r})"
        else:
            spec = f"pow(max(dot(2.0 * ln * n - l, v), 0.0), {float(exponent)!r})"
        lines += ["float ln = dot(l, n);",
                  f"if (ln > 0.0) c += att * ({_vec3(np.multiply(m.kd, light.diffuse))} * ln"
                  f" + {_vec3(np.multiply(m.ks, light.specular))} * {spec});", "}"]
    return "vec3 illuminate(vec3 p, vec3 n) {\n    " + "\n    ".join(lines) + "\n    return c;\n}"


def shaders(scene: Scene, mesh: Mesh, method: str) -> tuple[str, str]:
    lighting = lighting_glsl(scene, mesh)
    if method == "phong":
        parts = dict(vertex_decls="", fragment_decls="", vertex_body="",
                     fragment_body="frag = vec4(clamp(illuminate(world, normalize(normal)), 0.0, 1.0), 1.0);")
    elif method == "gouraud":
        parts = dict(vertex_decls="out vec3 color;", fragment_decls="in vec3 color;",
                     vertex_body="color = clamp(illuminate(world, normal), 0.0, 1.0);",
                     fragment_body="frag = vec4(color, 1.0);")
    else:   # flat: the unwelded vertices carry the face normal and the centroid (see draw_data)
        parts = dict(vertex_decls="in vec3 in_centroid; flat out vec3 color;", fragment_decls="flat in vec3 color;",
                     vertex_body="color = clamp(illuminate((model * vec4(in_centroid, 1.0)).xyz, normal), 0.0, 1.0);",
                     fragment_body="frag = vec4(color, 1.0);")
    return VERTEX % dict(parts, lighting=lighting if method != "phong" else ""), \
        FRAGMENT % dict(parts, lighting=lighting if method == "phong" else "")


def draw_data(mesh: Mesh, method: str) -> tuple[np.ndarray, list[str]]:
    """Interleaved float32 vertex data, unindexed (three vertices per triangle), and its attribute names."""
    corners = mesh.positions[mesh.faces]                          # (F, 3, 3)
    if method == "flat":
        normals = np.repeat(mesh.face_normals[:, None], 3, axis=1)
        centroid = np.repeat(corners.mean(axis=1, keepdims=True), 3, axis=1)
        data = np.concatenate([corners, normals, centroid], axis=2)
        return data.astype(np.float32).reshape(-1, 9), ["in_position", "in_normal", "in_centroid"]
    normals = mesh.vertex_normals[mesh.faces]
    zero = ~np.any(normals != 0, axis=2)
    normals[zero] = np.repeat(mesh.face_normals[:, None], 3, axis=1)[zero]   # the contract's fallback
    return np.concatenate([corners, normals], axis=2).astype(np.float32).reshape(-1, 6), ["in_position", "in_normal"]


class GLPeer:
    """One scene in OpenGL: `render(method)` draws a frame and reads the RGBA8 framebuffer back,
    returning (height, width, 3) uint8 rows top first."""

    def __init__(self, scene: Scene):
        try:
            import moderngl
        except ImportError as error:
            raise PeerUnavailable(f"moderngl is not installed ({error}): pip install -e .[bench]") from None
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        except Exception as error:   # moderngl raises plain Exceptions for a missing EGL or driver
            raise PeerUnavailable(f"no headless EGL OpenGL 3.3 context ({error}); on Debian: apt-get install "
                                  f"libegl1 libegl-mesa0 libgl1-mesa-dri") from None
        self.renderer_name = self.ctx.info["GL_RENDERER"]
        if "llvmpipe" not in self.renderer_name:
            raise PeerUnavailable(f"the OpenGL renderer is {self.renderer_name!r}, not llvmpipe "
                                  f"(try LIBGL_ALWAYS_SOFTWARE=1)")
        self.scene = scene
        width, height = scene.output.width, scene.output.height
        self.fbo = self.ctx.framebuffer(self.ctx.renderbuffer((width, height), 4),
                                        self.ctx.depth_renderbuffer((width, height)))
        self._draws: dict[str, list] = {}
        self._programs: dict[str, list] = {}

    def _prepare(self, method: str) -> list:
        if method not in self._draws:
            draws, programs = [], []
            for mesh in self.scene.meshes:
                vertex, fragment = shaders(self.scene, mesh, method)
                program = self.ctx.program(vertex_shader=vertex, fragment_shader=fragment)
                data, names = draw_data(mesh, method)
                buffer = self.ctx.buffer(data.tobytes())
                vao = self.ctx.vertex_array(program, [(buffer, " ".join(["3f"] * len(names)), *names)])
                program["model"].write(mesh.matrix.T.astype(np.float32).tobytes())     # GL is column-major
                if "normal_matrix" in program:
                    normal = np.linalg.inv(mesh.matrix[:3, :3]).T
                    program["normal_matrix"].write(normal.T.astype(np.float32).tobytes())
                draws.append(vao)
                programs.append(program)
            self._write_view(programs, self.scene.camera)
            self._draws[method] = draws
            self._programs[method] = programs
        return self._draws[method]

    def _write_view(self, programs: list, camera: Camera) -> None:
        """The camera's uniforms (view-projection, eye) into the programs: all a new view changes."""
        out = self.scene.output
        view = view_rotation(camera) @ translation(-np.asarray(camera.eye, dtype=np.float64))
        view_projection = projection(camera, out.width, out.height) @ view
        matrix = view_projection.T.astype(np.float32).tobytes()
        eye = tuple(float(v) for v in camera.eye)
        for program in programs:
            program["view_projection"].write(matrix)
            if "eye" in program:
                program["eye"].value = eye

    def render(self, method: str, camera: Optional[Camera] = None) -> np.ndarray:
        """A frame of the scene's camera, or with `camera` of that view (its uniforms written, the programs and
        buffers kept; it stays the method's view until another is given)."""
        import moderngl
        draws = self._prepare(method)
        if camera is not None:
            self._write_view(self._programs[method], camera)
        self.fbo.use()
        self.ctx.enable(moderngl.DEPTH_TEST)
        if self.scene.shading.cull == "back":
            self.ctx.enable(moderngl.CULL_FACE)
        else:
            self.ctx.disable(moderngl.CULL_FACE)
        self.fbo.clear(*self.scene.output.background, 1.0, depth=1.0)
        for vao in draws:
            vao.render()
        out = self.scene.output
        rgba = np.frombuffer(self.fbo.read(components=4), dtype=np.uint8).reshape(out.height, out.width, 4)
        return rgba[::-1, :, :3]     # GL's rows start at the bottom


def load_cameras(path: Path, scene: Scene) -> list[Camera]:
    """The views of a --cameras file: the scene's camera with each row's eye, target and up."""
    with np.load(path) as views:
        eyes, targets, ups = (np.asarray(views[name], dtype=np.float64) for name in ("eye", "target", "up"))
    return [replace(scene.camera, eye=tuple(e.tolist()), target=tuple(t.tolist()), up=tuple(u.tolist()))
            for e, t, u in zip(eyes, targets, ups)]


def peer_scene(source: str, size: str, up_axis: str) -> Scene:
    """'builtin', a scene file, or a mesh file in bench/devices.py's scene (as bench/views.py builds it)."""
    from clshade.default_scene import default_scene
    from clshade.scenefile import load_scene, parse_size
    if source == "builtin":
        return default_scene().with_options(size=parse_size(size))
    if Path(source).suffix == ".toml":
        return load_scene(source).with_options(size=parse_size(size))
    from devices import make_scene   # pure Python: it builds a Scene, no OpenCL context
    return make_scene(source, size, up_axis)


def time_views(peer: GLPeer, methods: list[str], cameras: list[Camera], keep: tuple[int, ...],
               out: Path) -> dict[str, float]:
    """Per method, the wall time in ms of all the views, each drawn and read back; the views `keep` saved as
    <method>-<index>.npy in `out`."""
    totals = {}
    for method in methods:
        views = iter(range(len(cameras)))
        # warmed up as clshade is: compilation, uploads, settling; cycling through the views themselves
        warm_up(lambda: peer.render(method, cameras[next(views, 0)]))
        kept = {}
        start = time.perf_counter()
        for index, camera in enumerate(cameras):
            image = peer.render(method, camera)
            if index in keep:
                kept[index] = image
        totals[method] = (time.perf_counter() - start) * 1e3
        for index, image in kept.items():
            np.save(out / f"{method}-{index}.npy", image)
    return totals


def main() -> int:
    parser = argparse.ArgumentParser(description="draw a scene with OpenGL on llvmpipe; print times as JSON")
    parser.add_argument("scene", help="scene TOML file, a mesh file (bench/devices.py's scene), or 'builtin'")
    parser.add_argument("--size", required=True)
    parser.add_argument("--methods", required=True)
    parser.add_argument("--up-axis", choices=("y", "z"), default="y", help="a mesh file's up axis")
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--frames", type=int, help="frames of the scene's own view, each timed")
    mode.add_argument("--cameras", type=Path, help="npz of eye, target, up (N, 3): N views per method, timed in all")
    parser.add_argument("--keep", default="0", help="with --cameras: the views to save, e.g. 0,50")
    parser.add_argument("--out", type=Path, required=True, help="folder for the images (<method>.npy)")
    args = parser.parse_args()
    scene = peer_scene(args.scene, args.size, args.up_axis)
    try:
        peer = GLPeer(scene)
    except PeerUnavailable as error:
        print(json.dumps({"unavailable": str(error)}))
        return 0
    methods = args.methods.split(",")
    if args.cameras is not None:
        cameras = load_cameras(args.cameras, scene)
        keep = tuple(int(index) for index in args.keep.split(",") if index)
        totals = time_views(peer, methods, cameras, keep, args.out)
        print(json.dumps({"renderer": peer.renderer_name, "views": len(cameras), "totals": totals}))
        return 0
    times = {}
    for method in methods:
        warm_up(lambda: peer.render(method))   # as clshade's: shader compilation, buffer uploads, settling
        times[method] = []
        for _ in range(args.frames):
            start = time.perf_counter()
            image = peer.render(method)
            times[method].append((time.perf_counter() - start) * 1e3)
        np.save(args.out / f"{method}.npy", image)
    print(json.dumps({"renderer": peer.renderer_name, "times": times}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
