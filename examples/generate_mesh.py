"""Writes examples/knot.obj, the mesh examples/scene.toml draws (a (2, 3) torus knot, 16k triangles).

    python examples/generate_mesh.py
"""
from pathlib import Path

import trimesh

from clshade.procedural import torus_knot

if __name__ == "__main__":
    positions, faces = torus_knot(segments=512, sides=16)
    out = Path(__file__).with_name("knot.obj")
    trimesh.Trimesh(positions, faces, process=False).export(out, include_normals=False)
    print(f"wrote {out}: {len(positions)} vertices, {len(faces)} triangles")
