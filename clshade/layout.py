"""numpy mirrors of the structs and constants in kernels/types.h (tests/test_layout.py checks them against the
device)."""
import numpy as np

from clshade.constants import SUBPIXEL

LIGHT_POINT = 1
LIGHT_DIRECTIONAL = 2

frame_params_dtype = np.dtype([
    ("image_size", np.int32, 2),
    ("origin", np.int32, 2),
    ("region_size", np.int32, 2),
    ("guard_ndc", np.float32, 2),
    ("tiles_x", np.int32),
    ("n_tiles", np.int32),
    ("n_vertices", np.int32),
    ("n_tris", np.int32),
    ("overflow_capacity", np.int32),
    ("tile_list_capacity", np.int32),
    ("n_lights", np.int32),
    ("row_pitch", np.int32),
    ("background", np.float32, 4),
    ("view_axis", np.float32, 4),
    ("eye_high", np.float32, 4),
    ("eye_low", np.float32, 4),
])

frame_counts_dtype = np.dtype([
    ("overflow_pieces", np.int32),
    ("tile_entries", np.int32),
])

tile_bin_dtype = np.dtype([
    ("start", np.int32),
    ("count", np.int32),
    ("front", np.int32),
    ("back", np.int32),
])

light_dtype = np.dtype([
    ("position", np.float32, 4),
    ("diffuse", np.float32, 4),
    ("specular", np.float32, 4),
    ("attenuation", np.float32, 4),
    ("type", np.int32),
    ("pad", np.int32, 3),
])

material_dtype = np.dtype([
    ("ambient", np.float32, 4),
    ("kd", np.float32, 4),
    ("ks", np.float32, 4),
    ("alpha", np.float32),
    ("beta", np.float32),
    ("pad", np.int32, 2),
])

mesh_xform_dtype = np.dtype([
    ("model", np.float32, (3, 4)),
    ("mvp", np.float32, (4, 4)),
    ("normal", np.float32, (3, 4)),
])

shading_vertex_dtype = np.dtype([
    ("position", np.float32, 4),
    ("normal", np.float32, 4),
])

raster_tri_dtype = np.dtype([
    ("x", np.int32, 4),
    ("y", np.int32, 4),
    ("z_over_area", np.float32, 4),
    ("inv_w", np.float32, 4),
])

piece_bary_dtype = np.dtype([
    ("vertex", np.float32, (3, 4)),
])

#: struct name in types.h -> its numpy mirror
STRUCTS = {
    "frame_params_t": frame_params_dtype,
    "frame_counts_t": frame_counts_dtype,
    "tile_bin_t": tile_bin_dtype,
    "light_t": light_dtype,
    "material_t": material_dtype,
    "mesh_xform_t": mesh_xform_dtype,
    "shading_vertex_t": shading_vertex_dtype,
    "raster_tri_t": raster_tri_dtype,
    "piece_bary_t": piece_bary_dtype,
}

#: macro in types.h -> its value here
CONSTANTS = {
    "LIGHT_POINT": LIGHT_POINT,
    "LIGHT_DIRECTIONAL": LIGHT_DIRECTIONAL,
    "SUBPIXEL": SUBPIXEL,
}
