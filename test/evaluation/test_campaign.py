"""Tests of the matrix campaign: runners, the four outputs, and the ``evaluate`` command."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import pytest

from wheel_rail_adhesion.cli.main import main
from wheel_rail_adhesion.evaluation.campaign import format_summary, run_matrix
from wheel_rail_adhesion.evaluation.matrix import build_matrix
from wheel_rail_adhesion.evaluation.tables import write_outputs
from wheel_rail_adhesion.tuning.runners import LocalRunner


def test_the_local_pool_maps_any_function_like_the_loop() -> None:
    arguments = [(3.0, 4.0), (5.0, 12.0), (8.0, 15.0)]
    with LocalRunner(2) as pool:
        pooled = dict(pool.map(math.hypot, arguments))
    with LocalRunner(1) as loop:
        looped = dict(loop.map(math.hypot, arguments))
    assert pooled == looped == {0: 5.0, 1: 13.0, 2: 17.0}


@pytest.fixture(scope="module")
def outputs(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[dict[str, object]], Path]:
    """Two short runs (a wet->dry WSP cycling and a thermal sweep) through the campaign."""
    tune = build_matrix("tune")
    scenarios = [replace(tune[22], duration=8.0), replace(tune[24], duration=9.0)]
    root = tmp_path_factory.mktemp("matrix")
    rows, runner = run_matrix(scenarios, workers=1, cache_dir=root / "cache", progress=False)
    assert runner == "local, 1 worker process(es)"
    write_outputs(rows, root / "out", title="test matrix")
    return rows, root / "out"


def test_rows_come_in_matrix_order_with_a_verdict(
    outputs: tuple[list[dict[str, object]], Path],
) -> None:
    rows, _ = outputs
    assert [r["name"] for r in rows] == [build_matrix("tune")[i].name for i in (22, 24)]
    for r in rows:
        assert r["passed"] == (r["pass_trust"] and r["pass_sharp"])
        assert bool(r["failures"]) == (not r["passed"])
        assert 0.0 <= float(r["coverage"]) <= 1.0  # type: ignore[arg-type]
    assert math.isfinite(float(rows[0]["follow_time"])) or rows[0]["follow_time"] == math.inf  # type: ignore[arg-type]
    assert math.isnan(float(rows[1]["follow_time"]))  # type: ignore[arg-type]  # no change


def test_the_four_files(outputs: tuple[list[dict[str, object]], Path]) -> None:
    rows, out = outputs
    with (out / "matrix.csv").open() as f:
        table = list(csv.DictReader(f))
    assert [r["name"] for r in table] == [r["name"] for r in rows]
    assert float(table[1]["median_error"]) == rows[1]["median_error"]
    md = (out / "matrix.md").read_text()
    assert all(f"`{r['name']}`" in md for r in rows) and "≥ 90%" in md
    summary = (out / "summary.md").read_text()
    passed = sum(bool(r["passed"]) for r in rows)
    assert f"| all (2) | {passed}/2 |" in summary
    assert f"Failing runs: {2 - passed} of 2." in summary
    worst = max(rows, key=lambda r: float(r["overclaimed"]))  # type: ignore[arg-type]
    line = next(x for x in summary.splitlines() if x.startswith("Over-claimed"))
    assert f"`{worst['name']}`, {100 * float(worst['overclaimed']):.1f} %" in line  # type: ignore[arg-type]
    assert (out / "matrix.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_is_registered_and_refuses_an_empty_selection(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["evaluate", "--out", str(tmp_path), "--filter", "no-such-run", "--workers", "1"]
    assert main(argv) == 2
    assert "no scenario of part 'all', subset 'full' contains 'no-such-run'" in (
        capsys.readouterr().err
    )
    assert main(["evaluate", "--out", str(tmp_path), "--subset", "medium"]) == 2
    assert main(["evaluate", "--out", str(tmp_path), "--workers", "0", "--filter", "T00"]) == 2
    assert "--workers must be >= 1" in capsys.readouterr().err


def test_twins_add_the_floors_to_the_row_the_table_and_the_summary(tmp_path: Path) -> None:
    """``--twins`` on a run without effects: the floors in matrix.csv (0 on a WSP cycling
    past the peak, which the readings identify), their columns in matrix.md, their line in
    summary.md; the plain outputs carry none of it."""
    argv = ["evaluate", "--out", str(tmp_path), "--filter", "T22-", "--workers", "1"]
    assert main([*argv, "--twins", "--no-progress"]) == 0
    with (tmp_path / "matrix.csv").open() as f:
        (row,) = list(csv.DictReader(f))
    assert float(row["information_floor"]) < 0.01 and float(row["sigma_floor"]) < 0.01
    assert "| floor |" in (tmp_path / "matrix.md").read_text()
    assert "Information floor (twins searched on 1 runs" in (tmp_path / "summary.md").read_text()


def test_without_twins_no_floor_is_reported(
    outputs: tuple[list[dict[str, object]], Path],
) -> None:
    rows, out = outputs
    assert all(math.isnan(float(r["information_floor"])) for r in rows)  # type: ignore[arg-type]
    assert "floor" not in (out / "matrix.md").read_text().split("| scenario |")[1]
    assert "Information floor" not in (out / "summary.md").read_text()


def test_summary_lines(outputs: tuple[list[dict[str, object]], Path]) -> None:
    from wheel_rail_adhesion.evaluation.campaign import EvaluationResult

    rows, out = outputs
    text = format_summary(EvaluationResult(rows, {"csv": out / "matrix.csv"}, "local", 1.0))  # type: ignore[arg-type]
    passed = sum(bool(r["passed"]) for r in rows)
    assert text.splitlines()[0] == f"{passed}/2 scenarios pass (local, 1 s)"


def test_dask_gives_the_local_rows(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    scenarios = [replace(build_matrix("accept")[28], duration=6.0)]  # radius +3 mm, heavy rig
    local, _ = run_matrix(scenarios, cache_dir=tmp_path, progress=False)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        remote, runner = run_matrix(
            scenarios, scheduler=cluster.scheduler_address, cache_dir=tmp_path, progress=False
        )
    assert runner.startswith("dask, scheduler")

    timings = ("simulate_s", "estimate_s", "twins_s")

    def figures(row: dict[str, object]) -> dict[str, object]:  # NaN compares as text
        return {k: repr(v) for k, v in row.items() if k not in timings}

    assert [figures(r) for r in remote] == [figures(r) for r in local]
