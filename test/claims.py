"""The README's figures and the bounds the tests hold them to: one table.

Every figure here is printed in README.md exactly as written below (test/test_claims.py
checks it), and every test that backs a figure takes its bound from here, never a literal
of its own. A change of estimator behaviour that moves a figure is a change of this table
and of the README together; a test bound looser than ``TOLERANCE_FACTOR`` times its claim
fails test/test_claims.py.

Errors are relative, |estimate - truth| / truth [-]; coverage is the share of estimates
whose +-2 sigma band holds the true limit [-]; "excited" is the split of bag/truth.py.
"""

from __future__ import annotations

from dataclasses import dataclass

TOLERANCE_FACTOR = 2.0
"""How much looser than its claim a test bound may be: an error may reach twice the figure
the README prints, a miss rate (1 - coverage) twice the printed one."""

COVERAGE_REQUIRED = 0.90
"""The least +-2 sigma coverage any recording must have, whatever the README prints
(issue 12 and 18's acceptance)."""

PERCENT_STEP = 0.01
"""Coverage is printed in whole percent: "100 %" stands for anything from 99.5 % up."""


def error_bound(claim: float) -> float:
    """The largest error [-] a test accepts for a claimed error ``claim`` [-]."""
    return TOLERANCE_FACTOR * claim


def coverage_bound(claim: float) -> float:
    """The least coverage [-] a test accepts for a claimed coverage ``claim`` [-]: the miss
    rate at most TOLERANCE_FACTOR times the printed one (at least its rounding half-step),
    and never below COVERAGE_REQUIRED."""
    miss = max(1.0 - claim, PERCENT_STEP / 2)
    return max(COVERAGE_REQUIRED, 1.0 - TOLERANCE_FACTOR * miss)


# --- Estimator: accuracy on the bundled recordings (test/estimation/test_estimator.py) ---


@dataclass(frozen=True)
class Accuracy:
    """One row of the README's accuracy table."""

    recording: str
    law: str
    median_error_excited: float
    """[-], printed in % with two decimals."""
    coverage_excited: float
    """[-], printed in whole %."""
    coverage_before: float
    """[-], printed in whole %."""


ACCURACY = (
    Accuracy("rig_dry_120kmh", "polach_exponential", 0.0029, 1.00, 1.00),
    Accuracy("rig_dry_120kmh", "auto", 0.0029, 1.00, 1.00),
    Accuracy("rig_wet_200kmh", "polach_exponential", 0.0020, 1.00, 1.00),
    Accuracy("rig_wet_200kmh", "auto", 0.0020, 1.00, 1.00),
    Accuracy("rig_dry_to_wet_160kmh", "polach_exponential", 0.0030, 0.99, 1.00),
    Accuracy("rig_dry_to_wet_160kmh", "auto", 0.0134, 0.99, 1.00),
)


def accuracy(recording: str, law: str) -> Accuracy:
    """The README's row for ``recording`` and ``law``."""
    return next(a for a in ACCURACY if (a.recording, a.law) == (recording, law))


@dataclass(frozen=True)
class FollowsSurfaceChange:
    """The dry-to-wet sentence: error [-] 1 s after the water comes on, and at most after."""

    law: str
    error_one_second_after: float
    """[-], printed in % with one decimal."""
    error_max_after: float
    """[-], printed in % with one decimal."""


DRY_TO_WET = (
    FollowsSurfaceChange("polach_exponential", 0.050, 0.050),
    FollowsSurfaceChange("auto", 0.034, 0.044),
)


def dry_to_wet(law: str) -> FollowsSurfaceChange:
    return next(c for c in DRY_TO_WET if c.law == law)


SURFACE_FLAG_DELAY = 0.04
"""[s] from the water coming on to the first surface_change flag (README: "flagged 0.04 s
after the water comes on")."""
SURFACE_FLAG_WINDOW = 1.0
"""[s] after the water in which the filter re-learns the curve; flags in it belong to the
one change of surface."""
SURFACE_FLAGS_IN_WINDOW_MAX = 1
"""Flags inside SURFACE_FLAG_WINDOW: the change itself (the change detector holds off for
1 s after a change)."""
FALSE_SURFACE_FLAGS_MAX = 0
"""Flags before the water or after SURFACE_FLAG_WINDOW (README: "the recording raises no
other flag"; the detector ignores outliers below |s| = 1e-3)."""

