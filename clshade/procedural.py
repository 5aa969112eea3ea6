"""Generated meshes, for the built-in default scene, tests and benchmarks: (positions (V, 3), faces (F, 3)),
faces counter-clockwise seen from outside (OpenGL's front faces)."""
from __future__ import annotations

import numpy as np

Geometry = tuple[np.ndarray, np.ndarray]


def grid_faces(rows: int, cols: int, wrap_cols: bool, wrap_rows: bool) -> np.ndarray:
    """Two triangles per cell of a (rows x cols) vertex grid, optionally closed around either direction."""
    r_cells = rows if wrap_rows else rows - 1
    c_cells = cols if wrap_cols else cols - 1
    r, c = np.meshgrid(np.arange(r_cells), np.arange(c_cells), indexing="ij")
    r, c = r.ravel(), c.ravel()
    r1, c1 = (r + 1) % rows, (c + 1) % cols
    a, b, d, e = r * cols + c, r * cols + c1, r1 * cols + c, r1 * cols + c1
    return np.concatenate([np.stack([a, d, e], 1), np.stack([a, e, b], 1)]).astype(np.int64)


def uv_sphere(stacks: int = 32, slices: int = 64, radius: float = 1.0) -> Geometry:
    """A latitude-longitude sphere; its poles are rings of coincident vertices (zero-area triangles there)."""
    theta = np.linspace(0.0, np.pi, stacks + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, slices, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    positions = radius * np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    return positions, grid_faces(stacks + 1, slices, wrap_cols=True, wrap_rows=False)


def torus(rings: int = 48, sides: int = 24, major: float = 1.0, minor: float = 0.4) -> Geometry:
    u = np.linspace(0.0, 2.0 * np.pi, rings, endpoint=False)
    v = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    radial = major + minor * np.cos(vv)
    positions = np.stack([radial * np.cos(uu), minor * np.sin(vv), -radial * np.sin(uu)], -1).reshape(-1, 3)
    return positions, grid_faces(rings, sides, wrap_cols=True, wrap_rows=True)


def plane(size: float = 2.0, divisions: int = 1, y: float = 0.0) -> Geometry:
    """A square in the y = const plane facing +y."""
    s = np.linspace(-size / 2.0, size / 2.0, divisions + 1)
    x, z = np.meshgrid(s, s, indexing="ij")
    positions = np.stack([x, np.full_like(x, y), z], -1).reshape(-1, 3)
    faces = grid_faces(divisions + 1, divisions + 1, wrap_cols=False, wrap_rows=False)
    return positions, faces[:, [0, 2, 1]]


def bumpy_plane(divisions: int = 128, size: float = 2.0, frequency: float = 12.0,
                amplitude: float = 0.05) -> Geometry:
    """A height field over the square [-size/2, size/2]^2 of the xz plane, y = amplitude sin(f x) sin(f z)
    (f = frequency, radians per unit length), on a (divisions + 1)^2 vertex grid, facing +y as `plane` does."""
    s = np.linspace(-size / 2.0, size / 2.0, divisions + 1)
    x, z = np.meshgrid(s, s, indexing="ij")
    y = amplitude * np.sin(frequency * x) * np.sin(frequency * z)
    positions = np.stack([x, y, z], -1).reshape(-1, 3)
    faces = grid_faces(divisions + 1, divisions + 1, wrap_cols=False, wrap_rows=False)
    return positions, faces[:, [0, 2, 1]]


def torus_knot(p: int = 2, q: int = 3, segments: int = 256, sides: int = 16, radius: float = 0.12) -> Geometry:
    """A (p, q) torus knot swept by a circular tube, framed by the curve's own normal and binormal."""
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)

    def curve(s: np.ndarray) -> np.ndarray:
        r = 0.6 + 0.3 * np.cos(q * s)
        return np.stack([r * np.cos(p * s), 0.3 * np.sin(q * s), -r * np.sin(p * s)], -1)

    centre = curve(t)
    tangent = curve(t + 1e-4) - curve(t - 1e-4)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.cross(tangent, curve(t + 1e-2) + curve(t - 1e-2) - 2.0 * centre)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    binormal = np.cross(tangent, normal)
    angle = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.cos(angle)[None, :, None] * normal[:, None] + np.sin(angle)[None, :, None] * binormal[:, None]
    positions = (centre[:, None] + radius * ring).reshape(-1, 3)
    # the ring turns clockwise about the tangent, so the grid's winding is reversed to face outward
    return positions, grid_faces(segments, sides, wrap_cols=True, wrap_rows=True)[:, ::-1]
