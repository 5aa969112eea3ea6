"""Render jobs (clshade.batch, `clshade batch`): each view's files are a fresh Renderer's frame, a rerun renders only
what is missing, shards cover every view once, and on a real Dask cluster (a LocalCluster of worker processes, and
the `dask scheduler` / `dask worker` commands) the same bits, also when a worker dies mid-job."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import distributed
import numpy as np
import pytest

import clshade
from clshade import batch
from clshade.device_choice import choose_device
from clshade.images import load_image
from tests.scenes import torus_scene

DEVICE = str(choose_device().index)   # named, so that every process draws on the same device


def job(views: int = 6, size: int = 32):
    scene = torus_scene(size)
    return scene, clshade.orbit(scene.camera, views)


def manifest(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / batch.MANIFEST).read_text().splitlines()]


def files_of(folder: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in sorted(folder.glob("view_*")) if path.suffix != ".part"}


def test_each_view_is_a_fresh_renderers_frame(device, tmp_path):
    scene, cameras = job(4)
    summary = batch.run(scene, cameras, tmp_path, outputs=("depth", "triangle_id"), device=str(device.index))
    assert (summary.rendered, summary.skipped, summary.failed) == (4, 0, 0)
    lines = manifest(tmp_path)
    assert sorted(line["index"] for line in lines) == [0, 1, 2, 3]
    for line in lines:
        fresh = clshade.Renderer(scene, device=device)
        fresh.update(camera=cameras[line["index"]])
        frame = fresh.render(outputs=("depth", "triangle_id", "color"), dtype=np.uint8)
        stem = batch.view_stem(line["index"])
        assert line["files"] == [f"{stem}.png", f"{stem}.npz"]
        np.testing.assert_array_equal(load_image(tmp_path / f"{stem}.png"), frame["color"])
        with np.load(tmp_path / f"{stem}.npz") as arrays:
            assert sorted(arrays.files) == ["depth", "triangle_id"]
            np.testing.assert_array_equal(arrays["depth"], frame["depth"])
            np.testing.assert_array_equal(arrays["triangle_id"], frame["triangle_id"])
        assert line["device"] == device.label and line["ms"] > 0 and "Variant(" in line["variant"]
        assert line["camera"]["eye"] == list(cameras[line["index"]].eye)
    assert not list(tmp_path.glob("*.part"))


def test_an_interrupted_job_rerun_renders_only_the_rest(tmp_path):
    scene, cameras = job(7)
    whole = tmp_path / "whole"
    batch.run(scene, cameras, whole, device=DEVICE)
    cut = tmp_path / "cut"
    seen = []

    def interrupt(entry):
        seen.append(entry["index"])
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        batch.run(scene, cameras, cut, device=DEVICE, on_view=interrupt)
    again = batch.run(scene, cameras, cut, device=DEVICE)
    assert (again.rendered, again.skipped) == (4, 3)
    assert sorted(line["index"] for line in manifest(cut)) == list(range(7))   # each view once
    assert files_of(cut) == files_of(whole)
    # a view whose file went missing is rendered again; one whose job changed (another method) too
    (cut / "view_00005.png").unlink()
    assert batch.run(scene, cameras, cut, device=DEVICE).rendered == 1
    assert files_of(cut) == files_of(whole)
    assert batch.run(scene.with_options(method="flat"), cameras, cut, device=DEVICE).rendered == 7


def test_shards_cover_every_view_exactly_once(tmp_path):
    scene, cameras = job(8)
    counts = [batch.run(scene, cameras, tmp_path, shard=(part, 3), device=DEVICE).rendered for part in range(3)]
    assert counts == [3, 3, 2]
    assert sorted(line["index"] for line in manifest(tmp_path)) == list(range(8))
    assert batch.run(scene, cameras, tmp_path, device=DEVICE).skipped == 8


def test_a_bad_camera_fails_its_own_view_and_the_others_finish(tmp_path, run_cli):
    views = tmp_path / "views.json"
    views.write_text(json.dumps([{"eye": [0, 1, 3], "target": [0, 0, 0]}, {"eye": [0, 1, 3], "target": [0, 0, 0],
                                 "fov_y": 200}, {"eye": [1, 1, 3], "target": [0, 0, 0]}]))
    code, out, err = run_cli("batch", "--out", tmp_path / "out", "--views", views, "--size", "24x16",
                             "--device", DEVICE)
    assert code == 1 and "2 views rendered" in out and "1 failed" in out, out
    assert "view 1: views[1]: camera.fov_y: must be in (0, 180)" in err and "Traceback" not in err
    failed = [line for line in manifest(tmp_path / "out") if "error" in line]
    assert [line["index"] for line in failed] == [1]
    assert sorted(path.name for path in (tmp_path / "out").glob("*.png")) == ["view_00000.png", "view_00002.png"]


def test_bad_input_is_one_line_and_exit_2(cli_error, tmp_path):
    assert "missing.toml" in cli_error("batch", tmp_path / "missing.toml", "--out", tmp_path, "--orbit", "2")
    bad = tmp_path / "bad.json"
    bad.write_text("[")
    assert "bad.json: not JSON" in cli_error("batch", "--out", tmp_path, "--views", bad)
    bad.write_text("{}")
    assert "bad.json: expected a non-empty JSON list" in cli_error("batch", "--out", tmp_path, "--views", bad)
    assert "--shard" in cli_error("batch", "--out", tmp_path, "--orbit", "2", "--shard", "3/3")
    assert "orbit: n:" in cli_error("batch", "--out", tmp_path, "--orbit", "0")
    start = time.perf_counter()
    line = cli_error("batch", "--out", tmp_path, "--orbit", "2", "--scheduler", "tcp://127.0.0.1:9")
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in line
    assert time.perf_counter() - start < 60


def test_without_dask_a_cluster_is_refused_with_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)   # `import distributed` then raises ImportError
    with pytest.raises(clshade.UsageError, match=r'pip install "clshade\[distributed\]"'):
        batch.connect(workers=1)


# -- on a real cluster -------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def client():
    with batch.connect(workers=2) as connected:
        connected.wait_for_workers(2, timeout=120)
        yield connected
        connected.cluster.close()


@pytest.fixture(autouse=True)
def environment():
    """The environment as it was: a nanny that starts a worker again (after test_a_worker_killed_mid_job...) sets
    Dask's thread limits in this process's environment, which would reach other tests' child processes."""
    before = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(before)


