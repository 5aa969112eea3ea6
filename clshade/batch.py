"""Render jobs (`clshade batch`): many views of one scene written to a folder, in this process or as tasks on a
Dask cluster (docs/distributed.md).

A view's files are `view_00000.png` (5-digit view index) and, with outputs, `view_00000.npz`, each written aside
and renamed, so a file is whole or absent. `manifest.jsonl` gets one line per finished view, written by the
process that runs the job (never by a worker), once the view's files are in place: a rerun of the same job takes
the views the manifest lists whose files are there as done and renders the rest. A view's files are the same bits
whoever renders them: each is `Renderer.update(camera=...)` then `render()`, which is a fresh Renderer's frame.

The work of a task (`render_views`) runs where the task runs, with this process's (or this worker's) Renderers:
one per scene, device and shading options, kept for the life of the process, so a task costs its frames, not a
context and a kernel build. Dask is imported only where a client is asked for (`connect`).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Iterable, Optional, Sequence, Union

import numpy as np

from clshade.errors import ClshadeError, UsageError
from clshade.images import save_png
from clshade.outputs import validate_outputs
from clshade.renderer import Renderer
from clshade.scene import Camera, Scene
from clshade.scenefile import camera_from_table, load_scene, validate_built_scene

MANIFEST = "manifest.jsonl"
VIEWS_PER_TASK = 4         # a task's views: enough to spread a task's overhead, few enough to share out
RENDERERS_KEPT = 4         # Renderers a process keeps (scene, device, options)
INSTALL_HINT = 'pip install "clshade[distributed]"'
CONNECT_TIMEOUT_S = 10


@dataclass(frozen=True)
class Summary:
    rendered: int
    skipped: int                  # already written by an earlier run of the job
    failed: int
    seconds: float
    errors: tuple[str, ...] = field(default=())   # one line per failed view

    def __str__(self) -> str:
        return (f"batch: {self.rendered} views rendered, {self.skipped} skipped (already written), "
                f"{self.failed} failed, in {self.seconds:.1f} s")


View = tuple[int, Union[Camera, dict]]   # a view's index, and its camera or a views file's camera table


def view_stem(index: int) -> str:
    return f"view_{index:05d}"


def parse_shard(text: str) -> tuple[int, int]:
    """--shard I/N: the views whose index is I modulo N."""
    try:
        part, count = (int(value) for value in text.split("/"))
    except ValueError:
        raise UsageError(f"--shard: expected I/N (e.g. 0/4), got {text!r}") from None
    if not 0 <= part < count:
        raise UsageError(f"--shard: expected 0 <= I < N, got {text!r}")
    return part, count


def views_of(cameras: Sequence[Union[Camera, dict]], shard: tuple[int, int]) -> list[View]:
    """The views of `cameras` the shard takes: those whose index is shard[0] modulo shard[1]."""
    return [(index, camera) for index, camera in enumerate(cameras) if index % shard[1] == shard[0]]


def load_views(path: Path) -> list[dict]:
    """A views file: a JSON list of camera tables in the scene file's camera forms. Each table is read when its
    view is rendered, so a bad camera fails its own view only."""
    try:
        views = json.loads(Path(path).read_text())
    except OSError as error:
        raise UsageError(f"{path}: cannot read views file: {error.strerror}") from None
    except (ValueError, UnicodeDecodeError) as error:
        raise UsageError(f"{path}: not JSON: {error}") from None
    if not isinstance(views, list) or not views:
        raise UsageError(f"{path}: expected a non-empty JSON list of camera tables")
    return views


# -- a task's work, in this process or on a worker ------------------------------------------------------------

_renderers: dict[tuple[int, Optional[str]], tuple[Scene, Renderer]] = {}


def _renderer(scene: Scene, device: Optional[str]) -> Renderer:
    key = (id(scene), device)
    if key not in _renderers:
        if len(_renderers) >= RENDERERS_KEPT:
            _renderers.pop(next(iter(_renderers)))
        _renderers[key] = (scene, Renderer(scene, device=device))   # the scene held, so that its id stays its own
    return _renderers[key][1]


def _write_aside(path: Path, write: Callable[[Path], None]) -> None:
    part = path.with_name(path.name + ".part")
    write(part)
    os.replace(part, path)


def _save_npz(path: Path, arrays: dict) -> None:
    with open(path, "wb") as file:
        np.savez_compressed(file, **arrays)


def camera_entry(camera: Union[Camera, dict]) -> Any:
    """A view's camera as its manifest line holds it: the views file's table, or the Camera's fields."""
    return json.loads(json.dumps(camera if isinstance(camera, dict) else asdict(camera)))


