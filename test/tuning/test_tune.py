"""``wheel-rail-adhesion tune``: the acceptance on the bundled recordings (tuned on two,
the third held out, each in turn), determinism, resume, Dask = local, the CLI."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import claims
import pytest
from conftest import BAGS

from wheel_rail_adhesion.cli import main as cli
from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS, check_value
from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.config.rig_sheet import RIG_KEYS, RigParameters, load_params_file
from wheel_rail_adhesion.errors import TuneError
from wheel_rail_adhesion.replay.run import replay
from wheel_rail_adhesion.tuning import runners as runners_module
from wheel_rail_adhesion.tuning.runners import Bag, EvaluationCache, Task, scheduler_address
from wheel_rail_adhesion.tuning.search import DEFAULT_KEYS
from wheel_rail_adhesion.tuning.tune import CACHE_NAME, TuneResult, tune

RECORDINGS = ("rig_dry_120kmh", "rig_wet_200kmh", "rig_dry_to_wet_160kmh")
HELD_OUT = "rig_wet_200kmh"
TRAINING = tuple(BAGS / n for n in RECORDINGS if n != HELD_OUT)  # one has a surface change
SETTINGS: dict[str, Any] = {"candidates": 8, "rounds": 2, "seed": 0, "progress": False}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, TuneResult]:
    """Tunes on two bundled recordings, the third held out, by held-out name (lazily)."""

    class Runs(dict):
        def __missing__(self, held: str) -> TuneResult:
            out = tmp_path_factory.mktemp(f"tune_without_{held}") / "out"
            self[held] = tune(
                [BAGS / n for n in RECORDINGS if n != held],
                holdout=[BAGS / held],
                out_dir=out,
                workers=2,
                **SETTINGS,
            )
            return self[held]

    return Runs()


@pytest.fixture(scope="module")
def local_run(runs: dict[str, TuneResult]) -> TuneResult:
    return runs[HELD_OUT]


def evaluations(result: TuneResult) -> int:
    """Runs a fresh tune of ``result``'s kind makes: trials x recordings, 2 per held out."""
    report = result.report
    return len(report["trials"]) * len(report["tuned_on"]["recordings"]) + 2 * len(
        report["held_out"]["recordings"]
    )


def figures(result: TuneResult) -> str:
    lines = [
        f"{'set':9s} {'recording':24s} {'score before':>13s} {'after':>8s} "
        f"{'mean NIS before':>16s} {'after':>7s} {'limit error before':>19s} {'after':>7s}"
    ]
    for name in ("tuned_on", "held_out"):
        for r in result.report[name]["recordings"]:
            b, a = r["before"], r["after"]
            lines.append(
                f"{name:9s} {r['name']:24s} {b['score']:13.4f} {a['score']:8.4f} "
                f"{b['mean_nis']:16.3f} {a['mean_nis']:7.3f} "
                f"{b['truth']['median_error_excited']:19.2%} "
                f"{a['truth']['median_error_excited']:7.2%}"
            )
    return "\n".join(lines)


HELD_OUT_CASES = [
    *(h.recording for h in claims.TUNE_HELD_OUT),
    pytest.param(
        claims.TUNE_HELD_OUT_WORSE.recording,
        marks=pytest.mark.xfail(
            strict=True,
            reason="settings tuned on the stationary recordings (model_noise ~8e-4, "
            "parameter_drift ~9e-3) break the following of the surface change: held-out "
            "score -4.10 -> -0.96, limit error 0.30 % -> 13.1 %",
        ),
    ),
]


@pytest.mark.parametrize("held", HELD_OUT_CASES)
def test_tuned_settings_lower_the_score_on_the_held_out_recording(
    runs: dict[str, TuneResult], held: str
) -> None:
    result = runs[held]
    report = result.report
    print(f"\nheld out {held}: tuned {report['before']} -> {report['after']}\n{figures(result)}")
    (row,) = report["held_out"]["recordings"]
    assert row["name"] == held
    gain = row["before"]["score"] - row["after"]["score"]
    assert gain >= claims.tune_gain_bound(claims.held_out(held))  # the README's figures
    assert row["after"]["truth"]["median_error_excited"] < 0.05
    trained = report["tuned_on"]["pooled"]["after"]["score"]
    best = min(t["score"] for t in report["trials"])
    assert best <= trained <= best + report["tolerance"]
    assert report["after"] != report["before"] and set(report["after"]) == set(DEFAULT_KEYS)


