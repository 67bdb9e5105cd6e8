"""Benchmark of the physics core: Polach, FASTSIM and the adhesion limit, on one core.

Targets: Polach's model >= 1e6 creepage evaluations per second (vectorised, falling law);
one FASTSIM evaluation on the default 40 x 40 grid <= 2 ms (median and p95, a falling law
and Coulomb); the adhesion limit of 15 parameter sets (the estimator's sigma points)
<= 100 us median. Prints a table; exits 1 when a target is missed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

import numpy as np

from wheel_rail_adhesion.physics.contact import hertz_contact
from wheel_rail_adhesion.physics.fastsim import FastSim
from wheel_rail_adhesion.physics.friction_laws import Coulomb, PolachExponential
from wheel_rail_adhesion.physics.peak import adhesion_limit
from wheel_rail_adhesion.physics.polach import PolachModel

CONTACT = hertz_contact(wheel_radius=0.46, rail_radius=0.3, roller_radius=0.5, normal_load=63765.0)
DRY = PolachExponential(mu0=0.55, A=0.4, B=0.6)
SPEED = 55.0  # [m/s]
TARGET_POLACH_RATE = 1e6  # creepage evaluations per second
TARGET_FASTSIM = 2e-3  # [s] per 40 x 40 evaluation, median and p95
TARGET_LIMIT = 100e-6  # [s] per adhesion limit of 15 sets, median


def timings(call: Callable[[], object], repeats: int, warmup: int = 5) -> np.ndarray:
    """Wall-clock seconds of ``repeats`` calls after ``warmup`` untimed ones."""
    for _ in range(warmup):
        call()
    out = np.empty(repeats)
    clock = time.perf_counter
    for i in range(repeats):
        t0 = clock()
        call()
        out[i] = clock() - t0
    return out


def polach_rate() -> float:
    """Creepage evaluations per second of Polach's model on 1e5 creepages at once."""
    model = PolachModel(CONTACT, 1.0, 0.4)
    s = np.geomspace(1e-5, 0.5, 100_000)
    t = timings(lambda: model.adhesion(s, SPEED, DRY), repeats=50)
    return s.size / float(np.median(t))


def limit_times() -> np.ndarray:
    """Adhesion limit of 15 random falling-law parameter sets in Polach's model [s]."""
    rng = np.random.default_rng(1)
    sets = np.stack(
        [rng.uniform(0.2, 0.5, 15), rng.uniform(0.3, 0.5, 15), rng.uniform(0.1, 0.7, 15)], axis=-1
    )
    law = PolachExponential.from_vector(sets[:, None, :])
    model = PolachModel(CONTACT, 0.3, 0.1)
    return timings(lambda: adhesion_limit(lambda s: model.adhesion(s, SPEED, law)), 2000)


def main() -> int:
    rows: list[tuple[str, str, str, bool]] = []
    rate = polach_rate()
    rows.append(
        (
            "Polach, 1e5 creepages, exponential law",
            f"{rate:.3g} /s",
            ">= 1e6 /s",
            rate >= TARGET_POLACH_RATE,
        )
    )
    fastsim = FastSim(CONTACT)
    for label, law in (("falling (Polach dry)", DRY), ("Coulomb", Coulomb(c=0.3))):
        t = timings(lambda law=law: fastsim.adhesion(0.01, SPEED, law), repeats=300)
        p50, p95 = np.percentile(t, [50, 95])
        rows.append(
            (
                f"FASTSIM 40x40, {label}",
                f"{p50 * 1e3:.3f} / {p95 * 1e3:.3f} ms",
                "p50, p95 <= 2 ms",
                p95 <= TARGET_FASTSIM,
            )
        )
    t = limit_times()
    p50, p95 = np.percentile(t, [50, 95])
    rows.append(
        (
            "adhesion limit, 15 sets, 64 points",
            f"{p50 * 1e6:.0f} / {p95 * 1e6:.0f} us",
            "p50 <= 100 us",
            p50 <= TARGET_LIMIT,
        )
    )
    print(f"{'benchmark':42s} {'measured (p50 / p95)':>22s}  {'target':18s} verdict")
    for name, measured, target, ok in rows:
        print(f"{name:42s} {measured:>22s}  {target:18s} {'ok' if ok else 'MISSED'}")
    return 0 if all(ok for *_, ok in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
