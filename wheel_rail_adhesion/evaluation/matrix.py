"""The scenario matrix: a designed set of simulated roller-rig tests, split into two parts.

Each :class:`MatrixScenario` is a plain value (picklable, for worker processes and Dask)
that builds its :class:`~wheel_rail_adhesion.sim.simulator.SimulationConfig` on demand. The
axes:

- speed 80-300 km/h; surface dry, wet, dry->wet, wet->dry (supply change at 40 % of the
  test); braking (s > 0) and traction (s < 0, the motor drives the wheel);
- k_S/k_A of the true surfaces 1 or 0.4 (k_A of Polach's published sets, k_S = ratio * k_A;
  the estimator's default estimates both);
- the rig's effects alone and in pairs: thermal, cleaning, creepage offset (true rolling
  radius +-3 mm from the sheet), a late channel (wheel speed 15/50 ms, brake torque 40/100
  ms, vehicle speed 100 ms), speed dependence (wet friction falling with speed, on a speed
  ramp);
- the test: creepage sweep to 0.3, slip control below the peak (0.7 s_opt), wheel-slide
  protection (WSP) cycling past the peak (0.3 -> 2.5 s_opt, 2.5 s cycles), and slip
  control well below it (0.25 s_opt, :data:`LOW_SLIP_CONTROL`);
- sensor noise x1 and x3 (every channel's noise std; quantisation unchanged).

Not the full factorial (~10^5 runs): per part a factorial of surface x test x direction
with k_S/k_A, noise and speed rotated through it (each level of each axis appears against
each other axis), every effect alone, every pair of the five effect families, dry and
wet sweeps at every speed of the part, and the low slip control on every surface: 59 runs
per part.

The ``tune`` part runs on the bundled rig sheet at 80/140/200/260 km/h with seeds from
1000; the ``accept`` part on three other sheets (wheel radius, load and semi-axes varied)
at 100/160/230/300 km/h with seeds from 2000, so that defaults tuned on one are accepted
on the other. A scenario is ``clean`` when the rig has no effect the
estimator's model lacks and the noise is x1 (the sharpness targets apply there).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace
from itertools import combinations, product

from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.errors import UsageError
from wheel_rail_adhesion.evaluation.metrics import EXCITATION_FRACTION
from wheel_rail_adhesion.sim.profiles import CreepageProfile, SpeedProfile, SupplySchedule
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG, KMH, sweep_profile
from wheel_rail_adhesion.sim.sensors import SensorSuite
from wheel_rail_adhesion.sim.simulator import SimulationConfig, build_contact
from wheel_rail_adhesion.sim.true_contact import POLACH_DRY, POLACH_WET, SurfaceCondition
from wheel_rail_adhesion.sim.true_effects import (
    RigCleaning,
    RigCreepageOffset,
    RigEffects,
    RigSensorDelay,
    RigSpeedDependence,
    RigThermal,
)

PARTS = ("tune", "accept")
SURFACES = ("dry", "wet", "dry_to_wet", "wet_to_dry")
TESTS = ("sweep", "slip_control", "wsp_cycling")
"""The tests the design rotates through (with surface and direction)."""
LOW_SLIP_CONTROL = "slip_control_low"
"""Slip control well below the peak, at :data:`LOW_SLIP_SHARE` of s_opt: where service
braking and a WSP controller mostly hold the wheel, and where the creepage shows the least
of the peak (a run per surface and part, appended to the design)."""
ALL_TESTS = (*TESTS, LOW_SLIP_CONTROL)
LOW_SLIP_SHARE = 0.25
"""Share of the smaller true s_opt the low slip control holds [-]."""
DIRECTIONS = ("braking", "traction")
SLIP_AREA_RATIOS = (1.0, 0.4)
NOISE_FACTORS = (1.0, 3.0)

RIGS: dict[str, RigParameters] = {
    "bundled": BUNDLED_RIG,
    "light": replace(
        BUNDLED_RIG,
        wheel_radius=0.43,
        wheel_inertia=190.0,
        normal_load=50000.0,
        contact_semi_axis_a=0.0060,
        contact_semi_axis_b=0.0050,
    ),
    "heavy": replace(
        BUNDLED_RIG,
        wheel_radius=0.50,
        wheel_inertia=260.0,
        normal_load=80000.0,
        contact_semi_axis_a=0.0070,
        contact_semi_axis_b=0.0060,
    ),
    "narrow": replace(BUNDLED_RIG, contact_semi_axis_a=0.0075, contact_semi_axis_b=0.0045),
}
"""Rig sheets: the bundled one (tune part) and three others (accept part); semi-axes of
the size Hertz gives for these loads (a, b ~ Q^(1/3))."""

PART_SPEEDS_KMH = {"tune": (80.0, 140.0, 200.0, 260.0), "accept": (100.0, 160.0, 230.0, 300.0)}
PART_RIGS = {"tune": ("bundled",), "accept": ("light", "heavy", "narrow")}
PART_SEED = {"tune": 1000, "accept": 2000}

RADIUS_ERROR = 0.003
"""Rolling-radius error of the creepage-offset scenarios [m] (a worn or mis-declared
wheel: +-3 mm)."""
DELAYS = {
    "delay_wheel_15ms": ("wheel_speed", 0.015),
    "delay_wheel_50ms": ("wheel_speed", 0.050),
    "delay_torque_40ms": ("brake_torque", 0.040),
    "delay_torque_100ms": ("brake_torque", 0.100),
    "delay_vehicle_100ms": ("vehicle_speed", 0.100),
}
"""Late-channel effects: channel and stamping delay [s]."""
EFFECT_VARIANTS = (
    "thermal",
    "cleaning",
    "radius_p3mm",
    "radius_m3mm",
    *DELAYS,
    "speed_dependence",
)
"""Every effect of a matrix scenario by name."""
DURATIONS = {"sweep": 30.0, "slip_control": 20.0, "wsp_cycling": 24.0, LOW_SLIP_CONTROL: 20.0}
"""Length of each test [s]."""
CHANGE_FRACTION = 0.4
"""The supply changes (dry<->wet) at this fraction of the test."""


@dataclass(frozen=True)
class MatrixScenario:
    """One run of the matrix; :meth:`config` builds the simulator's configuration."""

    name: str
    part: str
    speed_kmh: float
    surface: str
    test: str
    direction: str
    slip_area_ratio: float
    noise: float
    effects: tuple[str, ...]
    rig: str
    seed: int
    duration: float

    def __post_init__(self) -> None:
        checks = (
            (self.part, PARTS),
            (self.surface, SURFACES),
            (self.test, ALL_TESTS),
            (self.direction, DIRECTIONS),
            (self.rig, tuple(RIGS)),
        )
        for value, allowed in checks:
            if value not in allowed:
                raise UsageError(f"scenario {self.name}: {value!r} not one of {allowed}")
        unknown = [e for e in self.effects if e not in EFFECT_VARIANTS]
        if unknown:
            raise UsageError(f"scenario {self.name}: unknown effect(s) {unknown}")

    @property
    def excitation_fraction(self) -> float:
        """Share of the true s_opt the true |s| must pass for the run's scores to count
        [-]: half (the peak approached), or for the low slip control half its target."""
        if self.test == LOW_SLIP_CONTROL:
            return EXCITATION_FRACTION * LOW_SLIP_SHARE
        return EXCITATION_FRACTION

    @property
    def clean(self) -> bool:
        """No effect the estimator's model lacks, and noise x1."""
        return not self.effects and self.noise == 1.0

    @property
    def change_time(self) -> float | None:
        """Time of the surface change from the start of the test [s], None without one."""
        return CHANGE_FRACTION * self.duration if "_to_" in self.surface else None

    def config(self) -> SimulationConfig:
        """The simulator configuration of this run."""
        rig = RIGS[self.rig]
        clean = _with_ratio(POLACH_DRY, self.slip_area_ratio)
        contaminated = _with_ratio(POLACH_WET, self.slip_area_ratio)
        v = self.speed_kmh * KMH
        if "speed_dependence" in self.effects:  # a braking run slows down
            speed = SpeedProfile(((0.0, v), (0.1 * self.duration, v), (self.duration, 0.65 * v)))
        else:
            speed = SpeedProfile.constant(v)
        base = SimulationConfig(
            rig=rig,
            speed=speed,
            creepage=sweep_profile(),  # replaced below
            duration=self.duration,
            clean=clean,
            contaminated=contaminated,
            supply=self._supply(),
            effects=self._effects(rig),
            sensors=_noisy(SensorSuite(), self.noise),
            seed=self.seed,
        )
        return replace(base, creepage=self._creepage(base))

    def _supply(self) -> SupplySchedule:
        first, _, second = self.surface.partition("_to_")
        level = {"dry": 0.0, "wet": 1.0}
        if not second:
            return SupplySchedule(level[first])
        assert self.change_time is not None
        return SupplySchedule(level[first], ((self.change_time, level[second]),))

    def _effects(self, rig: RigParameters) -> RigEffects:
        effects = RigEffects()
        for name in self.effects:
            if name == "thermal":
                effects = replace(effects, thermal=RigThermal(enabled=True))
            elif name == "cleaning":
                effects = replace(effects, cleaning=RigCleaning(enabled=True))
            elif name.startswith("radius_"):
                sign = 1.0 if name == "radius_p3mm" else -1.0
                error = sign * RADIUS_ERROR / rig.wheel_radius
                offset = RigCreepageOffset(enabled=True, radius_error=error)
                effects = replace(effects, creepage_offset=offset)
            elif name in DELAYS:
                channel, delay = DELAYS[name]
                late = RigSensorDelay(enabled=True, channel=channel, delay=delay)
                effects = replace(effects, sensor_delay=late)
            elif name == "speed_dependence":
                effects = replace(effects, speed_dependence=RigSpeedDependence(enabled=True))
        return effects

    def _creepage(self, config: SimulationConfig) -> CreepageProfile:
        """The test's creepage target; slip control and WSP cycling are set relative to the
        true optimal creepages of the run's surfaces at the initial speed (the rig
        operator's choice): slip control at 0.7 of the smaller, WSP cycles from 0.3 of the
        smaller to 2.5 of the larger."""
        sign = -1.0 if self.direction == "traction" else 1.0
        if self.test == "sweep":
            profile = sweep_profile().scaled(self.duration / 30.0)
        else:
            contact = build_contact(config)
            v = config.speed.initial
            layers = {0.0 if s == "dry" else 1.0 for s in self.surface.split("_to_")}
            s_opt = [float(contact.limit(v, h, 0.0)[1]) for h in sorted(layers)]
            if self.test == "slip_control":
                profile = _slip_control(min(s_opt))
            elif self.test == LOW_SLIP_CONTROL:
                profile = _slip_control(min(s_opt), LOW_SLIP_SHARE)
            else:
                profile = _wsp_cycles(min(s_opt), max(s_opt), self.duration)
        knots = tuple((t, sign * s) for t, s in profile.knots)
        return CreepageProfile(knots, profile.start, min(profile.stop, self.duration - 0.5))