@pytest.mark.xfail(
    strict=True,
    reason="tuned on the dry and dry-to-wet recordings, the held-out wet recording's mean NIS "
    "is 1.89 after tuning: the tuned sigma is too small there",
)
def test_tuned_sigma_is_consistent_on_the_stationary_held_out_recording(
    local_run: TuneResult,
) -> None:
    (row,) = local_run.report["held_out"]["recordings"]
    assert row["before"]["mean_nis"] < 0.2  # the default claims too wide a sigma
    assert 0.7 < row["after"]["mean_nis"] < 1.4
    assert row["after"]["consistency"] < row["before"]["consistency"]


def test_reports_hold_the_figures(local_run: TuneResult) -> None:
    saved = json.loads(local_run.report_json.read_text())
    assert saved["held_out"]["recordings"][0]["name"] == HELD_OUT
    row = saved["tuned_on"]["recordings"][1]
    assert row["after"]["truth"]["median_error_excited"] > 0  # truth.csv beside the bag
    assert len(saved["trials"]) == len(local_run.report["trials"]) <= 1 + 8 * 3
    text = local_run.report_md.read_text()
    assert "## Held out" in text and "rig_wet_200kmh" in text and "limit error" in text


def test_tuned_yaml_is_a_params_file_the_replay_accepts(
    local_run: TuneResult, tmp_path: Path
) -> None:
    text = local_run.tuned_yaml.read_text()
    assert text.startswith("# ") and "rig_dry_120kmh (sha256 " in text
    assert "adhesion_estimator:\n  ros__parameters:\n" in text
    values = load_params_file(local_run.tuned_yaml)
    assert set(values) == {"friction_law", *DEFAULT_KEYS}
    assert not set(values) & set(RIG_KEYS)
    keys = {k.name: k for k in ESTIMATOR_KEYS}
    assert all(check_value(keys[k], v) is None for k, v in values.items())
    bag = BAGS / "rig_wet_200kmh"
    rig, config = load_configuration(bag, local_run.tuned_yaml, None)
    assert rig == RigParameters.from_file(bag / "rig.yaml")  # rig keys from beside the bag
    assert config.filter.model_noise == values["model_noise"]
    assert config.filter.parameter_drift == values["parameter_drift"]
    summary = replay(
        bag, params=local_run.tuned_yaml, law=None, out_dir=tmp_path / "replay", progress=False
    )
    assert summary.axles["wheelset_1"].estimates > 1000


def test_rerun_evaluates_nothing_and_writes_the_same_bytes(local_run: TuneResult) -> None:
    before = local_run.tuned_yaml.read_bytes()
    again = tune(
        TRAINING,
        holdout=[BAGS / HELD_OUT],
        out_dir=local_run.tuned_yaml.parent,
        workers=2,
        **SETTINGS,
    )
    counts = again.report["evaluations"]
    assert counts["evaluated"] == 0
    assert counts["cached"] == evaluations(local_run)
    assert again.tuned_yaml.read_bytes() == before


def test_interrupted_tune_resumes_without_redoing_finished_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = runners_module.evaluate
    calls: list[int] = []

    def interrupted(path: str, params: dict[str, Any]) -> dict[str, Any]:
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(path, params)

    settings = {"candidates": 3, "rounds": 0, "seed": 0, "progress": False, "workers": 1}
    bag = BAGS / "rig_wet_200kmh"
    monkeypatch.setattr(runners_module, "evaluate", interrupted)
    with pytest.raises(TuneError, match="resume"):
        tune([bag], out_dir=tmp_path, **settings)
    assert len((tmp_path / CACHE_NAME).read_text().splitlines()) == 2
    monkeypatch.setattr(runners_module, "evaluate", real)
    resumed = tune([bag], out_dir=tmp_path, **settings)
    assert resumed.report["evaluations"]["cached"] == 2
    assert resumed.report["evaluations"]["evaluated"] == 4 - 2  # the start + 3 candidates


