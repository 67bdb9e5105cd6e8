"""The wheel-slide-protection demo's report: controllers.json in its schema, the table and
the figure, written from short closed-loop runs (the full demo is ``make wsp-demo``)."""

from __future__ import annotations

import json
from pathlib import Path

from wheel_rail_adhesion.control.creepage_loop import BRAKING
from wheel_rail_adhesion.sim.closed_loop import CONTROLLERS, LoopScenario, WetPatches, run_loop
from wheel_rail_adhesion.sim.closed_loop_report import table, write_report
from wheel_rail_adhesion.sim.scenarios import KMH
from wheel_rail_adhesion.sim.true_effects import RigEffects

SHORT = LoopScenario("dry_120_short", BRAKING, 120.0 * KMH, 5.0 * KMH, WetPatches(), RigEffects())


def test_report_writes_the_schema_the_table_and_a_png(tmp_path: Path) -> None:
    runs = [run_loop(SHORT, c, max_duration=1.0) for c in CONTROLLERS]
    paths = write_report(runs, tmp_path / "out")
    document = json.loads(paths["json"].read_text(encoding="utf-8"))
    assert [r["scenario"] for r in document["runs"]] == [SHORT.name]
    assert set(document["runs"][0]["controllers"]) == set(CONTROLLERS)
    for metrics in document["runs"][0]["controllers"].values():
        assert set(metrics) == {
            "adhesion_utilisation",
            "stopping_distance_m",
            "max_creepage",
            "wheel_lock",
        }
    assert table(document).count(SHORT.name) == len(CONTROLLERS)
    assert paths["figure"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
