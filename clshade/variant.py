"""A frame's variant: the state its kernels are built for, and the build options of each stage.

Specialized kernels model only what the scene requires: the number and types of its direct lights are
compile-time constants (unrolled, no type branches), the materials' integer exponents (up to four) are raised by
unrolled repeated squaring (more by a loop over their bits), and the specular and ambient terms are compiled out
where they cannot contribute. Past MAX_SPECIALIZED_LIGHTS direct lights the generic kernel (lights read from a
buffer in a run-time loop) is used, so that the number of variants stays bounded.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from clshade.constants import (MAX_SPECIALIZED_EXPONENTS, MAX_SPECIALIZED_LIGHTS, MAX_SQUARING_EXPONENT,
                                SETUP_LANES, TILE_H, TILE_W)
from clshade.layout import LIGHT_DIRECTIONAL, LIGHT_POINT
from clshade.outputs import plane_layout
from clshade.scene import Scene, Shading

# what a debug frame writes instead of outputs: each pixel's count of covering screen triangles (no depth test)
COVERAGE_COUNT = ("coverage_count",)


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
    output: str                                  # "float32" or "uint8"
    light_types: Optional[tuple[int, ...]] = None  # specialized: each direct light's type; None: generic
    exponents: Optional[tuple[int, ...]] = None  # specialized: the materials' integer exponents, each unrolled
    integer_exponents: bool = False              # specialized: integers, more of them than that: a loop
    specular: bool = True                        # False: no ks or I_s is above 0, specular compiled out
    ambient: bool = True                         # False: no ambient light, ambient term compiled out
    orthographic: bool = False                   # the camera's v is one vector (its eye is at infinity)
    samples: int = 1                             # per pixel, of the colour image
    sample_shading: str = "sample"               # "pixel": multisampling (flat shading's colours are the same)

    @classmethod
    def of(cls, scene: Scene, shading: Shading, output: str) -> "Variant":
        samples = scene.output.samples
        # multisampling lights a triangle once per pixel: flat shading does so at every sample anyway
        multisample = samples > 1 and shading.sample_shading == "pixel" and shading.method != "flat"
        base = cls(shading.method, shading.model, shading.cull, shading.precision, shading.math,
                   shading.renormalize, shading.kernels, output,
                   orthographic=scene.camera.projection == "orthographic", samples=samples,
                   sample_shading="pixel" if multisample else "sample")
        direct = [light for light in scene.lights if light.type != "ambient"]
        if shading.kernels != "specialized" or len(direct) > MAX_SPECIALIZED_LIGHTS:
            return base
        materials = [mesh.material for mesh in scene.meshes]
        exponents = {m.blinn_shininess if shading.model == "blinn-phong" else m.shininess for m in materials}
        integer = all(float(e).is_integer() and 0 <= e <= MAX_SQUARING_EXPONENT for e in exponents)
        return cls(**{**base.__dict__,
                      "light_types": tuple(LIGHT_POINT if light.type == "point" else LIGHT_DIRECTIONAL
                                           for light in direct),
                      "exponents": (tuple(sorted(int(e) for e in exponents))
                                    if integer and len(exponents) <= MAX_SPECIALIZED_EXPONENTS else None),
                      "integer_exponents": integer and len(exponents) > MAX_SPECIALIZED_EXPONENTS,
                      "specular": any(max(m.ks) > 0 for m in materials) and any(max(l.specular) > 0 for l in direct),
                      "ambient": any(light.type == "ambient" and max(light.color) > 0 for light in scene.lights)})

    def _common(self) -> list[str]:
        options = ["-cl-std=CL1.2"]
        if self.math == "fast":
            options += ["-cl-mad-enable", "-cl-no-signed-zeros", "-DMATH_FAST"]
        return options

    def _lighting(self) -> list[str]:
        options = []
        if self.model == "blinn-phong":
            options.append("-DMODEL_BLINN")
        if self.precision == "float64":
            options.append("-DCLSHADE_FP64")
        if self.light_types is not None:
            options += [f"-DN_LIGHTS={len(self.light_types)}",
                        f"-DLIGHT_TYPES={','.join(str(t) for t in self.light_types)}"]
        for index, exponent in enumerate(self.exponents or (), 1):
            options.append(f"-DSPEC_EXPONENT_{index}={exponent}")
        if self.integer_exponents:
            options.append("-DSPEC_INTEGER")
        if not self.specular:
            options.append("-DNO_SPECULAR")
        if not self.ambient:
            options.append("-DNO_AMBIENT")
        if self.orthographic:
            options.append("-DORTHOGRAPHIC")
        return options

    def geometry_options(self) -> list[str]:
        """geometry.cl's: the transform, setup and binning stages."""
        options = self._common()
        if self.cull == "back":
            options.append("-DCULL_BACK")
        return options + [f"-DSETUP_LANES={SETUP_LANES}"] + self._tiles() + self._samples()

    def light_options(self) -> list[str]:
        """light.cl's, which lights Gouraud shading's vertices and flat shading's triangles."""
        return self._common() + [f"-DLANES={self.shade_lanes}"] + self._lighting()

    def _samples(self) -> list[str]:
        return [f"-DSAMPLES={self.samples}"] if self.samples > 1 else []

    @staticmethod
    def _tiles() -> list[str]:
        return [f"-DTILE_W={TILE_W}", f"-DTILE_H={TILE_H}"]

    def raster_options(self, writes: tuple[str, ...] = ("color",)) -> list[str]:
        """The raster stage's, which writes each tile's pixels: the outputs `writes` names (clshade.outputs), the
        colour shaded, or COVERAGE_COUNT's int image."""
        options = self._common() + self._tiles()
        if writes == COVERAGE_COUNT:
            return options + ["-DCOVERAGE_COUNT"]
        if "color" in writes:
            # the other outputs stay at the pixel centre: without a colour image, one sample
            options += ["-DOUTPUT_COLOR", *self.shade_options(), *self._samples()]
            if self.sample_shading == "pixel":
                options.append("-DSAMPLE_SHADING_PIXEL")
        options += [f"-DOUTPUT_{name.upper()}={plane}" for name, plane in plane_layout(writes).items()]
        if "normal" in writes and self.method == "flat":
            options.append("-DFACE_NORMALS")
        return options

    @property
    def shade_lanes(self) -> int:
        """Pixels (or flat shading's triangles) lit at once: one 256-bit vector of the shading arithmetic's
        type."""
        return 4 if self.precision == "float64" else 8

    def shade_options(self) -> list[str]:
        """shade.h's part of the raster stage's options."""
        options = [f"-DLANES={self.shade_lanes}", f"-DMETHOD_{self.method.upper()}"]
        if self.method != "flat":
            options += self._lighting()
        if self.method == "phong" and self.renormalize:
            options.append("-DRENORMALIZE")
        if self.output == "uint8":
            options.append("-DOUTPUT_UCHAR")
        return options
