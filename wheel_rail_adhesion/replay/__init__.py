"""The offline replay: a recording through the node's estimator, outputs to files
(``estimates.csv``, an output bag of the node's topics, a figure).

Modules:
    run: the replay (``replay``), its summary.
    writer: the CSV and output bag, written by a second process.
    plot: the replay's figure.

May import: matplotlib, rosbags, tqdm; :mod:`~wheel_rail_adhesion.bag`,
:mod:`~wheel_rail_adhesion.config`, :mod:`~wheel_rail_adhesion.estimation`,
:mod:`~wheel_rail_adhesion.analysis` (``--auto-effects``), the top-level modules. Never
rclpy.
"""

__all__ = [
    "plot",
    "run",
    "writer",
]