def test_cache_skips_a_line_cut_by_an_interruption(tmp_path: Path) -> None:
    bag = Bag(tmp_path, "0" * 64, {"model_noise": 0.004})
    first, second = Task(bag, {"parameter_drift": 0.01}), Task(bag, {"parameter_drift": 0.02})
    cache = EvaluationCache(tmp_path / CACHE_NAME)
    cache.put(first, {"score": -1.0})
    cache.close()
    with (tmp_path / CACHE_NAME).open("a") as stream:
        stream.write('{"key": "cut in the mid')  # what a kill during a write leaves
    cache = EvaluationCache(tmp_path / CACHE_NAME)
    assert len(cache) == 1 and cache.get(first.key) == {"score": -1.0}
    cache.put(second, {"score": -2.0})
    cache.close()
    reopened = EvaluationCache(tmp_path / CACHE_NAME)
    assert reopened.get(second.key) == {"score": -2.0} and len(reopened) == 2
    reopened.close()
    assert first.key != second.key


def test_dask_local_cluster_gives_the_local_result(local_run: TuneResult, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        on_dask = tune(
            TRAINING,
            holdout=[BAGS / HELD_OUT],
            out_dir=tmp_path,
            scheduler=cluster.scheduler_address,
            **SETTINGS,
        )
    assert on_dask.report["evaluations"]["evaluated"] == evaluations(local_run)  # no cache
    assert "dask" in on_dask.report["evaluations"]["runner"]
    # same inputs and seed, a fresh output folder and another runner: the same bytes
    assert on_dask.tuned_yaml.read_bytes() == local_run.tuned_yaml.read_bytes()
    for key in ("trials", "tuned_on", "held_out"):
        assert on_dask.report[key] == local_run.report[key]


def test_scheduler_address_falls_back_to_the_dask_config_key() -> None:
    dask_config = pytest.importorskip("dask.config")
    assert scheduler_address("tcp://given:8786") == "tcp://given:8786"
    with dask_config.set({"scheduler-address": "tcp://configured:8786"}):
        assert scheduler_address(None) == "tcp://configured:8786"


# --- the command line --------------------------------------------------------------------


def test_the_cli_lists_tune() -> None:
    commands = next(
        a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction)
    )
    assert "tune" in commands.choices


def test_cli_runs_tune_from_the_cache(
    local_run: TuneResult, capsys: pytest.CaptureFixture[str]
) -> None:
    out = local_run.tuned_yaml.parent
    argv = [
        "tune",
        *map(str, TRAINING),
        "--holdout",
        str(BAGS / HELD_OUT),
        "--out",
        str(out),
        "--candidates",
        "8",
        "--rounds",
        "2",
        "--seed",
        "0",
        "--workers",
        "2",
        "--no-progress",
    ]
    assert cli.main(argv) == 0
    stdout = capsys.readouterr().out
    assert f"held out {HELD_OUT}: score" in stdout
    assert f" 0 evaluations ({evaluations(local_run)} cached)" in stdout


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--holdout", str(TRAINING[0])], "given twice"),
        (["--keys", "shear_modulus"], "cannot tune 'shear_modulus'"),
        (["--params", "/nonexistent/params.yaml"], "params file not found"),
    ],
)
def test_cli_user_errors_are_one_line(
    tmp_path: Path,
    extra: list[str],
    message: str,
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["tune", str(TRAINING[0]), "--out", str(tmp_path), "--no-progress", *extra]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("wheel-rail-adhesion: error: ")
    assert message in err[0]
    assert not (tmp_path / CACHE_NAME).exists() or not (tmp_path / CACHE_NAME).read_text()
