"""Golden hashes of the replay's ``estimates.csv`` on the bundled recordings.

The estimator's output on the three bundled recordings, with the default law and with
``auto``, is pinned byte for byte by ``test/test_golden.py``. A change that is meant to alter
the estimates regenerates the pins with::

    .venv/bin/python test/golden.py --update

and states the accuracy before and after in its commit; any other change must leave them.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BAGS = REPO / "bags"
PINS = Path(__file__).resolve().parent / "golden" / "estimates_sha256.json"
RUNS: tuple[tuple[str, str | None], ...] = tuple(
    (name, law)
    for name in ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")
    for law in (None, "auto")
)


def run_key(name: str, law: str | None) -> str:
    """The pin's key: recording name and law (``default`` for the file's own)."""
    return f"{name}:{law or 'default'}"


def estimates_digest(name: str, law: str | None) -> str:
    """SHA-256 of ``estimates.csv`` from a replay of bundled recording ``name``."""
    from wheel_rail_adhesion.replay.run import replay

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        replay(BAGS / name, params=None, law=law, out_dir=out, progress=False)
        return hashlib.sha256((out / "estimates.csv").read_bytes()).hexdigest()


def load_pins() -> dict[str, str]:
    """The pinned digests, keyed by :func:`run_key`."""
    return dict(json.loads(PINS.read_text()))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--update", action="store_true", help="rewrite the pins")
    args = parser.parse_args(argv)
    digests = {run_key(n, law): estimates_digest(n, law) for n, law in RUNS}
    if args.update:
        PINS.write_text(json.dumps(digests, indent=2, sort_keys=True) + "\n")
        print(f"wrote {PINS}")
        return 0
    pins = load_pins()
    changed = sorted(k for k in digests if pins.get(k) != digests[k])
    print("golden: unchanged" if not changed else f"golden: changed {changed}")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
