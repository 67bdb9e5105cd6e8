"""Truth-free tuning of the filter's noise levels against recordings
(``wheel-rail-adhesion tune``), locally or on Dask.

Modules:
    score: the score of one run (innovation log-likelihood) and one evaluation.
    search: the search space and the deterministic batch optimiser.
    runners: tasks, the evaluation cache, the local and Dask runners.
    report: the report, tuned.yaml and the summary.
    tune: the tuning itself.

May import: numpy, scipy, tqdm, dask/distributed (runners, when used);
:mod:`~wheel_rail_adhesion.estimation`, :mod:`~wheel_rail_adhesion.config`,
:mod:`~wheel_rail_adhesion.bag`, the top-level modules.
"""

__all__ = [
    "report",
    "runners",
    "score",
    "search",
    "tune",
]
