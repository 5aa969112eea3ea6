"""Typed readers for scene values: each checks one value and returns it as the Scene stores it, or raises the
one message shape, `<scene file name>: <key path>: <what is wrong>` (scenefile.py reads the tables with them)."""
from __future__ import annotations

import math
import numbers
from typing import Any, Sequence

import numpy as np

# the message shape and the single-value checks, re-exported: scenefile.py reads every value through this module
from clshade.checks import boolean, check_keys, choice, error, integer, show  # noqa: F401
from clshade.scene import Vec3


# ---------------------------------------------------------------------------------------------------------------
# Typed readers: each checks one value and returns it as the Scene stores it.


def table(name: str, key: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise error(name, key, f"expected a table, got {show(value)}")
    return value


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
