"""The device probe and the default rule built on it: the fastest device whose kernels build, run and draw the
reference's picture, measured once per machine and cached; a device that fails is never the default while
another works."""
import dataclasses
import json
import shutil

import pytest

from clshade import device as device_module
from clshade import probe as probe_module
from clshade.device import list_devices
from clshade.device_choice import default_device
from clshade.probe import Probe, probe, probe_key


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache file's place, and no results kept in this process."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(probe_module, "_RESULTS", {})
    return tmp_path / "clshade" / "devices.json"


def test_a_real_probe_builds_and_runs_the_kernels(device, cache):
    result = probe(device)
    assert result.works, result.error
    assert result.frame_ms > 0 and result.first_frame_s > 0
    assert json.loads(cache.read_text())[probe_key(device)]["works"] is True


def test_a_device_that_is_no_longer_the_one_named_fails_its_probe(device, cache):
    renamed = dataclasses.replace(device, name="no such device")
    result = probe(renamed)
    assert not result.works and "is no longer" in result.error


def kernels_copy(tmp_path):
    """A copy of the kernel sources to change, for CLSHADE_KERNEL_DIR."""
    copy = tmp_path / "kernels"
    shutil.copytree(device_module.kernel_dir(), copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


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
        return answers[info.index], True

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
    monkeypatch.setattr(probe_module, "_measure_in_child", lambda info: (Probe(False, error="fails"), True))
    assert default_device(devices) == devices[0]   # the rule without probes: the lowest index among equals
    monkeypatch.setattr(probe_module, "_measure_in_child", lambda info: pytest.fail("probed a lone device"))
    assert default_device(devices[:1]) == devices[0]


def test_the_cache_key_changes_with_the_kernels(cache, monkeypatch, tmp_path):
    info = fake_devices(1)[0]
    before = probe_key(info)
    copy = kernels_copy(tmp_path)
    (copy / "lighting.h").write_text((copy / "lighting.h").read_text() + "\n/* changed */\n")
    monkeypatch.setenv("CLSHADE_KERNEL_DIR", str(copy))
    assert probe_key(info) != before


def test_an_unreadable_cache_is_measured_again(cache, monkeypatch):
    info = fake_devices(1)[0]
    cache.parent.mkdir(parents=True)
    cache.write_text("{ not json")
    monkeypatch.setattr(probe_module, "_measure_in_child", lambda info: (Probe(True, 1.0, 2.0), True))
    assert probe(info) == Probe(True, 1.0, 2.0)


def test_a_time_out_is_this_process_answer_only(cache, monkeypatch):
    # a loaded machine's time-out is no lasting verdict on the device: kept for this process, not in the file
    info = fake_devices(1)[0]
    measured = []
    monkeypatch.setattr(probe_module, "_measure_in_child",
                        lambda info: measured.append(info) or (Probe(False, error="no frame within 180 s"), False))
    assert not probe(info).works and not probe(info).works and len(measured) == 1
    assert probe_key(info) not in (json.loads(cache.read_text()) if cache.is_file() else {})


def test_a_device_that_draws_a_wrong_picture_fails_its_probe(device, cache, monkeypatch, tmp_path):
    # the ambient term scaled by 1.1 (bench/mutants.py's first fault): the frames still come, but wrong
    copy = kernels_copy(tmp_path)
    lighting = (copy / "lighting.h").read_text()
    assert lighting.count("vec3_lanes color = s->ambient;") == 1
    (copy / "lighting.h").write_text(lighting.replace("vec3_lanes color = s->ambient;",
                                                      "vec3_lanes color = scale3(s->ambient, (real)1.1);"))
    monkeypatch.setenv("CLSHADE_KERNEL_DIR", str(copy))
    result = probe(device)
    assert not result.works and "differs from the reference" in result.error