def job_key(scene: Scene, outputs: Optional[tuple[str, ...]]) -> str:
    """What a job's views depend on beside their cameras: the image, the shading, the lights, the meshes and the
    outputs. A rerun into the same folder takes a view as done only where its line has this key."""
    digest = hashlib.sha256(repr((scene.output, scene.shading, scene.lights, outputs)).encode())
    for mesh in scene.meshes:
        digest.update(repr((mesh.name, mesh.material)).encode())
        for array in (mesh.positions, mesh.faces, mesh.vertex_normals, mesh.face_normals, mesh.matrix):
            digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()[:16]


def render_views(scene: Scene, views: Sequence[View], out_dir: str, outputs: Optional[tuple[str, ...]],
                 device: Optional[str], job: str) -> list[dict]:
    """Renders each view (the scene's shading options) and writes its files; returns their manifest entries, a
    failed view's with its error."""
    renderer = _renderer(scene, device)
    entries = []
    for index, camera in views:
        start = time.perf_counter()
        entry: dict[str, Any] = {"index": index, "job": job, "camera": camera_entry(camera)}
        try:
            if isinstance(camera, dict):
                camera = camera_from_table(f"views[{index}]", camera)
            renderer.update(camera=camera)
            frame = renderer.render(outputs=(*(outputs or ()), "color"), dtype=np.uint8)
            stem = Path(out_dir) / view_stem(index)
            _write_aside(stem.with_suffix(".png"), lambda part: save_png(part, frame["color"]))
            files = [f"{view_stem(index)}.png"]
            if outputs:
                arrays = {name: frame[name] for name in outputs}
                _write_aside(stem.with_suffix(".npz"), lambda part: _save_npz(part, arrays))
                files.append(f"{view_stem(index)}.npz")
        except (ClshadeError, OSError) as error:
            entries.append({**entry, "error": " ".join(str(error).split())})
            continue
        entries.append({**entry, "files": files, "ms": round((time.perf_counter() - start) * 1e3, 3),
                        "device": renderer.device.info.label, "clshade": _version(),
                        "variant": repr(renderer.variant(dtype=np.uint8))})
    return entries


def _version() -> str:
    try:
        return metadata.version("clshade")
    except metadata.PackageNotFoundError:
        return "unknown"


# -- the job ----------------------------------------------------------------------------------------------

def finished(out_dir: Path, job: str, cameras: Sequence[Union[Camera, dict]]) -> set[int]:
    """The views the manifest lists as written by this job with these cameras whose files are all there (a
    cut-off last line is skipped)."""
    done: set[int] = set()
    try:
        lines = (Path(out_dir) / MANIFEST).read_text().splitlines()
    except FileNotFoundError:
        return done
    for line in lines:
        try:
            entry = json.loads(line)
        except ValueError:
            continue
        index = entry.get("index") if isinstance(entry, dict) else None
        if (isinstance(index, int) and 0 <= index < len(cameras) and "files" in entry and entry.get("job") == job
                and entry.get("camera") == camera_entry(cameras[index])
                and all((Path(out_dir) / name).is_file() for name in entry["files"])):
            done.add(index)
    return done