SPIKE_DEVIATION = 0.01
"""[-] largest move of a published limit by sixty +-20 rad/s wheel-speed spikes (README:
"by less than 1 %"); the test holds the claim itself."""
SPIKES = 60
SPIKE_SIZE = 20.0
"""[rad/s]"""


# --- Tuning: held out in turn (test/tuning/test_tune.py) ----------------------------------


@dataclass(frozen=True)
class HeldOutScore:
    """The score [nats per measurement] before and after tuning on the other two."""

    recording: str
    label: str
    """How the README names the recording."""
    before: float
    after: float


TUNE_HELD_OUT = (
    HeldOutScore("rig_dry_120kmh", "dry", -4.14, -4.37),
    HeldOutScore("rig_wet_200kmh", "wet", -4.43, -4.72),
)
TUNE_HELD_OUT_WORSE = HeldOutScore("rig_dry_to_wet_160kmh", "dry to wet", -4.10, -0.96)
"""Held out, the dry-to-wet recording scores worse after tuning on the two stationary ones
(README: "-4.10 -> -0.96", its limit error 0.30 % -> 13.1 %): a strict xfail in
test/tuning/test_tune.py until the tuner keeps the surface-change following."""
TUNE_SCORE_STEP = 0.005
"""The scores are printed with two decimals."""


def held_out(recording: str) -> HeldOutScore:
    return next(h for h in TUNE_HELD_OUT if h.recording == recording)


def tune_gain_bound(claim: HeldOutScore) -> float:
    """The least lowering of the held-out score a test accepts: half the claimed one."""
    return (claim.before - claim.after) / TOLERANCE_FACTOR


# --- Outputs: the serialiser (benchmarks/bench_messages.py) -------------------------------

SERIALISER_US = 33.0
"""[us] building and serialising both messages of an estimate with the rosbags typestore
(README: "~33 us"), measured on a quiet VM; the benchmark judges the ratio below."""
SERIALISER_RCLPY_US = 46.0
"""[us] the same two messages with rclpy messages (README: "~46 us")."""


# --- Estimator: limits on simulated rigs (benchmarks/bench_limits.py) ---------------------


@dataclass(frozen=True)
class ScenarioFigure:
    """A README figure of the estimator on a simulated scenario (``simulate --list``), as
    a range [low, high] of relative errors [-]; a figure outside [low / 2, 2 high] is
    either a regression or an outdated README."""

    scenarios: tuple[str, ...]
    slip_area_ratio: float
    """The estimator key (<= 0: k_S estimated separately)."""
    figure: str
    """``median_error_excited`` (bag/truth.py) or ``max_error_after_change`` (the largest
    error in the last half of the recording, after its change of surface)."""
    low: float
    high: float

    def bounds(self) -> tuple[float, float]:
        return self.low / TOLERANCE_FACTOR, self.high * TOLERANCE_FACTOR


POLACH_SETS = ScenarioFigure(
    ("sweep_dry_120", "sweep_wet_200", "sweep_no_effect"),
    1.0,
    "median_error_excited",
    0.0004,
    0.0032,
)
"""README: with k_S tied to k_A the filter "is within 0.04–0.32 %" on Polach's published sets."""
POLACH_SETS_K_S_FREE = ScenarioFigure(
    ("sweep_wet_200", "sweep_no_effect"), 0.0, "median_error_excited", 0.0004, 0.0005
)
"""README: the default, k_S estimated too, "brings the wet sweeps to 0.04–0.05 %"."""
SLIP_CONTROL = ScenarioFigure(
    ("slip_control_dry_to_wet_160",), 1.0, "max_error_after_change", 0.22, 0.22
)
"""README: under slip control after a surface change "its error can reach 22 %"."""
SCENARIO_FIGURES = (POLACH_SETS, POLACH_SETS_K_S_FREE, SLIP_CONTROL)