def _with_ratio(surface: SurfaceCondition, ratio: float) -> SurfaceCondition:
    return replace(surface, k_S=ratio * surface.k_A)


def _noisy(sensors: SensorSuite, factor: float) -> SensorSuite:
    if factor == 1.0:
        return sensors
    return SensorSuite(
        *(
            replace(spec, noise_std=factor * spec.noise_std)
            for spec in (sensors.wheel_speed, sensors.vehicle_speed, sensors.brake_torque)
        )
    )


def _slip_control(s_opt: float, share: float = 0.7) -> CreepageProfile:
    """Braking at ``share`` of s_opt (0.7 by default): engaged at 1.5 s, target reached at
    3 s."""
    return CreepageProfile(((1.5, 0.0), (3.0, share * s_opt)), start=1.5, stop=1e9)


def _wsp_cycles(s_low: float, s_high: float, duration: float) -> CreepageProfile:
    """WSP cycling: from 0.3 s_opt (lower) up to 2.5 s_opt (upper) in 1.2 s, held 0.3 s,
    released to 0.3 s_opt in 0.5 s, held 0.5 s; from 2 s to the end."""
    low, high = 0.3 * s_low, 2.5 * s_high
    knots: list[tuple[float, float]] = [(2.0, 0.0), (2.5, low)]
    t = 2.5
    while t + 2.5 <= duration - 0.5:
        knots += [(t + 1.2, high), (t + 1.5, high), (t + 2.0, low), (t + 2.5, low)]
        t += 2.5
    return CreepageProfile(tuple(knots), start=2.0, stop=t)