def run(scene: Union[Scene, str, Path], cameras: Sequence[Union[Camera, dict]], out_dir: Union[str, Path], *,
        outputs: Union[None, str, Sequence[str]] = None, client: Any = None, shard: tuple[int, int] = (0, 1),
        device: Optional[str] = None, views_per_task: int = VIEWS_PER_TASK,
        on_view: Optional[Callable[[dict], None]] = None, **options: object) -> Summary:
    """Renders the views of `cameras` (Camera objects, or camera tables as a views file holds them) whose index
    is shard[0] modulo shard[1] and that an earlier run did not finish, into out_dir, in this process or with
    `client` (a dask.distributed.Client) as tasks of views_per_task views. options: the shading options of
    `render`, checked here before any task is sent. on_view: called with each view's manifest entry as it is
    written (a progress bar, say)."""
    start = time.perf_counter()
    scene = load_scene(scene) if not isinstance(scene, Scene) else validate_built_scene(scene)
    if options:
        scene = scene.with_options(**options)
    outputs = None if outputs is None else tuple(name for name in validate_outputs(outputs) if name != "color")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    job = job_key(scene, outputs)
    done = finished(out_dir, job, cameras)
    mine = views_of(cameras, shard)
    todo = [view for view in mine if view[0] not in done]
    tasks = [todo[k:k + views_per_task] for k in range(0, len(todo), views_per_task)]
    rendered, errors = 0, []
    with open(out_dir / MANIFEST, "a") as manifest:
        for entries in _results(scene, tasks, str(out_dir), outputs, device, job, client):
            for entry in entries:
                manifest.write(json.dumps(entry) + "\n")
                manifest.flush()
                if "error" in entry:
                    errors.append(f"view {entry['index']}: {entry['error']}")
                else:
                    rendered += 1
                if on_view is not None:
                    on_view(entry)
    return Summary(rendered, len(mine) - len(todo), len(errors), time.perf_counter() - start, tuple(errors))


def _results(scene: Scene, tasks: list[list[View]], out_dir: str, outputs: Optional[tuple[str, ...]],
             device: Optional[str], job: str, client: Any) -> Iterable[list[dict]]:
    """Each task's manifest entries as it finishes: here, in order, or on the cluster, as they come. A task the
    cluster could not finish (its workers died more often than Dask retries) fails its views."""
    if client is None:
        for views in tasks:
            yield render_views(scene, views, out_dir, outputs, device, job)
        return
    from distributed import as_completed
    shared = client.scatter(scene, broadcast=True)   # the scene and its meshes travel to each worker once
    futures = {client.submit(render_views, shared, views, out_dir, outputs, device, job, pure=False): views
               for views in tasks}
    for future in as_completed(futures):
        try:
            yield future.result()
        except Exception as error:   # what the cluster raises for a task is that task's views' error
            message = " ".join(f"{type(error).__name__}: {error}".split())
            yield [{"index": index, "job": job, "camera": camera_entry(camera), "error": message}
                   for index, camera in futures[future]]


def connect(scheduler: Optional[str] = None, workers: Optional[int] = None) -> Any:
    """A dask.distributed Client of the scheduler at `scheduler`, or of a LocalCluster of `workers` processes
    on this machine (one thread each: a worker's OpenCL runtime uses every core it is given)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UsageError(f"batch: --scheduler and --workers need Dask: {INSTALL_HINT}") from None
    if scheduler is not None:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as error:
            raise UsageError(f"batch: --scheduler {scheduler}: cannot connect: "
                             f"{' '.join(str(error).split())[:200]}") from None
    # Dask's nanny sets thread limits (OMP_NUM_THREADS=1 and the like) in this process's environment before it
    # starts the workers; they would reach every child process started after it, so they are taken back
    environment = dict(os.environ)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster)
    finally:
        os.environ.clear()
        os.environ.update(environment)
