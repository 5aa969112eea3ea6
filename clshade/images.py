"""Reading and writing images: 8-bit RGB PNG (value * 255 rounded to nearest, no gamma) and .npy."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from clshade.errors import ClshadeError


def to_uint8(image: np.ndarray) -> np.ndarray:
    """The PNG's 8-bit values of a float image in [0, 1]: value * 255 rounded to nearest (ties to even, as the
    kernels' convert_uchar_sat_rte), computed in float32 like the kernels."""
    if image.dtype == np.uint8:
        return image
    scaled = np.clip(image.astype(np.float32), 0.0, 1.0) * np.float32(255.0)
    return np.rint(scaled).astype(np.uint8)


def save_png(path: Path | str, image: np.ndarray) -> None:
    try:
        Image.fromarray(to_uint8(image), mode="RGB").save(path, format="PNG")
    except OSError as error:
        raise ClshadeError(f"{path}: cannot write PNG: {error}") from None


def load_image(path: Path | str) -> np.ndarray:
    """An image file as (H, W, 3): a PNG as uint8, a .npy as it was saved (float in [0, 1] or uint8)."""
    path = Path(path)
    try:
        if path.suffix.lower() == ".npy":
            image = np.load(path, allow_pickle=False)
        else:
            with Image.open(path) as opened:
                image = np.asarray(opened.convert("RGB"))
    except (OSError, ValueError, Image.DecompressionBombError) as error:
        raise ClshadeError(f"{path}: cannot read image: {error}") from None
    if image.ndim != 3 or image.shape[2] != 3 or not (image.dtype == np.uint8 or image.dtype.kind == "f"):
        raise ClshadeError(f"{path}: expected an RGB image (height, width, 3), got shape {image.shape} "
                           f"of {image.dtype}")
    return image
