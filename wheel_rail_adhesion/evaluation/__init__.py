"""The scenario matrix: simulated rig tests through the default estimator, scored
(``wheel-rail-adhesion evaluate``).

Modules:
    matrix: the designed set of tests, in two parts.
    execute: one run in process (simulate, estimate, score).
    metrics: the scores of one run against the truth.
    tables: the outputs (matrix.csv, matrix.md, summary.md, matrix.png).
    campaign: the whole matrix run and written.
    twins: what a run's readings cannot tell, the error no estimator can avoid.

May import: numpy, scipy, matplotlib, tqdm; :mod:`~wheel_rail_adhesion.sim`,
:mod:`~wheel_rail_adhesion.estimation`, :mod:`~wheel_rail_adhesion.physics`,
:mod:`~wheel_rail_adhesion.config`,
:mod:`~wheel_rail_adhesion.tuning` (its runners), the top-level modules.
"""

__all__ = [
    "campaign",
    "execute",
    "matrix",
    "metrics",
    "tables",
    "twins",
]
