"""The device probe and the default rule built on it: the fastest device whose kernels build and run, measured
once per machine and cached; a device that fails is never the default."""
import dataclasses

import pytest

from clshade import device as device_module
from clshade import probe as probe_module
from clshade.device import default_device, list_devices
from clshade.probe import Probe, probe, probe_key


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    return tmp_path / "clshade" / "devices.json"


def test_a_real_probe_builds_and_runs_the_kernels(device, cache):
    result = probe(device)
    assert result.works, result.error
    assert result.frame_ms > 0 and result.first_frame_s > 0
    assert cache.is_file() and probe_key(device) in cache.read_text()


def test_a_device_that_is_no_longer_the_one_named_fails_its_probe(device, cache):
    renamed = dataclasses.replace(device, name="no such device")
    result = probe(renamed)
    assert not result.works and "is no longer" in result.error


def fake_devices(n: int):
    real = [info for info in list_devices() if not info.is_simulator]
    if not real:
        pytest.fail("no OpenCL device found")
    return [dataclasses.replace(real[0], index=k, name=f"fake device {k}") for k in range(n)]


def test_the_default_is_the_fastest_that_works_and_is_measured_once(cache, monkeypatch):
    devices = fake_devices(3)
    answers = {0: Probe(True, 1.0, 9.0), 1: Probe(False, error="INVALID_PROGRAM"), 2: Probe(True, 2.0, 4.0)}
    measured = []

    def measure(info):
        measured.append(info.index)
        return answers[info.index]

    monkeypatch.setattr(probe_module, "_measure_in_child", measure)
    assert default_device(devices).index == 2
    assert sorted(measured) == [0, 1, 2]
    # the failing device is never chosen, however fast it would be; and the cache answers from now on
    answers[1] = Probe(False, error="segfault", frame_ms=None)
    assert default_device(devices).index == 2 and len(measured) == 3
    assert probe(devices[1]) == Probe(False, error="INVALID_PROGRAM")
    assert probe(devices[0], refresh=True) == answers[0] and len(measured) == 4


def test_when_no_device_works_the_rule_falls_back_and_one_device_is_not_probed(cache, monkeypatch):
    devices = fake_devices(2)
    monkeypatch.setattr(probe_module, "_measure_in_child", lambda info: Probe(False, error="fails"))
    assert default_device(devices) in devices
    monkeypatch.setattr(probe_module, "_measure_in_child", lambda info: pytest.fail("probed a lone device"))
    assert default_device(devices[:1]) == devices[0]


def test_the_cache_key_changes_with_the_kernels(cache, monkeypatch, tmp_path):
    info = fake_devices(1)[0]
    before = probe_key(info)
    copy = tmp_path / "kernels"
    copy.mkdir()
    for source in device_module.kernel_dir().iterdir():
        if source.is_file():
            (copy / source.name).write_bytes(source.read_bytes())
    (copy / "lighting.h").write_text((copy / "lighting.h").read_text() + "\n/* changed */\n")
    monkeypatch.setenv("CLSHADE_KERNEL_DIR", str(copy))
    assert probe_key(info) != before


def test_an_unreadable_cache_is_measured_again(cache, monkeypatch):
    info = fake_devices(1)[0]
    cache.parent.mkdir(parents=True)
    cache.write_text("{ not json")
    monkeypatch.setattr(probe_module, "_measure_in_child", lambda info: Probe(True, 1.0, 2.0))
    assert probe(info) == Probe(True, 1.0, 2.0)
