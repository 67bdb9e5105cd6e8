"""``wheel-rail-adhesion tune BAG...``: tune the filter's noise levels against recorded
braking tests, locally in parallel or on a Dask cluster (the adapter of
:mod:`wheel_rail_adhesion.tuning.score`).

    wheel-rail-adhesion tune BAG... [--params YAML] [--law NAME|auto] [--out DIR]
        [--holdout BAG...] [--keys K,K] [--candidates N] [--rounds N] [--seed N]
        [--tolerance NATS] [--workers N] [--scheduler ADDRESS] [--no-progress]

Every recording gets the configuration the replay would give it
(:func:`~wheel_rail_adhesion.config.loading.load_configuration` with ``--params``/``--law``); the
optimiser's candidates override the tuned keys. Each batch of candidates is one task per
recording x candidate, run by :func:`~wheel_rail_adhesion.tuning.evaluate`:

- locally (default): a ``ProcessPoolExecutor`` of ``--workers`` processes (default: the
  CPU count; 1 runs in this process);
- on Dask: ``--scheduler ADDRESS``, or else Dask's config key ``scheduler-address`` (e.g.
  the environment variable ``DASK_SCHEDULER_ADDRESS``), submits the same tasks through a
  ``distributed.Client``; the workers need the package and the recordings at the same
  paths (a shared file system). The results are the same numbers either way.

Resume: every finished evaluation is appended at once to ``DIR/evaluations.jsonl``, keyed
by the recording's content hash, the full parameter set and a hash of the package's code;
a run of the same command after an interruption takes them from there and evaluates only
what is missing.

Writes into DIR: ``tuned.yaml`` (``adhesion_estimator: ros__parameters:`` with
friction_law, the non-rig keys of ``--params`` and the tuned keys; no rig keys, so it goes
with any rig sheet: ``replay BAG --params tuned.yaml`` takes the rig keys from
``BAG/rig.yaml``, the node takes ``--params-file rig.yaml --params-file tuned.yaml``),
``tune_report.json`` and ``tune_report.md`` (score before/after per recording, tuned-on
and held out, the limit error against ``truth.csv`` where there is one, every trial).
``tuned.yaml`` depends only on the inputs and the seed: byte-identical on a re-run.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.tuning.score import (
    DEFAULT_KEYS,
    NIS_CAP,
    SCORE_VERSION,
    SELECTION_TOLERANCE,
    InnovationScore,
    SearchResult,
    candidate_key,
    evaluate,
    optimise,
    search_space,
)

DEFAULT_OUT = Path("out") / "tune"
CACHE_NAME = "evaluations.jsonl"
TUNED_NAME = "tuned.yaml"
REPORT_JSON = "tune_report.json"
REPORT_MD = "tune_report.md"


class TuneError(Exception):
    """The tuning cannot run or was interrupted; the message says why in one line."""


@dataclass(frozen=True)
class Bag:
    """A recording to tune on: its folder, content hash and base parameters (rig and
    estimator keys, as the replay would configure it)."""

    path: Path
    digest: str
    base: dict[str, Any]

    @property
    def name(self) -> str:
        return self.path.name


@dataclass(frozen=True)
class Task:
    """One evaluation: a recording with a candidate's values over its base parameters."""

    bag: Bag
    candidate: dict[str, Any]

    @property
    def params(self) -> dict[str, Any]:
        return self.bag.base | self.candidate

    @property
    def key(self) -> str:
        """Cache key: the recording's content, the parameters, the score and the code."""
        text = json.dumps(
            {
                "score_version": SCORE_VERSION,
                "code": code_digest(),
                "recording": self.bag.digest,
                "params": self.params,
            },
            sort_keys=True,
        )
        return hashlib.sha256(text.encode()).hexdigest()


@cache
def code_digest() -> str:
    """SHA-256 of the package's Python sources: an estimator change invalidates the cache."""
    digest = hashlib.sha256()
    package = Path(__file__).resolve().parents[1]
    for file in sorted(package.rglob("*.py")):
        digest.update(file.relative_to(package).as_posix().encode() + b"\0" + file.read_bytes())
    return digest.hexdigest()


def recording_digest(path: Path) -> str:
    """SHA-256 over the names and contents of a recording folder's files."""
    digest = hashlib.sha256()
    for file in sorted(f for f in path.iterdir() if f.is_file()):
        digest.update(f"{file.name}\0{file.stat().st_size}\0".encode())
        with file.open("rb") as stream:
            while chunk := stream.read(1 << 20):
                digest.update(chunk)
    return digest.hexdigest()