# -- the design ---------------------------------------------------------------------------

_SINGLES = (  # effect, surface, test, direction
    (("thermal",), "dry", "sweep", "braking"),
    (("thermal",), "dry", "sweep", "traction"),
    (("cleaning",), "wet", "sweep", "braking"),
    (("cleaning",), "wet", "wsp_cycling", "braking"),
    (("radius_p3mm",), "dry", "sweep", "braking"),
    (("radius_m3mm",), "wet", "slip_control", "braking"),
    (("radius_m3mm",), "dry", "sweep", "traction"),
    (("delay_wheel_15ms",), "dry", "sweep", "braking"),
    (("delay_wheel_50ms",), "wet", "wsp_cycling", "braking"),
    (("delay_torque_40ms",), "dry", "sweep", "braking"),
    (("delay_torque_100ms",), "wet", "sweep", "traction"),
    (("delay_vehicle_100ms",), "dry", "slip_control", "braking"),
    (("speed_dependence",), "wet", "sweep", "braking"),
)
_FAMILIES = ("thermal", "cleaning", "radius", "delay", "speed_dependence")


def _pair_variant(family: str, k: int) -> str:
    if family == "radius":
        return ("radius_p3mm", "radius_m3mm")[k % 2]
    if family == "delay":
        return ("delay_torque_40ms", "delay_wheel_15ms", "delay_vehicle_100ms")[k % 3]
    return family


