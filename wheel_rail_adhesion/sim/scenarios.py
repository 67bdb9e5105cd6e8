"""Named roller-rig test scenarios for the simulator, and overrides of their settings.

Every scenario uses the bundled rig sheet (R = 0.46 m, J = 220 kg m^2, Q = 63765 N per
contact, n = 2, a = 6.5 mm, b = 5.5 mm, axle ``wheelset_1``) and Polach's published dry and
wet parameter sets (:mod:`wheel_rail_adhesion.sim.true_contact`). Two kinds of test:

- creepage sweep: roller at constant speed, the brake controller ramps the creepage from
  free rolling up to 0.3, holds it, ramps it down and releases (30 s);
- slip-controlled braking at a target creepage (20 s), here with a dry-to-wet change;
- traction (``sweep_traction_dry_120``, ``anti_slip_cycling_wet_160``): the creepage
  target is negative, the controller's negative torque drives the wheel faster than the
  roller (s < 0, mu < 0, docs/bag-format.md's signs) and it spins past the peak.

The ``sweep_with_*`` scenarios each switch on one effect of
:mod:`wheel_rail_adhesion.sim.true_effects` at its default (physically sized) strength; the
recording they produce does not declare it (rig.yaml holds the rig sheet only).
``sweep_no_effect`` is the control case of ``sweep_with_cleaning``: the same wet sweep
at 120 km/h without the layer dynamics.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.errors import ConfigurationError
from wheel_rail_adhesion.sim.profiles import CreepageProfile, SpeedProfile, SupplySchedule
from wheel_rail_adhesion.sim.simulator import RollerDrive, SimulationConfig
from wheel_rail_adhesion.sim.true_contact import POLACH_DRY, POLACH_WET
from wheel_rail_adhesion.sim.true_effects import (
    RigCleaning,
    RigCreepageOffset,
    RigEffects,
    RigSensorDelay,
    RigSpeedDependence,
    RigThermal,
)

KMH = 1.0 / 3.6
"""1 km/h in m/s."""

BUNDLED_RIG = RigParameters(
    wheel_radius=0.46,
    wheel_inertia=220.0,
    normal_load=63765.0,
    contacts_per_axle=2,
    contact_semi_axis_a=0.0065,
    contact_semi_axis_b=0.0055,
    axles=("wheelset_1",),
)
"""The rig sheet of the bundled recordings (bags/*/rig.yaml)."""


@dataclass(frozen=True)
class Scenario:
    """A named test: what it rehearses (``description``) and its configuration."""

    name: str
    description: str
    config: SimulationConfig


def sweep_profile(peak: float = 0.3) -> CreepageProfile:
    """Creepage sweep of a 30 s test: free rolling to 2 s, up to ``peak`` at 15 s (slowly
    through the adhesion peak, faster beyond), hold to 18 s, down to 0.002 at 27 s,
    released at 27.5 s."""
    knots = (
        (2.0, 0.0),
        (5.0, 0.005),
        (8.0, 0.02),
        (11.0, 0.08),
        (15.0, peak),
        (18.0, peak),
        (22.0, 0.05),
        (25.0, 0.01),
        (27.0, 0.002),
    )
    return CreepageProfile(knots, start=2.0, stop=27.5)


def _sweep(
    speed_kmh: float,
    supply: SupplySchedule,
    effects: RigEffects,
    seed: int,
) -> SimulationConfig:
    return SimulationConfig(
        rig=BUNDLED_RIG,
        speed=SpeedProfile.constant(speed_kmh * KMH),
        creepage=sweep_profile(),
        duration=30.0,
        clean=POLACH_DRY,
        contaminated=POLACH_WET,
        supply=supply,
        effects=effects,
        seed=seed,
    )


def _slip_control_dry_to_wet() -> SimulationConfig:
    return SimulationConfig(
        rig=BUNDLED_RIG,
        speed=SpeedProfile.constant(160.0 * KMH),
        creepage=CreepageProfile(((1.5, 0.0), (3.0, 0.008)), start=1.5, stop=19.0),
        duration=20.0,
        supply=SupplySchedule(0.0, ((9.0, 1.0),)),
        seed=103,
    )


def _traction_sweep_dry() -> SimulationConfig:
    """The dry sweep with the creepage target negated: the motor drives the wheel."""
    sweep = sweep_profile()
    motoring = CreepageProfile(tuple((t, -s) for t, s in sweep.knots), sweep.start, sweep.stop)
    return replace(_sweep(120.0, SupplySchedule.dry(), RigEffects(), 110), creepage=motoring)


def _anti_slip_cycling_wet() -> SimulationConfig:
    """Anti-slip cycling on a wet rail at 160 km/h: the creepage target swings from -0.01
    to -0.1 (twice the wet s_opt of ~0.04 there: the wheel spins past the peak) and back,
    in 2.5 s cycles from 2 s to 19.5 s."""
    knots: list[tuple[float, float]] = [(2.0, 0.0), (2.5, -0.01)]
    for k in range(7):
        t = 2.5 + 2.5 * k
        knots += [(t + 1.2, -0.1), (t + 1.5, -0.1), (t + 2.0, -0.01), (t + 2.5, -0.01)]
    return SimulationConfig(
        rig=BUNDLED_RIG,
        speed=SpeedProfile.constant(160.0 * KMH),
        creepage=CreepageProfile(tuple(knots), start=2.0, stop=20.0),
        duration=21.0,
        supply=SupplySchedule.wet(),
        seed=111,
    )


def _speed_ramp_wet() -> SimulationConfig:
    sweeps: list[tuple[float, float]] = []
    for start in (3.0, 11.5, 20.0):  # three creepage sweeps 0 -> 0.08 -> 0 of 8 s each
        sweeps += [
            (start, 0.0),
            (start + 2.0, 0.01),
            (start + 4.0, 0.08),
            (start + 6.0, 0.01),
            (start + 8.0, 0.0),
        ]
    return SimulationConfig(
        rig=BUNDLED_RIG,
        speed=SpeedProfile(((0.0, 100.0 * KMH), (2.0, 100.0 * KMH), (28.0, 250.0 * KMH))),
        creepage=CreepageProfile(tuple(sweeps), start=3.0, stop=28.5),
        duration=30.0,
        supply=SupplySchedule.wet(),
        effects=RigEffects(speed_dependence=RigSpeedDependence(enabled=True)),
        roller=RollerDrive(),
        seed=108,
    )


def _build() -> dict[str, Scenario]:
    dry, wet = SupplySchedule.dry(), SupplySchedule.wet()
    none = RigEffects()
    items = [
        Scenario(
            "sweep_dry_120",
            "creepage sweep to 0.3, dry rail, 120 km/h, no effect",
            _sweep(120.0, dry, none, 101),
        ),
        Scenario(
            "sweep_wet_200",
            "creepage sweep to 0.3, wet rail, 200 km/h, no effect",
            _sweep(200.0, wet, none, 102),
        ),
        Scenario(
            "slip_control_dry_to_wet_160",
            "slip-controlled braking at creepage 0.008, 160 km/h, rail wetted at 9 s",
            _slip_control_dry_to_wet(),
        ),
        Scenario(
            "sweep_with_cleaning",
            "wet sweep at 120 km/h; the dissipated energy removes the water layer, "
            "adhesion recovers after the valley (cleaning)",
            _sweep(120.0, wet, RigEffects(cleaning=RigCleaning(enabled=True)), 104),
        ),
        Scenario(
            "sweep_with_thermal",
            "dry sweep at 120 km/h; frictional heating lowers friction (thermal)",
            _sweep(120.0, dry, RigEffects(thermal=RigThermal(enabled=True)), 105),
        ),
        Scenario(
            "sweep_with_creepage_offset",
            "dry sweep at 120 km/h; true rolling radius 0.5 % above the declared one",
            _sweep(120.0, dry, RigEffects(creepage_offset=RigCreepageOffset(enabled=True)), 106),
        ),
        Scenario(
            "sweep_with_sensor_delay",
            "dry sweep at 120 km/h; wheel speed stamped 15 ms late",
            _sweep(120.0, dry, RigEffects(sensor_delay=RigSensorDelay(enabled=True)), 107),
        ),
        Scenario(
            "speed_ramp_wet",
            "wet rail, roller 100 -> 250 km/h, three creepage sweeps to 0.08; wet "
            "friction falls with speed (speed_dependence)",
            _speed_ramp_wet(),
        ),
        Scenario(
            "sweep_traction_dry_120",
            "motoring sweep (traction, s < 0) to -0.3, dry rail, 120 km/h: a negative "
            "brake torque drives the wheel, which spins past the adhesion peak",
            _traction_sweep_dry(),
        ),
        Scenario(
            "anti_slip_cycling_wet_160",
            "traction on a wet rail at 160 km/h, anti-slip cycling: creepage -0.01 to "
            "-0.1 (past the peak) and back every 2.5 s",
            _anti_slip_cycling_wet(),
        ),
        Scenario(
            "sweep_no_effect",
            "wet sweep at 120 km/h without effects (control case of sweep_with_cleaning)",
            _sweep(120.0, wet, none, 109),
        ),
    ]
    return {s.name: s for s in items}


SCENARIOS: dict[str, Scenario] = _build()
"""The named scenarios."""


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``; ValueError listing the known names otherwise."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ConfigurationError(
            f"unknown scenario {name!r}; known scenarios: {', '.join(SCENARIOS)}"
        ) from None


def apply_overrides(
    config: SimulationConfig,
    overrides: Mapping[str, Any] | None,
) -> SimulationConfig:
    """``config`` with settings replaced by dotted path, e.g. ``{"duration": 6.0,
    "effects.thermal.enabled": True, "clean.parameters.mu0": 0.5}``.

    ``duration`` [s] scales every time profile with it (a shorter rehearsal of the same
    test); other paths replace one field (lists become tuples where the field holds a
    tuple). Unknown paths raise ValueError naming the valid fields.
    """
    if not overrides:
        return config
    rest = dict(overrides)
    if "duration" in rest:
        config = config.scaled(float(rest.pop("duration")))
    for path, value in rest.items():
        config = _replace_path(config, path.split("."), value, path)
    return config


def _replace_path(obj: Any, parts: list[str], value: Any, path: str) -> Any:
    head, tail = parts[0], parts[1:]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        names = [f.name for f in dataclasses.fields(obj)]
        if head not in names:
            raise ConfigurationError(
                f"override {path!r}: {type(obj).__name__} has no field {head!r}; "
                f"fields: {', '.join(names)}"
            )
        current = getattr(obj, head)
        new = _replace_path(current, tail, value, path) if tail else _coerce(current, value)
        return replace(obj, **{head: new})
    if isinstance(obj, Mapping):
        current = obj.get(head)
        new = _replace_path(current, tail, value, path) if tail else _coerce(current, value)
        return {**obj, head: new}
    raise ConfigurationError(
        f"override {path!r}: cannot descend into {type(obj).__name__} at {head!r}"
    )


def _coerce(current: Any, value: Any) -> Any:
    """``value`` shaped like ``current``: nested lists to tuples, ints to floats."""
    if isinstance(current, tuple) and isinstance(value, list | tuple):
        return tuple(tuple(v) if isinstance(v, list) else v for v in value)
    if isinstance(current, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value
