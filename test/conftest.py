"""Shared fixtures: the bundled recordings and estimator runs over them (cached per session)."""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import cache
from pathlib import Path

import pytest

from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator, EstimatorConfig, Output
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.samples import Sample
from wheel_rail_adhesion.physics.contact import ContactPatch

BAGS = Path(__file__).resolve().parent.parent / "bags"
RECORDINGS = ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")
CONTACT = ContactPatch(0.0065, 0.0055, 63765.0)
"""The bundled rig's contact patch: semi-axes a, b [m] and wheel load Q [N] (half a 13 t axle)."""
ESTIMATE = AdhesionEstimate(
    stamp=1765500110.123456789,
    axle="wheelset_1",
    vehicle_speed=33.3,
    creepage=0.0123,
    adhesion=0.31,
    adhesion_limit=0.3812423281140841,
    adhesion_limit_std=0.009968497061739665,
    optimal_creepage=0.007671224919859823,
    optimal_creepage_std=0.00023603599476051872,
    friction_law="polach_exponential",
    law_probability=1.0,
    status="ok",
)
"""One estimate as the estimator makes it (full-precision floats), for the encoders' tests."""


def wait_for(condition: Callable[[], bool], timeout: float, what: str) -> None:
    """Poll ``condition`` until it holds; AssertionError after ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.02)


@cache
def recording_samples(name: str) -> tuple[Sample, ...]:
    """All samples of a bundled recording in header-stamp order."""
    return tuple(open_recording(BAGS / name).samples())


@cache
def rig_of(name: str) -> RigParameters:
    return RigParameters.from_file(BAGS / name / "rig.yaml")


def run_estimator(
    name: str, samples: tuple[Sample, ...] | list[Sample], law: str = "polach_exponential"
) -> tuple[list[Output], AdhesionEstimator]:
    """Feed ``samples`` through a fresh estimator for recording ``name``'s rig."""
    estimator = AdhesionEstimator(rig_of(name), EstimatorConfig(friction_law=law))
    out: list[Output] = []
    for sample in samples:
        out.extend(estimator.add(sample))
    out.extend(estimator.flush())
    return out, estimator


@cache
def clean_run(name: str, law: str) -> tuple[Output, ...]:
    return tuple(run_estimator(name, recording_samples(name), law)[0])


@pytest.fixture(scope="session")
def bags() -> Path:
    return BAGS