def _design(part: str) -> Iterator[dict[str, object]]:
    """Settings of every run of ``part`` (without name, seed and rig)."""
    speeds = PART_SPEEDS_KMH[part]
    shift = 0 if part == "tune" else 1  # the two parts pair the rotated axes differently
    for i, (surface, test, direction) in enumerate(product(SURFACES, TESTS, DIRECTIONS)):
        a, b, c = SURFACES.index(surface), TESTS.index(test), DIRECTIONS.index(direction)
        yield {
            "surface": surface,
            "test": test,
            "direction": direction,
            "speed_kmh": speeds[(a + b + 2 * c + shift) % 4],
            "slip_area_ratio": SLIP_AREA_RATIOS[(a + b + c + shift) % 2],
            "noise": NOISE_FACTORS[1] if (i + shift) % 4 == 3 else NOISE_FACTORS[0],
            "effects": (),
        }
    for k, (effects, surface, test, direction) in enumerate(_SINGLES):
        yield {
            "surface": surface,
            "test": test,
            "direction": direction,
            "speed_kmh": speeds[(k + shift) % 4],
            "slip_area_ratio": SLIP_AREA_RATIOS[(k + shift) % 2],
            "noise": 1.0,
            "effects": effects,
        }
    for k, (f1, f2) in enumerate(combinations(_FAMILIES, 2)):
        pair = (_pair_variant(f1, k + shift), _pair_variant(f2, k + shift))
        wet = "cleaning" in pair or "speed_dependence" in pair
        yield {
            "surface": "wet" if wet else "dry",
            "test": ("sweep", "sweep", "wsp_cycling")[(k + shift) % 3],
            "direction": DIRECTIONS[(k + shift) % 2],
            "speed_kmh": speeds[(k + 2 + shift) % 4],
            "slip_area_ratio": SLIP_AREA_RATIOS[(k + 1 + shift) % 2],
            "noise": 1.0,
            "effects": pair,
        }
    for k, (surface, speed) in enumerate(product(("dry", "wet"), speeds)):
        yield {
            "surface": surface,
            "test": "sweep",
            "direction": "braking",
            "speed_kmh": speed,
            "slip_area_ratio": SLIP_AREA_RATIOS[(k + shift) % 2],
            "noise": 1.0,
            "effects": (),
        }
    for k, surface in enumerate(SURFACES):
        yield {
            "surface": surface,
            "test": LOW_SLIP_CONTROL,
            "direction": DIRECTIONS[(k + shift) % 2],
            "speed_kmh": speeds[(k + 1 + shift) % 4],
            "slip_area_ratio": SLIP_AREA_RATIOS[(k + shift) % 2],
            "noise": 1.0,
            "effects": (),
        }


def _name(index: int, part: str, settings: dict[str, object], rig: str) -> str:
    effects = settings["effects"]
    assert isinstance(effects, tuple)
    parts = [
        f"{part[0].upper()}{index:02d}",
        str(settings["surface"]),
        str(settings["direction"]),
        str(settings["test"]),
        f"{settings['speed_kmh']:.0f}kmh",
        f"kS{settings['slip_area_ratio']:g}",
        f"n{settings['noise']:g}",
        "+".join(effects) if effects else "no_effect",
    ]
    if rig != "bundled":
        parts.append(rig)
    return "-".join(parts)


def build_matrix(part: str) -> list[MatrixScenario]:
    """Every run of ``part`` ('tune' or 'accept'), in a fixed order."""
    if part not in PARTS:
        raise UsageError(f"unknown part {part!r}; one of {', '.join(PARTS)}")
    rigs = PART_RIGS[part]
    out = []
    for i, settings in enumerate(_design(part)):
        rig = rigs[i % len(rigs)]
        test = str(settings["test"])
        out.append(
            MatrixScenario(
                name=_name(i, part, settings, rig),
                part=part,
                rig=rig,
                seed=PART_SEED[part] + i,
                duration=DURATIONS[test],
                **settings,  # type: ignore[arg-type]
            )
        )
    return out


SMALL_SUBSET = (0, 6, 13, 14, 22, 24, 28, 33, 41)
"""Indices of the small subset within each part: dry and wet braking sweeps, a dry->wet
traction sweep, a dry->wet slip control, wet->dry WSP cycling, thermal, radius +3 mm,
torque 40 ms late, a pair of effects (cleaning and radius)."""


def select(
    part: str = "all", subset: str = "full", contains: str | None = None
) -> list[MatrixScenario]:
    """The runs of ``part`` ('tune', 'accept' or 'all') in ``subset`` ('small' or 'full')
    whose names contain ``contains`` (case-sensitive substring; None: all)."""
    if subset not in ("small", "full"):
        raise UsageError(f"unknown subset {subset!r}; one of small, full")
    parts = PARTS if part == "all" else (part,)
    runs: list[MatrixScenario] = []
    for p in parts:
        matrix = build_matrix(p)
        runs += [matrix[i] for i in SMALL_SUBSET] if subset == "small" else matrix
    return [r for r in runs if contains is None or contains in r.name]
