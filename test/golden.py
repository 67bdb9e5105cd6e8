"""Golden copies of the replay's ``estimates.csv`` on the bundled recordings.

The estimator's output on the three bundled recordings, with the default law and with
``auto``, is pinned by ``test/test_golden.py``: the same rows and text fields, the same
stamps, every other number within :data:`TOLERANCE` of the pinned copy. A refactor or a
faster code path may move the last bits (a different order of the same floating-point
operations); anything that changes what the estimator computes shows far above that. A
change that is meant to alter the estimates regenerates the copies with::

    .venv/bin/python test/golden.py --update

and states the accuracy before and after in its commit; any other change must leave them.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import math
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BAGS = REPO / "bags"
PINS = Path(__file__).resolve().parent / "golden"
TOLERANCE = 1e-9
"""Largest absolute difference of a number from its pinned copy [the column's unit]."""
EXACT_COLUMNS = frozenset({"t"})
"""Numeric columns that must equal their pinned copy exactly (stamps [s]: the data's own)."""
RUNS: tuple[tuple[str, str | None], ...] = tuple(
    (name, law)
    for name in ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")
    for law in (None, "auto")
)


def run_key(name: str, law: str | None) -> str:
    """The pin's key: recording name and law (``default`` for the file's own)."""
    return f"{name}:{law or 'default'}"


def pin_path(name: str, law: str | None) -> Path:
    """The pinned copy of one run's estimates.csv (gzip)."""
    return PINS / f"{name}.{law or 'default'}.csv.gz"


def estimates_text(name: str, law: str | None) -> str:
    """``estimates.csv`` of a replay of bundled recording ``name`` with ``law``."""
    from wheel_rail_adhesion.replay.run import replay

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        replay(BAGS / name, params=None, law=law, out_dir=out, progress=False)
        return (out / "estimates.csv").read_text()


def pinned_text(name: str, law: str | None) -> str:
    """The pinned copy's text."""
    return gzip.decompress(pin_path(name, law).read_bytes()).decode()


def differences(text: str, pinned: str, *, limit: int = 5) -> list[str]:
    """Where ``text`` departs from ``pinned`` (two estimates.csv): the header, the row
    count, a text field or an exact column that differs, a number off by more than
    :data:`TOLERANCE`; at most ``limit`` findings, empty when the two agree."""
    rows, pins = list(csv.reader(text.splitlines())), list(csv.reader(pinned.splitlines()))
    if not rows or not pins or rows[0] != pins[0]:
        return [f"header {rows[:1]} != pinned {pins[:1]}"]
    if len(rows) != len(pins):
        return [f"{len(rows) - 1} rows, pinned {len(pins) - 1}"]
    header = rows[0]
    found = []
    for number, (row, pin) in enumerate(zip(rows[1:], pins[1:], strict=True), start=1):
        for column, value, expected in zip(header, row, pin, strict=True):
            if not _agrees(column, value, expected):
                found.append(f"row {number} {column}: {value} (pinned {expected})")
                if len(found) >= limit:
                    return found
    return found


def _agrees(column: str, value: str, expected: str) -> bool:
    if value == expected:
        return True
    try:
        x, y = float(value), float(expected)
    except ValueError:
        return False  # a text field that differs
    if column in EXACT_COLUMNS:
        return False
    return (math.isnan(x) and math.isnan(y)) or abs(x - y) <= TOLERANCE


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--update", action="store_true", help="rewrite the pinned copies")
    args = parser.parse_args(argv)
    changed = []
    for name, law in RUNS:
        text = estimates_text(name, law)
        if args.update:
            pin_path(name, law).write_bytes(gzip.compress(text.encode(), mtime=0))
        elif differences(text, pinned_text(name, law)):
            changed.append(run_key(name, law))
    if args.update:
        print(f"wrote {PINS}")
        return 0
    print("golden: unchanged" if not changed else f"golden: changed {changed}")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
