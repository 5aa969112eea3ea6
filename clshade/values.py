"""Typed readers for scene values: each checks one value and returns it as the Scene stores it, or raises the
one message shape, `<scene file name>: <key path>: <what is wrong>` (scenefile.py reads the tables with them)."""
from __future__ import annotations

import json
import math
import numbers
import re
from typing import Any, Sequence

import numpy as np

from clshade.errors import SceneError
from clshade.scene import Vec3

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
# Typed readers: each checks one value and returns it as the Scene stores it.


def table(name: str, key: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise error(name, key, f"expected a table, got {show(value)}")
    return value


def check_keys(name: str, prefix: str, table: dict, allowed: Sequence[str]) -> None:
    """Unknown keys are errors (a typo must not silently fall back to a default)."""
    for key in table:
        if key not in allowed:
            raise error(name, prefix + key_text(key), "unknown key")


def required(name: str, prefix: str, table: dict, field: str) -> Any:
    if field not in table:
        raise error(name, prefix + field, "required key missing")
    return table[field]


def is_number(value: Any) -> bool:
    # bool is an int subclass in Python, but the contract says booleans are not numbers.
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def number(name: str, key: str, value: Any) -> float:
    """A finite number (integers accepted) as a float."""
    if not is_number(value):
        raise error(name, key, f"expected a number, got {show(value)}")
    try:
        number = float(value)
    except OverflowError:   # an integer beyond float64's range
        raise error(name, key, f"out of float64's range, got {show(value)}") from None
    if not math.isfinite(number):
        raise error(name, key, f"must be finite, got {show(value)}")
    return number


def nonnegative(name: str, key: str, value: Any) -> float:
    result = number(name, key, value)
    if result < 0:
        raise error(name, key, f"must be >= 0, got {show(value)}")
    return result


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


def array(name: str, key: str, value: Any, what: str) -> Sequence[Any]:
    if not isinstance(value, (list, tuple)):
        raise error(name, key, f"expected an array of {what}, got {show(value)}")
    return value


def vec3(name: str, key: str, value: Any) -> Vec3:
    """Three finite numbers."""
    items = array(name, key, value, "3 numbers")
    if len(items) != 3:
        raise error(name, key, f"expected 3 numbers, got {len(items)}")
    x, y, z = (number(name, f"{key}[{i}]", item) for i, item in enumerate(items))
    return (x, y, z)


def nonnegative_vec3(name: str, key: str, value: Any) -> Vec3:
    """Three numbers >= 0: a linear RGB colour or reflectance (which may exceed 1), or attenuation a, b, c."""
    vector = vec3(name, key, value)
    for i, component in enumerate(vector):
        if component < 0:
            raise error(name, f"{key}[{i}]", f"must be >= 0, got {show(value[i])}")
    return vector


def nonzero(name: str, key: str, vector: Vec3) -> Vec3:
    if vector == (0.0, 0.0, 0.0):
        raise error(name, key, "must not be zero")
    return vector
