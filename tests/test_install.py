"""The built wheel, not only the source tree, carries its kernels and renders."""
import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

PROBE = """
import clshade, numpy
from clshade.device import kernel_dir
print(clshade.__file__)
print(kernel_dir())
image = clshade.render(clshade.default_scene(), size=(32, 24))
print(image.shape, float(image.max()))
"""


def test_wheel_finds_its_kernels(tmp_path):
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w",
                            str(tmp_path / "dist")], capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr
    wheel = next((tmp_path / "dist").glob("clshade-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    for source in ROOT.joinpath("kernels").iterdir():
        assert f"clshade/kernels/{source.name}" in names
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    # run from an empty folder with only the unpacked wheel on the path: the source tree is out of reach
    run = subprocess.run([sys.executable, "-c", PROBE], cwd=tmp_path, capture_output=True, text=True,
                         timeout=300, env={**os.environ, "PYTHONPATH": str(site)})
    assert run.returncode == 0, run.stderr
    module, kernels, result = run.stdout.splitlines()
    assert Path(module).is_relative_to(site) and Path(kernels) == site / "clshade" / "kernels"
    assert result.startswith("(24, 32, 3)") and float(result.split()[-1]) > 0.1
