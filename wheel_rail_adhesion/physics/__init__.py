"""The physics of the wheel-rail contact, independent of any estimator: friction laws,
the contact patch, Polach's creep-force model, FASTSIM, Carter, the adhesion limit of a
creep curve, the wheelset balance, the effect models, and the review's case study.

Modules:
    parameters: named, bounded physical parameters and their unbounded coordinates.
    friction_laws: the local friction laws f(w) and their registry (``FRICTION_LAWS``).
    contact: the Hertz contact patch and Kalker's creepage coefficients.
    polach: Polach's creep-force model (the estimator's creep curve).
    fastsim: Kalker's FASTSIM with slip-dependent friction (a reference for Polach).
    carter: Carter's two-dimensional law (a reference).
    peak: the adhesion limit of a creep curve (its maximum, where, the first peak).
    wheelset: creepage and the wheelset balance (what the measurements rest on).
    effects: the effects the falling-friction models lack, as small models (shared by the
        analyser and the filter).
    review_case: the 2023 review's case study (``wheel-rail-adhesion curves``).

May import: numpy, scipy, numba, matplotlib (review_case only); of the package only
:mod:`wheel_rail_adhesion.errors`. Nothing of ROS, recordings or the estimator.
"""

__all__ = [
    "carter",
    "contact",
    "effects",
    "fastsim",
    "friction_laws",
    "parameters",
    "peak",
    "polach",
    "review_case",
    "wheelset",
]
