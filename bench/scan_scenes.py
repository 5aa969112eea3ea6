"""Scene files for meshes given by path (the scans in ../shared/meshes, or any others), in the scene
bench/devices.py and bench/ab.py draw a mesh in (bench/scaling.py's: three lights, a Phong material): fitted to a
2-unit box at the origin, seen from the front; one file per mesh and size. A mesh whose longest side is z
(nefertiti's bust, rocker-arm) is turned z-up to y-up, so that the camera sees its front rather than its top.
--subdivide MESH:K also writes MESH subdivided K times by trimesh (each time 4x the triangles), e.g.
rocker-arm.obj:3 for 1.3M.

    python bench/scan_scenes.py ../shared/meshes/*.obj --out /tmp/scans [--sizes 800x600,1920x1080]
        [--subdivide rocker-arm.obj:3]

Prints the files' paths, one a line, for `bench/vs_llvmpipe.py $(python bench/scan_scenes.py ...)`.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from devices import EYE, Z_UP_TO_Y_UP
from scaling import SCENE


def subdivided(mesh: Path, times: int, folder: Path) -> Path:
    """MESH subdivided `times` times (trimesh's midpoint subdivision), written once as PLY into folder."""
    import trimesh
    path = folder / f"{mesh.stem}-x{4 ** times}.ply"
    if not path.exists():
        loaded = trimesh.load(mesh, force="mesh", process=False)
        vertices, faces = loaded.vertices, loaded.faces
        for _ in range(times):
            vertices, faces = trimesh.remesh.subdivide(vertices, faces)
        trimesh.Trimesh(vertices, faces, process=False).export(path)
    return path


def z_up(mesh: Path) -> bool:
    import trimesh
    extents = trimesh.load(mesh, force="mesh", process=False).extents
    return extents[2] > max(extents[0], extents[1])


def write_scenes(meshes: list[Path], folder: Path, sizes: list[tuple[int, int]]) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for mesh in meshes:
        mesh_line = f'path = "{mesh.resolve().as_posix()}"'
        placed = mesh_line + "\nfit = true" + (f"\nmatrix = {Z_UP_TO_Y_UP}" if z_up(mesh) else "")
        for width, height in sizes:
            path = folder / f"{mesh.stem}-{width}x{height}.toml"
            text = SCENE.format(width=width, height=height, eye=list(EYE), mesh=mesh.resolve().as_posix())
            path.write_text(f"# {mesh.name} at {width}x{height}, written by bench/scan_scenes.py\n"
                            + text.replace(mesh_line, placed))
            paths.append(path)
    return paths


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("meshes", nargs="*", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--sizes", default="800x600,1920x1080")
    parser.add_argument("--subdivide", action="append", default=[], metavar="MESH:K")
    args = parser.parse_args()
    sizes = [tuple(int(v) for v in size.split("x")) for size in args.sizes.split(",")]
    meshes = list(args.meshes)
    for spec in args.subdivide:
        name, _, times = spec.rpartition(":")
        if not name or not times.isdigit():
            parser.error(f"--subdivide {spec!r}: expected MESH:K, e.g. ogre.obj:2")
        source = Path(name)
        if not source.exists():
            source = next((m for m in args.meshes if m.name == name), source)
        if not source.exists():
            parser.error(f"--subdivide {spec!r}: no mesh {name}")
        args.out.mkdir(parents=True, exist_ok=True)
        meshes.append(subdivided(source, int(times), args.out))
    if not meshes:
        parser.error("no meshes given")
    for path in write_scenes(meshes, args.out, sizes):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