def prepare(bag: Path, params: Path | None, law: str | None) -> Bag:
    """The recording with the configuration the replay would give it."""
    from wheel_rail_adhesion.bag.reader import open_recording
    from wheel_rail_adhesion.config.loading import load_configuration

    bag = Path(bag).resolve()
    if not (bag / "metadata.yaml").is_file():
        open_recording(bag)  # not a recording folder: the reader says what is wrong
    rig, config = load_configuration(bag, params, law)
    return Bag(bag, recording_digest(bag), rig.to_params() | config.to_params())


# --- the evaluation cache and the job runners ------------------------------------------


class EvaluationCache:
    """Finished evaluations in a JSON-lines file, one ``{"key", "recording", "candidate",
    "result"}`` per line, appended and flushed as each comes (a cut last line is skipped)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._results: dict[str, dict[str, Any]] = {}
        text = path.read_text(encoding="utf-8") if path.is_file() else ""
        for line in text.splitlines():
            try:
                record = json.loads(line)
                self._results[record["key"]] = record["result"]
            except (ValueError, KeyError, TypeError):
                continue  # a line cut by an interruption
        self._stream = path.open("a", encoding="utf-8")
        if text and not text.endswith("\n"):
            self._stream.write("\n")  # end the cut line: the next record starts clean

    def __len__(self) -> int:
        return len(self._results)

    def get(self, key: str) -> dict[str, Any] | None:
        return self._results.get(key)

    def put(self, task: Task, result: dict[str, Any]) -> None:
        self._results[task.key] = result
        record = {
            "key": task.key,
            "recording": task.bag.name,
            "candidate": task.candidate,
            "result": result,
        }
        self._stream.write(json.dumps(record) + "\n")
        self._stream.flush()

    def close(self) -> None:
        self._stream.close()


class LocalRunner:
    """Tasks in a pool of worker processes (``workers`` 1: in this process)."""

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"--workers must be >= 1, got {workers}")
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None
        self.description = f"local, {workers} worker process(es)"

    def __enter__(self) -> LocalRunner:
        if self.workers > 1:  # spawn: no fork of a process with threads (tqdm's monitor)
            import multiprocessing

            self._pool = ProcessPoolExecutor(
                self.workers, mp_context=multiprocessing.get_context("spawn")
            )
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=exc[0] is None, cancel_futures=True)

    def run(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        """(index, result) of every task, in completion order."""
        if self._pool is None:
            for i, task in enumerate(tasks):
                yield i, evaluate(str(task.bag.path), task.params)
            return
        futures = {
            self._pool.submit(evaluate, str(t.bag.path), t.params): i for i, t in enumerate(tasks)
        }
        for future in as_completed(futures):
            yield futures[future], future.result()


class DaskRunner:
    """Tasks on a Dask distributed cluster: one ``client.submit`` per task."""

    def __init__(self, address: str) -> None:
        self.address = address
        self.description = f"dask, scheduler {address}"
        self._client: Any = None

    def __enter__(self) -> DaskRunner:
        try:
            from distributed import Client
        except ImportError:
            raise TuneError(
                "--scheduler needs the 'distributed' package (pip install distributed)"
            ) from None
        self._client = Client(self.address, set_as_default=False)
        workers = len(self._client.scheduler_info().get("workers", {}))
        self.description = f"dask, scheduler {self.address}, {workers} worker(s)"
        return self

    def __exit__(self, *exc: object) -> None:
        if self._client is not None:
            self._client.close()

    def run(self, tasks: Sequence[Task]) -> Iterator[tuple[int, dict[str, Any]]]:
        from distributed import as_completed as dask_completed

        futures = [
            self._client.submit(
                evaluate, str(t.bag.path), t.params, key=f"tune-evaluate-{t.key}", pure=True
            )
            for t in tasks
        ]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for future, result in dask_completed(
                futures, loop=self._client.loop, with_results=True
            ):
                yield index[future.key], result
        finally:
            self._client.cancel([f for f in futures if not f.done()])


def scheduler_address(given: str | None) -> str | None:
    """``--scheduler``, else Dask's config key ``scheduler-address``, else None (local)."""
    if given:
        return given
    try:
        import dask.config
    except ImportError:
        return None
    return dask.config.get("scheduler-address", None) or None


