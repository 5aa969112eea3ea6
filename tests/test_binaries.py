"""Program binaries kept by clshade (clshade.binaries): read back instead of a build, keyed by what they depend on,
and never a failure where a file is missing, unreadable, refused or unwritable."""
import uuid

import pyopencl as cl
import pytest

from clshade import binaries
from clshade.device import ComputeDevice, kernel_source
from clshade.stages import RASTER
from tests.test_layout import VARIANT


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(binaries.CACHE_ENV, str(tmp_path / "programs"))
    return tmp_path / "programs"


def unique_raster_options() -> list[str]:
    """The raster stage's options plus a define no other build has: a program this process has not built."""
    return RASTER.options(VARIANT, ("color",)) + [f"-DCLSHADE_UNCACHED={uuid.uuid4().int % 2 ** 62}"]


def test_a_kept_binary_is_read_back_instead_of_a_build(device, cache):
    compute = ComputeDevice(device)
    options = unique_raster_options()
    built = compute.program(RASTER.source, options)
    assert compute.builds == 1
    compute.keep_binaries()
    kept = sorted(cache.glob("*.bin"))
    assert len(kept) == 1 and kept[0].stat().st_size > 0
    assert not list(cache.glob("*.part"))
    compute._programs.pop((RASTER.source, tuple(options)))   # as a new process would find it: not in memory
    again = compute.program(RASTER.source, options)
    assert compute.builds == 1 and again is not built
    assert cl.Kernel(again, RASTER.kernel).num_args == cl.Kernel(built, RASTER.kernel).num_args


def test_the_file_names_everything_a_binary_depends_on(device, cache):
    source, options = kernel_source(RASTER.source), RASTER.options(VARIANT, ("color",))
    path = binaries.binary_path(device.device, source, options)
    assert path.parent == cache
    assert binaries.binary_path(device.device, source, options) == path
    assert binaries.binary_path(device.device, source, options + ["-DMORE"]) != path
    assert binaries.binary_path(device.device, source + "\n", options) != path


def test_a_missing_or_refused_binary_is_built_from_source(device, cache):
    compute = ComputeDevice(device)
    options = unique_raster_options()
    path = binaries.binary_path(device.device, kernel_source(RASTER.source), options)
    assert binaries.load(compute.context, device.device, path, options) is None     # no file
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not a program binary" * 100)
    assert binaries.load(compute.context, device.device, path, options) is None     # refused by the runtime
    program = compute.program(RASTER.source, options)
    assert compute.builds == 1 and cl.Kernel(program, RASTER.kernel).num_args > 0


def test_an_unwritable_cache_keeps_nothing_and_says_nothing(device, tmp_path, monkeypatch):
    blocked = tmp_path / "a file"
    blocked.write_text("")
    monkeypatch.setenv(binaries.CACHE_ENV, str(blocked / "programs"))   # a folder inside a file: cannot be made
    compute = ComputeDevice(device)
    compute.program(RASTER.source, unique_raster_options())
    compute.keep_binaries()
    assert blocked.read_text() == ""


def test_an_empty_cache_setting_keeps_no_binaries(monkeypatch):
    monkeypatch.setenv(binaries.CACHE_ENV, "")
    assert binaries.cache_dir() is None
    monkeypatch.delenv(binaries.CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", "/somewhere")
    assert str(binaries.cache_dir()) == "/somewhere/clshade/programs"
