"""clshade's cache files: where they live, what a scene is keyed on, and how a JSON cache is read and written.

Every cache is under one folder, `$XDG_CACHE_HOME/clshade`, else `~/.cache/clshade`: the device probes
(clshade.probe), program binaries (clshade.binaries, which CLSHADE_CACHE_DIR may move), --min-ssim's choices
(clshade.choose) and the ideal images bench/tradeoff.py keeps. A cache is only ever a shortcut: one that cannot
be read is measured again, one that cannot be written is not kept.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from dataclasses import fields, is_dataclass
from pathlib import Path

import numpy as np


def cache_home() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "clshade"


def read_json(path: Path) -> dict:
    """The cache's entries; none where it is missing, unreadable or not a JSON object."""
    try:
        cached = json.loads(path.read_text())
        return cached if isinstance(cached, dict) else {}
    except (OSError, ValueError):
        return {}


def write_json(path: Path, entries: dict) -> None:
    """Written aside and renamed: a reader in another process sees the old file or the new one, whole. A read-only
    home keeps nothing: this process keeps its results, the next one measures again."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=path.parent, delete=False, suffix=".tmp") as out:
            try:
                json.dump(entries, out, indent=1, sort_keys=True)
            except BaseException:
                os.unlink(out.name)
                raise
        os.replace(out.name, path)
    except OSError:
        pass


@functools.lru_cache(maxsize=8)   # a Renderer made without a device asks each time: read the sources once
def source_hash(directory: Path, suffixes: tuple[str, ...]) -> str:
    """A hash of the files of `directory` (not its sub-folders) whose names end in `suffixes`: a cache keyed on
    it is measured again after a fix to any of them."""
    digest = hashlib.sha256()
    for path in sorted(directory.iterdir()):
        if path.suffix in suffixes:
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def scene_digest(scene: object) -> str:
    """A hash of everything a scene draws: every field of its dataclasses, the meshes' arrays byte for byte. The
    scene file's path is left out (two copies of one file are one scene)."""
    digest = hashlib.sha256()
    _feed(digest, scene)
    return digest.hexdigest()[:32]


def _feed(digest, value: object) -> None:
    if is_dataclass(value):
        digest.update(type(value).__name__.encode())
        for field in fields(value):
            if field.name != "path":
                digest.update(field.name.encode() + b"=")
                _feed(digest, getattr(value, field.name))
    elif isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value)
        digest.update(f"{array.dtype.str}{array.shape}".encode() + array.tobytes())
    elif isinstance(value, (tuple, list)):
        digest.update(f"({len(value)}".encode())
        for item in value:
            _feed(digest, item)
    else:
        digest.update(repr(value).encode() + b";")
