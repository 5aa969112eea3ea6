"""Guards against faults that the rest of the suite let through in bench/mutants.py's mutation run
(docs/testing.md lists which test kills each fault): each is a property of the contract, held to the float64
reference in a scene small enough to be quick and built so that the property is actually exercised."""
import numpy as np

from clshade import Renderer
from clshade.meshes import make_mesh
from clshade.reference import coverage_reference
from tests.scenes import scene_of

EYE = (0.0, 0.0, 3.0)


def test_large_and_small_triangles_are_binned_into_every_tile_they_touch(device):
    # Tall triangles (spanning three tiles: binned by the edge tests against each tile) and short ones (within a
    # 2 x 2 block: binned by their pixel range) whose vertical or horizontal edge lies within a pixel and a half
    # of a 32-pixel tile border, 0.1 px or more from any pixel centre (so float32 and float64 snapping agree):
    # many of them reach a single pixel column or row past a tile's border, or stop one short of it, and those
    # pixels must be drawn. Coverage counts, summed over all of them, equal the reference rasterizer's.
    size, half = 96, np.tan(np.radians(30.0)) * 3.0    # z = 0 seen from z = 3 at fov 60: affine to pixels
    triangles = []
    for border in (32.0, 64.0):
        for offset in (-1.4, -1.1, -0.8, -0.4, -0.2, 0.2, 0.4, 0.7, 1.2):
            edge = border + offset
            for low, high in ((2.0, 94.0), (22.0, 42.0)):            # many tiles, one 2 x 2 block
                for side in (12.0, -12.0):                           # the triangle right or left of its edge
                    for axis in (0, 1):                              # a vertical edge, or a horizontal one
                        pixels = [(edge, low), (edge, high), (edge + side, (low + high) / 2.0)]
                        triangles.append([p if axis == 0 else p[::-1] for p in pixels])
    pixels = np.array(triangles, dtype=np.float64).reshape(-1, 2)
    positions = np.stack([(pixels[:, 0] / (size / 2) - 1.0) * half, (1.0 - pixels[:, 1] / (size / 2)) * half,
                          np.zeros(len(pixels))], axis=1)
    faces = np.arange(len(positions)).reshape(-1, 3)
    scene = scene_of([make_mesh("edges", positions, faces, normals="face")], width=size, height=size, eye=EYE,
                     cull="none")   # both windings
    counts = Renderer(scene, device=device).coverage_counts()
    assert counts.max() >= 2   # the triangles overlap: a pixel of any one of them missing shows in the sum
    np.testing.assert_array_equal(counts, coverage_reference(scene))

