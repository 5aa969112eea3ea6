"""The pipeline's sizes and limits, each with its unit. Those the kernels share are checked against kernels/
by tests/test_layout.py (SUBPIXEL) or passed to them as build options (the tile size)."""

# -- the screen ---------------------------------------------------------------------------------------------
SUBPIXEL = 256           # grid units per pixel: vertices snap to 1/256 px, the contract's coarsest grid
GUARD_PX = 2.0 ** 20     # px: the guard band's half-width; snapped coordinates stay below 2^29 grid units
# A tile is one raster work-item: larger tiles amortize a triangle's setup over more of its rows and list fewer
# triangles in two tiles, while its visibility buffer must still fit a work-item's private memory.
TILE_W = 32              # px, a multiple of 8 (a tile row is shaded 8 pixels at a time)
TILE_H = 32              # px
SETUP_LANES = 8          # triangles per setup work-item, projected to the grid together in vector lanes
PIXEL_RUN = 8            # px: colour rows are padded to whole runs, which the shading stores as aligned vectors

# -- work-groups --------------------------------------------------------------------------------------------
GROUP = 64               # work-items per group of the per-vertex, per-triangle and per-point stages
# raster work-items hold a tile of depths in private memory: small groups keep a CPU runtime's per-group private
# storage small and give the cores many groups to share
RASTER_GROUP = 4         # work-items (tiles) per group

# -- specialized kernels ------------------------------------------------------------------------------------
MAX_SPECIALIZED_LIGHTS = 8        # direct lights; past this the generic kernel reads them in a run-time loop
MAX_SQUARING_EXPONENT = 2 ** 24   # the largest shininess raised by repeated squaring (exact in float32)
MAX_SPECIALIZED_EXPONENTS = 4     # integer exponents unrolled each; more are raised by a loop over their bits

# -- values -------------------------------------------------------------------------------------------------
# scene units: a point light farther from the eye is moved in to here, same direction, so that its squared
# distance stays finite in float32 (fast math's lengths square before the root)
FAR_LIGHT = 1e18

# -- host caches (entries) ----------------------------------------------------------------------------------
PROGRAM_CACHE_SIZE = 64   # built programs per device: a variant is four, and variants share many
PLAN_CACHE_SIZE = 32      # a Renderer's frame plans, one per variant and output it has drawn
VARIANT_CACHE_SIZE = 64   # a Renderer's render() options -> their variant
