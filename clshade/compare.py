"""Image comparison: SSIM (scikit-image), PSNR and the largest absolute difference.

scikit-image is imported where an image is compared: its import (SciPy's among it) takes about 0.4 s, which a
process that only renders never needs."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clshade.errors import UsageError

SSIM_WINDOW = 7   # scikit-image's default Gaussian-free 7x7 window


@dataclass(frozen=True)
class Comparison:
    ssim: float      # mean structural similarity, data_range 1, over the colour channels
    psnr: float      # dB; inf for identical images
    max_abs: float   # largest absolute difference of a channel, in [0, 1] units

    def __str__(self) -> str:
        return f"SSIM {self.ssim:.6f}  PSNR {self.psnr:.2f} dB  max abs error {self.max_abs:.6f}"


def as_unit_float(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) float64 in [0, 1] from a float image or the PNG's 8-bit values."""
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise UsageError(f"expected an image of shape (height, width, 3), got {image.shape}")
    if image.dtype == np.uint8:
        return image.astype(np.float64) / 255.0
    return image.astype(np.float64)


def compare(a: np.ndarray, b: np.ndarray) -> Comparison:
    """SSIM, PSNR and max absolute error between two (H, W, 3) images (float in [0, 1], or uint8)."""
    from skimage.metrics import peak_signal_noise_ratio, structural_similarity

    a, b = as_unit_float(a), as_unit_float(b)
    if a.shape != b.shape:
        raise UsageError(f"images differ in size: {a.shape[1]}x{a.shape[0]} and {b.shape[1]}x{b.shape[0]}")
    smallest = min(a.shape[:2])
    window = min(SSIM_WINDOW, smallest if smallest % 2 else smallest - 1)
    if window < 3:
        raise UsageError(f"SSIM needs images of at least 3x3 pixels, got {a.shape[1]}x{a.shape[0]}")
    ssim = structural_similarity(a, b, data_range=1.0, channel_axis=-1, win_size=window)
    max_abs = float(np.abs(a - b).max())
    psnr = float("inf") if max_abs == 0 else float(peak_signal_noise_ratio(a, b, data_range=1.0))
    return Comparison(float(ssim), psnr, max_abs)


@dataclass(frozen=True)
class FrameMatch:
    """How a frame (colour and triangle ids) compares with another's, e.g. the float64 reference's."""
    pixels: int          # in the frame
    covered: int         # covered in either frame
    id_mismatches: int   # pixels whose visible triangle differs (the background counts as -1)
    max_abs: float       # largest colour difference on the pixels whose triangles agree
    ssim: float

    def __str__(self) -> str:
        return (f"{self.id_mismatches} of {self.covered} covered pixels show another triangle, "
                f"max abs {self.max_abs:.2e} where they agree, SSIM {self.ssim:.6f}")


def match_frames(image: np.ndarray, ids: np.ndarray, other: np.ndarray, other_ids: np.ndarray) -> FrameMatch:
    """Compares colour (H, W, 3) and triangle ids (H, W) with another frame's, pixel by pixel: SSIM passes images
    that are plainly wrong (an ambient term x 1.1 scores 0.99996), a pixel-wise comparison does not. Colours are
    compared only where the triangles agree: float32 rounding may give a pixel whose centre lies within an ulp of
    an edge to the neighbouring triangle, which is counted, not excused."""
    same = ids == other_ids
    covered = int(((ids >= 0) | (other_ids >= 0)).sum())
    difference = np.abs(as_unit_float(image) - as_unit_float(other))[same]
    return FrameMatch(ids.size, covered, int((~same).sum()), float(difference.max()) if difference.size else 0.0,
                      compare(image, other).ssim)
