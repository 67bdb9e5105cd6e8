"""What a tune writes: the report (its content as a dict, ``tune_report.json`` and
``tune_report.md``), ``tuned.yaml`` and the summary lines the command prints.

``tuned.yaml`` depends only on the inputs and the seed (no timings, no paths beyond the
recording names and hashes): byte-identical on a re-run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wheel_rail_adhesion.tuning.score import NIS_CAP, pooled

if TYPE_CHECKING:
    from wheel_rail_adhesion.tuning.runners import Evaluator
    from wheel_rail_adhesion.tuning.search import SearchResult
    from wheel_rail_adhesion.tuning.tune import TuneResult


def build_report(
    search: SearchResult,
    box: list[dict[str, Any]],
    sets: dict[str, list[Any]],
    law: str,
    evaluator: Evaluator,
    runner: str,
    seed: int,
    candidates: int,
    rounds: int,
) -> dict[str, Any]:
    report: dict[str, Any] = {
        "score": "mean negative log-likelihood of the one-step-ahead innovations "
        f"[nats per measurement], NIS capped at {NIS_CAP:g}; lower is better",
        "friction_law": law,
        "seed": seed,
        "candidates_per_round": candidates,
        "rounds": rounds,
        "search_space": box,
        "before": search.start.candidate,
        "after": search.chosen.candidate,
        "best": search.best.candidate,
        "tolerance": search.tolerance,
        "trials": [
            {"index": t.index, "round": t.round, "candidate": t.candidate, "score": t.score}
            for t in search.trials
        ],
    }
    for name, rows in sets.items():
        report[name] = {
            "pooled": {
                "before": pooled([r[1] for r in rows]).to_dict(),
                "after": pooled([r[2] for r in rows]).to_dict(),
            }
            if rows
            else None,
            "recordings": [
                {
                    "name": b.name,
                    "path": str(b.path),
                    "sha256": b.digest,
                    "before": before,
                    "after": after,
                }
                for b, before, after in rows
            ],
        }
    per_minute = 60.0 * evaluator.evaluated / evaluator.seconds if evaluator.seconds else None
    report["evaluations"] = {
        "evaluated": evaluator.evaluated,
        "cached": evaluator.cached,
        "seconds": evaluator.seconds,
        "per_minute": per_minute,
        "runner": runner,
    }
    return report


def carried_keys(params: Path | None) -> dict[str, Any]:
    """The non-rig keys of the ``--params`` file, carried into tuned.yaml."""
    if params is None:
        return {}
    from wheel_rail_adhesion.config.rig_sheet import RIG_KEYS, load_params_file

    return {k: v for k, v in load_params_file(params).items() if k not in RIG_KEYS}


def tuned_yaml_text(report: dict[str, Any], carried: Mapping[str, Any]) -> str:
    """tuned.yaml: a comment header saying what it was tuned on, then the params."""
    from wheel_rail_adhesion.config.rig_sheet import params_file_text

    values = {"friction_law": report["friction_law"]}
    values |= {k: v for k, v in carried.items() if k != "friction_law"} | report["after"]
    recordings = report["tuned_on"]["recordings"]
    lines = [
        "Estimator settings written by `wheel-rail-adhesion tune`: filter noise levels tuned",
        f"for friction_law {report['friction_law']} by the truth-free score (mean negative "
        "log-likelihood",
        f"of the one-step-ahead innovations, NIS capped at {NIS_CAP:g}; lower is better).",
        "tuned on: " + ", ".join(f"{r['name']} (sha256 {r['sha256'][:12]})" for r in recordings),
        f"search: {', '.join(d['key'] for d in report['search_space'])}; "
        f"{report['candidates_per_round']} candidates x {report['rounds'] + 1} rounds, "
        f"seed {report['seed']}, {len(report['trials'])} trials",
    ]
    for name, label in (("tuned_on", "tuned on"), ("held_out", "held out")):
        if (pool := report[name]["pooled"]) is not None:
            lines.append(
                f"score {label}: {pool['before']['score']:.4f} before -> "
                f"{pool['after']['score']:.4f} after"
            )
    lines += [
        "No rig keys: use it with the rig sheet of the recording or rig, e.g.",
        "  wheel-rail-adhesion replay BAG --params tuned.yaml   (rig keys from BAG/rig.yaml)",
        "  adhesion_estimator --ros-args --params-file rig.yaml --params-file tuned.yaml",
    ]
    return params_file_text(values, comments=lines)


def json_safe(value: Any) -> Any:
    """NaN and infinities as null (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def _fmt(x: Any, spec: str) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _limit_error(result: Mapping[str, Any]) -> Any:
    return (result.get("truth") or {}).get("median_error_excited")


def markdown(report: dict[str, Any]) -> str:
    """tune_report.md: settings, and the score before/after per recording."""
    lines = [
        "# Tuning report",
        "",
        f"Score: {report['score']}.",
        "",
        f"Friction law `{report['friction_law']}`; {len(report['trials'])} trials "
        f"({report['candidates_per_round']} candidates x {report['rounds'] + 1} rounds, "
        f"seed {report['seed']}); runner: {report['evaluations']['runner']}.",
        "",
        "| key | before | after | searched |",
        "|---|---|---|---|",
    ]
    for box in report["search_space"]:
        k = box["key"]
        lines.append(
            f"| {k} | {report['before'][k]} | {report['after'][k]} | "
            f"{box['lower']:g} .. {box['upper']:g} ({box['scale']}) |"
        )
    for name, title in (("tuned_on", "Tuned on"), ("held_out", "Held out")):
        rows = report[name]["recordings"]
        if not rows:
            continue
        lines += [
            "",
            f"## {title}",
            "",
            "| recording | score before | score after | mean NIS before | after | "
            "RMSE before | after | limit error before | after |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        pool = report[name]["pooled"]
        for label, b, a in [
            *((r["name"], r["before"], r["after"]) for r in rows),
            ("**pooled**", pool["before"], pool["after"]),
        ]:
            lines.append(
                f"| {label} | {_fmt(b['score'], '.4f')} | {_fmt(a['score'], '.4f')} | "
                f"{_fmt(b['mean_nis'], '.3f')} | {_fmt(a['mean_nis'], '.3f')} | "
                f"{_fmt(b['rmse'], '.5f')} | {_fmt(a['rmse'], '.5f')} | "
                f"{_fmt(_limit_error(b), '.2%')} | {_fmt(_limit_error(a), '.2%')} |"
            )
    ev = report["evaluations"]
    lines += [
        "",
        "Limit error: median |mu_max - true| / true after excitation, where the "
        "recording has a truth.csv.",
        "",
        f"Evaluations: {ev['evaluated']} run, {ev['cached']} from the cache, "
        f"{_fmt(ev['seconds'], '.1f')} s ({_fmt(ev['per_minute'], '.0f')} per minute).",
        "",
    ]
    return "\n".join(lines)


def format_summary(result: TuneResult) -> str:
    """A few lines for stdout: before -> after per recording, the outputs."""
    report = result.report
    lines = [
        f"tuned {', '.join(report['after'])} for {report['friction_law']}: "
        + ", ".join(f"{k} {report['before'][k]} -> {v}" for k, v in report["after"].items())
    ]
    for name, label in (("tuned_on", "tuned on"), ("held_out", "held out")):
        for r in report[name]["recordings"]:
            lines.append(
                f"  {label} {r['name']}: score {_fmt(r['before']['score'], '.4f')} "
                f"-> {_fmt(r['after']['score'], '.4f')}, mean NIS "
                f"{_fmt(r['before']['mean_nis'], '.3f')} -> "
                f"{_fmt(r['after']['mean_nis'], '.3f')}"
            )
    ev = report["evaluations"]
    lines.append(
        f"  {ev['evaluated']} evaluations ({ev['cached']} cached) on "
        f"{ev['runner']}; wrote {result.tuned_yaml}, {result.report_json}, "
        f"{result.report_md}"
    )
    return "\n".join(lines)
