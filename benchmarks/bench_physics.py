"""Benchmark of the physics core: Polach, FASTSIM and the estimator's limit, on one core.

Targets are regression guards at about half the speed this project's VM shows in its
slow minutes, so that its 10-30 % drift cannot cross them while a real slowdown of 2x
does: Polach's model >= TARGET_POLACH_RATE creepage evaluations per second (vectorised,
falling law); one FASTSIM evaluation on the default 40 x 40 grid, p50 <= TARGET_FASTSIM
(a falling law and Coulomb) and p95 <= TARGET_FASTSIM_P95; the adhesion limit as the
online estimator computes it (``LimitPropagator.propagate``: sigma points, the compiled
peak kernel, the unscented moments; Polach's exponential law, 4 parameters, 9 sigma
points, 48 creepages), p50 <= TARGET_LIMIT. Prints a table; exits 1 when a target is
missed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

import numpy as np
from machine import machine_line

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.limit_propagation import LimitPropagator
from wheel_rail_adhesion.physics.contact import hertz_contact
from wheel_rail_adhesion.physics.fastsim import FastSim
from wheel_rail_adhesion.physics.friction_laws import Coulomb, PolachExponential
from wheel_rail_adhesion.physics.polach import PolachModel

CONTACT = hertz_contact(wheel_radius=0.46, rail_radius=0.3, roller_radius=0.5, normal_load=63765.0)
DRY = PolachExponential(mu0=0.55, A=0.4, B=0.6)
SPEED = 55.0  # [m/s]
TARGET_POLACH_RATE = 2e7  # creepage evaluations per second (measured ~6e7)
TARGET_FASTSIM = 3e-3  # [s] per 40 x 40 evaluation, median (measured ~1.6 ms falling)
TARGET_FASTSIM_P95 = 4e-3  # [s] (measured ~1.85 ms falling)
TARGET_LIMIT = 60e-6  # [s] per propagated limit, median


def timings(call: Callable[[], object], repeats: int, warmup: int = 5) -> np.ndarray:
    """CPU seconds of this thread for each of ``repeats`` calls after ``warmup`` untimed
    ones: the time the code ran, not the time other processes on the machine held the
    CPU (wall clock on a shared 2-core VM is many times longer in a busy minute)."""
    for _ in range(warmup):
        call()
    out = np.empty(repeats)
    clock = time.thread_time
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
    """The estimator's adhesion limit of one uncertain Polach-exponential curve [s]: its
    prior mean and a covariance of 1e-2 per unbounded parameter (a spread the filter has
    shortly after braking starts)."""
    curve = CreepCurve("polach_exponential", CONTACT, slip_area_ratio=1.0)
    propagator = LimitPropagator(curve)
    mean, cov = curve.prior_mean(), np.eye(curve.dim) * 1e-2
    return timings(lambda: propagator.propagate(mean, cov, SPEED), 2000)


def curve_dim() -> int:
    return CreepCurve("polach_exponential", CONTACT, slip_area_ratio=1.0).dim


def main() -> int:
    rows: list[tuple[str, str, str, bool]] = []
    rate = polach_rate()
    rows.append(
        (
            "Polach, 1e5 creepages, exponential law",
            f"{rate:.3g} /s",
            f">= {TARGET_POLACH_RATE:.0e} /s",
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
                f"<= {TARGET_FASTSIM * 1e3:.0f} / {TARGET_FASTSIM_P95 * 1e3:.0f} ms",
                p50 <= TARGET_FASTSIM and p95 <= TARGET_FASTSIM_P95,
            )
        )
    t = limit_times()
    p50, p95 = np.percentile(t, [50, 95])
    rows.append(
        (
            f"estimator's limit, {2 * curve_dim() + 1} sigma points x 48",
            f"{p50 * 1e6:.0f} / {p95 * 1e6:.0f} us",
            f"p50 <= {TARGET_LIMIT * 1e6:.0f} us",
            p50 <= TARGET_LIMIT,
        )
    )
    print(machine_line(" (the figures: CPU time of this thread)"))
    print(f"{'benchmark':42s} {'measured (p50 / p95)':>22s}  {'target':18s} verdict")
    for name, measured, target, ok in rows:
        print(f"{name:42s} {measured:>22s}  {target:18s} {'ok' if ok else 'MISSED'}")
    return 0 if all(ok for *_, ok in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
