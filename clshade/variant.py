"""A frame's variant: the state its kernels are built for, and the build options of each stage."""
from __future__ import annotations

from dataclasses import dataclass

from clshade.scene import Shading

TILE_W = 16   # a row of a tile is one work-item's scanline: 16 pixels amortize the span setup
TILE_H = 16


@dataclass(frozen=True)
class Variant:
    """The variant key: small, hashable, printed in debug output."""

    method: str
    model: str
    cull: str
    precision: str
    math: str
    renormalize: bool
    kernels: str
    output: str          # "float32" or "uint8"

    @classmethod
    def of(cls, shading: Shading, output: str) -> "Variant":
        return cls(shading.method, shading.model, shading.cull, shading.precision, shading.math,
                   shading.renormalize, shading.kernels, output)

    def _common(self) -> list[str]:
        options = ["-cl-std=CL1.2"]
        if self.math == "fast":
            options.append("-cl-fast-relaxed-math")
        return options

    def _lighting(self) -> list[str]:
        options = []
        if self.model == "blinn-phong":
            options.append("-DMODEL_BLINN")
        if self.precision == "float64":
            options.append("-DCLSHADE_FP64")
        return options

    def transform_options(self) -> list[str]:
        lit = self.method == "gouraud"
        return self._common() + (["-DMETHOD_GOURAUD"] + self._lighting() if lit else [])

    def setup_options(self) -> list[str]:
        options = self._common()
        if self.method == "flat":
            options += ["-DMETHOD_FLAT"] + self._lighting()
        if self.cull == "back":
            options.append("-DCULL_BACK")
        return options

    def raster_options(self) -> list[str]:
        return self._common() + [f"-DTILE_W={TILE_W}", f"-DTILE_H={TILE_H}"]

    def shade_options(self) -> list[str]:
        options = self._common() + [f"-DMETHOD_{self.method.upper()}"]
        if self.method != "flat":
            options += self._lighting()
        if self.method == "phong" and self.renormalize:
            options.append("-DRENORMALIZE")
        if self.output == "uint8":
            options.append("-DOUTPUT_UCHAR")
        return options