@dataclass
class Evaluator:
    """Runs tasks through the cache and a runner, with a progress bar per batch."""

    runner: LocalRunner | DaskRunner
    cache: EvaluationCache
    progress: bool = True
    evaluated: int = 0
    cached: int = 0
    seconds: float = 0.0

    def run(self, tasks: Sequence[Task], desc: str) -> list[dict[str, Any]]:
        """The results of ``tasks`` in order; cached ones are not evaluated again."""
        from tqdm import tqdm

        unique = {t.key: t for t in tasks}  # a task given twice runs once
        pending = [t for key, t in unique.items() if self.cache.get(key) is None]
        self.cached += len(unique) - len(pending)
        bar = tqdm(
            total=len(unique),
            initial=len(unique) - len(pending),
            desc=desc,
            unit="run",
            file=sys.stderr,
            leave=False,
            disable=True if not self.progress else None,
        )
        started = time.perf_counter()
        try:
            for j, result in self.runner.run(pending):
                self.cache.put(pending[j], result)
                self.evaluated += 1
                bar.update()
        except KeyboardInterrupt:
            raise TuneError(
                f"interrupted; {len(self.cache)} evaluations kept in "
                f"{self.cache.path}; run the same command again to resume"
            ) from None
        finally:
            self.seconds += time.perf_counter() - started
            bar.close()
        return [self._result(t) for t in tasks]

    def _result(self, task: Task) -> dict[str, Any]:
        result = self.cache.get(task.key)
        if result is None:
            raise TuneError(f"no result for {task.bag.name} with {task.candidate}")
        return result


# --- the tuning ------------------------------------------------------------------------


def pooled(results: Sequence[Mapping[str, Any]]) -> InnovationScore:
    """Several recordings' score sums pooled (in order: deterministic)."""
    total = InnovationScore()
    for r in results:
        total = total + InnovationScore.from_dict(r)
    return total


@dataclass(frozen=True)
class TuneResult:
    """What a tune produced (the report's content) and where it wrote it."""

    report: dict[str, Any]
    tuned_yaml: Path
    report_json: Path
    report_md: Path


