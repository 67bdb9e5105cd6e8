"""A round scored as tasks on worker processes (each start's fit and each fold a task) is
the serial score of every candidate, number for number and in the order added."""

from __future__ import annotations

from conftest import recording_samples, rig_of

from wheel_rail_adhesion.analysis.fit import measure
from wheel_rail_adhesion.analysis.scoring import Candidate, ScoredRound, score_candidate
from wheel_rail_adhesion.analysis.workers import start_workers
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.estimator import EstimatorConfig, make_contact
from wheel_rail_adhesion.physics.effects import EFFECTS

NAME = "rig_dry_to_wet_160kmh"


def test_a_round_on_workers_scores_as_each_candidate_alone() -> None:
    rig = rig_of(NAME)
    series = measure(recording_samples(NAME), rig)
    curve = CreepCurve("polach_exponential", make_contact(rig, EstimatorConfig()))
    names = ["none", "thermal", "cleaning"]  # one start; four starts each
    pool = start_workers(2)
    try:
        scored = ScoredRound(curve, pool)
        for name in names:
            scored.add(Candidate(name, EFFECTS.get(name), series))
        on_workers = scored.scores()
    finally:
        pool.shutdown()
    alone = [score_candidate(curve, series, EFFECTS.get(name), name) for name in names]
    assert [s.effect for s in on_workers] == names
    for ours, theirs in zip(on_workers, alone, strict=True):
        assert (ours.cv_rmse, ours.rmse, ours.bic) == (theirs.cv_rmse, theirs.rmse, theirs.bic)
        assert ours.parameters == theirs.parameters
        assert ours.effects == theirs.effects
