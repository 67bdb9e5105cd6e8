"""The analyser: which effect the model lacks in a recording, fitted, with the error before
and after (``wheel-rail-adhesion analyze``), and its live form on a rolling window.

Modules:
    fit: the base model's residual, candidate effects, cross-validation and BIC.
    scoring: a candidate's fits and cross-validation, as tasks for a pool.
    gates: what an effect must pass to join the model.
    selection: forward selection of effects, stamping delays among them.
    delays: per-channel stamping delays from the recording alone.
    segments: changes of surface found on the residual.
    live: the analyser on a rolling window in a worker process.
    report: the analysis of a recording and its report files.
    workers: the worker processes an analysis runs on.

May import: numpy, scipy, matplotlib; :mod:`~wheel_rail_adhesion.physics`,
:mod:`~wheel_rail_adhesion.estimation`, :mod:`~wheel_rail_adhesion.config`,
:mod:`~wheel_rail_adhesion.bag`, the top-level modules.
"""

__all__ = [
    "delays",
    "fit",
    "gates",
    "live",
    "report",
    "scoring",
    "segments",
    "selection",
    "workers",
]
