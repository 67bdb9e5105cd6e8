"""The gates of an effect: the held-out error, the BIC and the plausibility of its values."""

from __future__ import annotations

from wheel_rail_adhesion.analysis.fit import CandidateScore
from wheel_rail_adhesion.analysis.gates import LIMIT_MARGIN, at_plausibility_limit, earns
from wheel_rail_adhesion.physics.effects import EFFECTS


def _scored(effect: str, parameters: dict[str, float]) -> CandidateScore:
    return CandidateScore(effect, 0.001, 0.001, -1e4, parameters)


def test_an_effect_needing_a_value_at_its_plausibility_limit_does_not_earn() -> None:
    current = CandidateScore("none", 0.01, 0.01, -9e3, {})
    inside = _scored("speed_dependence", {"friction_speed_coefficient": 0.05})
    bound = EFFECTS["speed_dependence"].parameters[0].upper
    edge = _scored("speed_dependence", {"friction_speed_coefficient": bound * (1 - 1e-4)})
    assert earns(inside, current) and not at_plausibility_limit(inside)
    assert at_plausibility_limit(edge) and not earns(edge, current)
    # a zero bound is a natural value (heating from no power on), no limit
    thermal = {"thermal_sensitivity": 2e-6, "thermal_time_constant": 2.0}
    assert not at_plausibility_limit(_scored("thermal", thermal | {"thermal_onset_power": 0.0}))
    # decades are measured on a log scale: 7e4 J in 1e2 ... 1e8 J lies mid-range
    cleaning = {"cleaning_gain": 1.0, "cleaning_energy": 7e4, "recontamination_time": 1.5}
    assert not at_plausibility_limit(_scored("cleaning", cleaning))
    top = 1e8 * (1e6 ** -(LIMIT_MARGIN / 2))  # within the margin of the top, on the log scale
    assert at_plausibility_limit(_scored("cleaning", cleaning | {"cleaning_energy": top}))
