"""Two runs of bench/tradeoff.py, row by row: does "x baseline" reproduce?

    python bench/agree.py FIRST.csv SECOND.csv [--within 10] [--out FILE.md]

Prints how many variants' x baseline lie within --within per cent of each other (the difference over the smaller of
the two), the median and largest difference, and each scene's baseline ms in both runs and how many of its rows lie
outside: baselines far apart say that the machine ran the scene in another state (a neighbour's load, a slow spell
as long as the run), which can move the cheap frames' ratios (a cost added to every frame pulls them toward 1) and
which no rule of timing within one run can cancel. With --out, writes the two runs' columns, every row, as a
Markdown table (docs/tradeoff.md shows one). Exit status 1 where a row is outside --within, 2 for files that cannot
be compared.
"""
from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path
from typing import Optional, Sequence

from clshade.choose import label
from tradeoff import BASELINE, COLUMNS

VARIANT = ("scene",) + tuple(BASELINE)          # the columns that name a row


class Unusable(Exception):
    """A file that cannot be compared: its name and why."""


def read_run(path: Path) -> dict[tuple, dict]:
    """A tradeoff.csv's rows by variant, each with its label, x baseline and ms checked."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as error:
        raise Unusable(f"{path}: {error.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as error:
        raise Unusable(f"{path}: not a CSV file ({error})") from None
    missing = [c for c in COLUMNS if rows and c not in rows[0]]
    if not rows or missing:
        raise Unusable(f"{path}: not a bench/tradeoff.py CSV ({'no rows' if not rows else 'no ' + ', '.join(missing)})")
    runs = {}
    for line, row in enumerate(rows, 2):                                # line 1 is the header
        key = tuple(row[c] for c in VARIANT)
        if key in runs:
            raise Unusable(f"{path}, line {line}: the variant {_label(row, path, line)} of {row['scene']} again")
        runs[key] = {**row, "label": _label(row, path, line), "x_baseline": _positive(row, "x_baseline", path, line),
                     "ms": _positive(row, "ms", path, line)}
    return runs


def _positive(row: dict, column: str, path: Path, line: int) -> float:
    try:
        value = float(row[column])
    except (TypeError, ValueError):
        value = float("nan")
    if not value > 0.0:
        raise Unusable(f"{path}, line {line}: {column} must be a positive number, got {row[column]!r}")
    return value


def _label(row: dict, path: Path, line: int) -> str:
    if row["samples"] is None or not row["samples"].isdigit():
        raise Unusable(f"{path}, line {line}: samples must be a whole number, got {row['samples']!r}")
    return label({**row, "renormalize": row["renormalize"] == "True", "samples": int(row["samples"])})


def compare_runs(first: dict[tuple, dict], second: dict[tuple, dict]) -> tuple[list[tuple], list[tuple]]:
    """(scene, label, x in the first, x in the second, difference %) for every variant, and (scene, the baseline's
    ms in each) for every scene."""
    for mine, other, which in ((first, second, "first"), (second, first, "second")):
        if extra := sorted(set(mine) - set(other)):
            raise Unusable(f"the runs have different variants: only the {which} has {extra[0][0]}: "
                           f"{mine[extra[0]]['label']}")
    rows = []
    for key, a in first.items():
        x, y = a["x_baseline"], second[key]["x_baseline"]
        rows.append((a["scene"], a["label"], x, y, 100.0 * abs(x - y) / min(x, y)))
    base = [key for key, a in first.items() if all(a[k] == str(v) for k, v in BASELINE.items())]
    return rows, [(key[0], first[key]["ms"], second[key]["ms"]) for key in base]


def report(rows: list[tuple], baselines: list[tuple], within: float) -> str:
    inside = sum(d <= within for *_, d in rows)
    worst = max(rows, key=lambda r: r[4])
    lines = [f"x baseline within {within:g} %: {inside} of {len(rows)} rows; median difference "
             f"{statistics.median(r[4] for r in rows):.1f} %, largest {worst[4]:.1f} % ({worst[0]}, {worst[1]}: "
             f"{worst[2]:.3f} and {worst[3]:.3f})"]
    for scene, a, b in baselines:
        outside = sum(r[0] == scene and r[4] > within for r in rows)
        lines.append(f"  {scene}: baseline {a:.2f} and {b:.2f} ms ({100 * abs(a - b) / min(a, b):.0f} % apart), "
                     f"{outside} rows outside")
    return "\n".join(lines)


def markdown(rows: list[tuple]) -> str:
    head = ["| scene | variant | x baseline, first run | second run | difference % |",
            "| --- | --- | ---: | ---: | ---: |"]
    return "\n".join(head + [f"| {s} | {v} | {x:.2f} | {y:.2f} | {d:.1f} |" for s, v, x, y, d in rows]) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path)
    parser.add_argument("second", type=Path)
    parser.add_argument("--within", type=float, default=10.0, help="per cent (default 10)")
    parser.add_argument("--out", type=Path, help="a Markdown table of every row")
    args = parser.parse_args(argv)
    try:
        rows, baselines = compare_runs(read_run(args.first), read_run(args.second))
    except Unusable as error:
        print(f"agree: {error}", file=sys.stderr)
        return 2
    print(report(rows, baselines, args.within))
    if args.out:
        args.out.write_text(markdown(rows))
    return 0 if all(d <= args.within for *_, d in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