def tune(
    bags: Sequence[Path],
    *,
    params: Path | None = None,
    law: str | None = None,
    out_dir: Path = DEFAULT_OUT,
    holdout: Sequence[Path] = (),
    keys: Sequence[str] = DEFAULT_KEYS,
    candidates: int = 16,
    rounds: int = 2,
    seed: int = 0,
    tolerance: float = SELECTION_TOLERANCE,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> TuneResult:
    """Tune ``keys`` on ``bags``, score the result on ``holdout``, write the outputs.

    Raises:
        TuneError: a recording given twice, Dask missing, or interrupted (resumable).
        RecordingError, ValueError: a recording or params file is unusable.
    """
    training = [prepare(b, params, law) for b in bags]
    held = [prepare(b, params, law) for b in holdout]
    names = [str(b.path) for b in training + held]
    if len(set(names)) != len(names):
        raise TuneError("a recording is given twice (tune on some, hold out the others)")
    space = search_space(training[0].base, keys)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    address = scheduler_address(scheduler)
    runner = DaskRunner(address) if address else LocalRunner(workers or os.cpu_count() or 1)
    cache = EvaluationCache(out_dir / CACHE_NAME)
    per_candidate: dict[str, list[dict[str, Any]]] = {}
    try:
        with runner:
            evaluator = Evaluator(runner, cache, progress)

            def score_batch(r: int, batch: list[dict[str, Any]]) -> list[float]:
                tasks = [Task(bag, c) for c in batch for bag in training]
                results = evaluator.run(tasks, desc=f"tune round {r}")
                n = len(training)
                for k, c in enumerate(batch):
                    per_candidate[candidate_key(c)] = results[k * n : (k + 1) * n]
                return [pooled(per_candidate[candidate_key(c)]).score for c in batch]

            search = optimise(
                space,
                score_batch,
                candidates=candidates,
                rounds=rounds,
                seed=seed,
                tolerance=tolerance,
            )
            start, best = search.start.candidate, search.chosen.candidate
            tasks = [Task(bag, c) for bag in held for c in (start, best)]
            held_results = evaluator.run(tasks, desc="held out")
    finally:
        cache.close()
    sets = {
        "tuned_on": [
            (b, per_candidate[candidate_key(start)][i], per_candidate[candidate_key(best)][i])
            for i, b in enumerate(training)
        ],
        "held_out": [(b, held_results[2 * i], held_results[2 * i + 1]) for i, b in enumerate(held)],
    }
    report = _report(
        search,
        space.describe(),
        sets,
        training[0].base["friction_law"],
        evaluator,
        runner.description,
        seed,
        candidates,
        rounds,
    )
    carried = _carried_keys(params)
    tuned = out_dir / TUNED_NAME
    tuned.write_text(_tuned_yaml(report, carried), encoding="utf-8")
    (out_dir / REPORT_JSON).write_text(
        json.dumps(_json_safe(report), indent=2) + "\n", encoding="utf-8"
    )
    (out_dir / REPORT_MD).write_text(_markdown(report), encoding="utf-8")
    return TuneResult(report, tuned, out_dir / REPORT_JSON, out_dir / REPORT_MD)


def _report(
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


def _carried_keys(params: Path | None) -> dict[str, Any]:
    """The non-rig keys of the ``--params`` file, carried into tuned.yaml."""
    if params is None:
        return {}
    from wheel_rail_adhesion.config.rig_sheet import RIG_KEYS, load_params_file

    return {k: v for k, v in load_params_file(params).items() if k not in RIG_KEYS}


def _tuned_yaml(report: dict[str, Any], carried: Mapping[str, Any]) -> str:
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


def _json_safe(value: Any) -> Any:
    """NaN and infinities as null (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def _fmt(x: Any, spec: str) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _limit_error(result: Mapping[str, Any]) -> Any:
    return (result.get("truth") or {}).get("median_error_excited")


def _markdown(report: dict[str, Any]) -> str:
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


# --- command line ----------------------------------------------------------------------


def add_tune_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``tune`` on the CLI's sub-parsers (see :mod:`wheel_rail_adhesion.cli.main`)."""
    from wheel_rail_adhesion.bag.reader import RecordingError

    parser = subparsers.add_parser(
        "tune",
        help="tune the filter noise levels against recordings (local or Dask)",
        description="Replay the recordings with candidate noise levels, score each by the "
        "truth-free innovation likelihood, optimise, and write DIR/tuned.yaml, "
        "DIR/tune_report.json and DIR/tune_report.md. Resumable: finished evaluations are "
        f"kept in DIR/{CACHE_NAME}.",
    )
    parser.add_argument(
        "bags", nargs="+", type=Path, metavar="BAG", help="recording folders to tune on"
    )
    parser.add_argument(
        "--params", type=Path, metavar="YAML", help="params file (default: each BAG's rig.yaml)"
    )
    parser.add_argument(
        "--law",
        metavar="NAME",
        help="friction law: a registry name or 'auto' (default: the params')",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"output directory (default: {DEFAULT_OUT})",
    )
    parser.add_argument(
        "--holdout",
        nargs="+",
        type=Path,
        default=[],
        metavar="BAG",
        help="recordings to score before/after but not tune on",
    )
    parser.add_argument(
        "--keys",
        default=",".join(DEFAULT_KEYS),
        metavar="K,K",
        help=f"keys to tune, comma-separated (default: {','.join(DEFAULT_KEYS)})",
    )
    parser.add_argument(
        "--candidates", type=int, default=16, metavar="N", help="candidates per round (default: 16)"
    )
    parser.add_argument(
        "--rounds",
        type=int,
        default=2,
        metavar="N",
        help="refinement rounds after the first batch (default: 2)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="N",
        help="seed of the candidate sequence (default: 0)",
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=SELECTION_TOLERANCE,
        metavar="NATS",
        help="take the widest noise within NATS of the best score "
        f"(default: {SELECTION_TOLERANCE:g}; 0: the best)",
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="local worker processes (default: the CPU count)"
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (default: Dask's scheduler-address config key, else local)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.set_defaults(run=run_tune, user_errors=(TuneError, RecordingError))


def run_tune(args: argparse.Namespace) -> int:
    """The ``tune`` command: tune, print the summary."""
    keys = [k.strip() for k in args.keys.split(",") if k.strip()]
    result = tune(
        args.bags,
        params=args.params,
        law=args.law,
        out_dir=args.out,
        holdout=args.holdout,
        keys=keys,
        candidates=args.candidates,
        rounds=args.rounds,
        seed=args.seed,
        tolerance=args.tolerance,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.no_progress,
    )
    print(format_summary(result))
    return 0