def test_a_local_cluster_writes_the_same_bits_as_one_process(client, tmp_path):
    scene, cameras = job(9)
    batch.run(scene, cameras, tmp_path / "here", outputs=("depth",), device=DEVICE)
    summary = batch.run(scene, cameras, tmp_path / "cluster", outputs=("depth",), device=DEVICE, client=client,
                        views_per_task=2)
    assert (summary.rendered, summary.failed) == (9, 0)
    assert files_of(tmp_path / "cluster") == files_of(tmp_path / "here")
    assert len({line["device"] for line in manifest(tmp_path / "cluster")}) == 1


def test_a_worker_killed_mid_job_costs_only_its_tasks(client, tmp_path):
    scene, cameras = job(16)
    batch.run(scene, cameras, tmp_path / "here", device=DEVICE)
    pids = client.run(os.getpid)
    killed = []

    def kill_one(entry):
        if not killed:
            killed.append(next(iter(pids.values())))
            os.kill(killed[0], signal.SIGKILL)

    summary = batch.run(scene, cameras, tmp_path / "cluster", device=DEVICE, client=client, views_per_task=1,
                        on_view=kill_one)
    assert killed and (summary.rendered, summary.failed) == (16, 0)
    assert sorted(line["index"] for line in manifest(tmp_path / "cluster")) == list(range(16))
    assert files_of(tmp_path / "cluster") == files_of(tmp_path / "here")
    client.wait_for_workers(2, timeout=120)   # the nanny starts another for the tests after this one


def test_the_dask_scheduler_and_worker_commands_serve_clshade_batch(tmp_path, run_cli):
    dask = Path(sys.executable).parent / "dask"
    scheduler_file = tmp_path / "scheduler.json"
    processes = [subprocess.Popen([dask, "scheduler", "--scheduler-file", scheduler_file, "--no-dashboard",
                                   "--port", "0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        processes.append(subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                           "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with distributed.Client(address, timeout=30) as watcher:
            watcher.wait_for_workers(1, timeout=120)
        args = ("--orbit", "5", "--size", "32x24", "--device", DEVICE, "--quiet")
        assert run_cli("batch", "--out", tmp_path / "here", *args)[0] == 0
        code, out, err = run_cli("batch", "--out", tmp_path / "cluster", "--scheduler", address, *args)
        assert code == 0 and "5 views rendered" in out, err
        assert files_of(tmp_path / "cluster") == files_of(tmp_path / "here")
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            process.wait(timeout=60)
