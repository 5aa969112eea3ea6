"""numpy mirrors of the structs in kernels/types.h (tests/test_layout.py checks them against the device)."""
import numpy as np

LIGHT_POINT = 1
LIGHT_DIRECTIONAL = 2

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
    "light_t": light_dtype,
    "material_t": material_dtype,
    "mesh_xform_t": mesh_xform_dtype,
    "raster_tri_t": raster_tri_dtype,
    "piece_bary_t": piece_bary_dtype,
}
