"""Configuration: the parameter keys (meaning, unit, default, range), the rig parameter
sheet and ROS 2 params files, and the configuration a recording is estimated with.

Modules:
    keys: every parameter key of the node and the estimator (the key table).
    rig_sheet: the rig parameter sheet, params-file reading and writing.
    loading: the rig and estimator configuration of a recording, as the node makes it.

May import: yaml, :mod:`~wheel_rail_adhesion.physics` (the effects' parameters),
:mod:`~wheel_rail_adhesion.contract`, :mod:`~wheel_rail_adhesion.errors`; ``loading``
builds the estimator's configuration (:mod:`~wheel_rail_adhesion.estimation`) when called.
"""

__all__ = [
    "keys",
    "loading",
    "rig_sheet",
]
