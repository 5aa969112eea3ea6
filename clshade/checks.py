"""The one message shape of every validator, and the checks of single values (keys, integers, booleans,
choices) that need no scene vocabulary.

It imports nothing of clshade but its errors, so that both `scene.py` (`Scene.with_options`) and the scene file's
readers (`values.py`, `scenefile.py`) can use it without importing each other.
"""
from __future__ import annotations

import json
import numbers
import re
from typing import Any, Sequence

import numpy as np

from clshade.errors import SceneError

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


# ---------------------------------------------------------------------------------------------------------------
# Messages


def error(name: str, key: str, message: str) -> SceneError:
    """The one message shape: `<scene file name>: <key path>: <what is wrong>`."""
    return SceneError(f"{name}: {key}: {message}")


def clip(text: str, limit: int = 40) -> str:
    """Long values (a fuzzer's, or a pasted array) are cut so a message stays one readable line."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def show(value: Any) -> str:
    """A value as a message quotes it: TOML spelling for scalars, a summary for arrays and tables."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Real):
        return clip(repr(value))
    if isinstance(value, str):
        return clip(json.dumps(value))
    if isinstance(value, (list, tuple)):
        return f"an array of {len(value)}"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def key_text(key: Any) -> str:
    """A key as TOML would write it: bare if it can be, quoted otherwise."""
    if isinstance(key, str) and BARE_KEY.fullmatch(key):
        return key
    return clip(json.dumps(str(key)))


# ---------------------------------------------------------------------------------------------------------------
# Single values


def check_keys(name: str, prefix: str, table: dict, allowed: Sequence[str]) -> None:
    """Unknown keys are errors (a typo must not silently fall back to a default)."""
    for key in table:
        if key not in allowed:
            raise error(name, prefix + key_text(key), "unknown key")


def integer(name: str, key: str, value: Any) -> int:
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise error(name, key, f"expected an integer, got {show(value)}")
    return int(value)


def boolean(name: str, key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise error(name, key, f"expected true or false, got {show(value)}")
    return value


def choice(name: str, key: str, value: Any, choices: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(f'"{choice}"' for choice in choices)
        raise error(name, key, f"expected one of {listed}, got {show(value)}")
    return value
