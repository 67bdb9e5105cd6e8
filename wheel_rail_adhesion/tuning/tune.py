"""Tune the filter's noise levels against recorded braking tests, locally in parallel or on
a Dask cluster: the score (:mod:`~wheel_rail_adhesion.tuning.score`) of every candidate
the search (:mod:`~wheel_rail_adhesion.tuning.search`) proposes, on every recording, run
by :mod:`~wheel_rail_adhesion.tuning.runners`, written by
:mod:`~wheel_rail_adhesion.tuning.report`. The command line is
:mod:`wheel_rail_adhesion.cli.tune`:

    wheel-rail-adhesion tune BAG... [--params YAML] [--law NAME|auto] [--out DIR]
        [--holdout BAG...] [--keys K,K] [--candidates N] [--rounds N] [--seed N]
        [--tolerance NATS] [--workers N] [--scheduler ADDRESS] [--no-progress]

Every recording gets the configuration the replay would give it
(:func:`~wheel_rail_adhesion.config.loading.load_configuration` with ``--params``/``--law``); the
optimiser's candidates override the tuned keys. Each batch of candidates is one task per
recording x candidate, run by :func:`~wheel_rail_adhesion.tuning.score.evaluate`:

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

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.contract import METADATA_FILE_NAME
from wheel_rail_adhesion.output_paths import claim_outputs
from wheel_rail_adhesion.tuning.report import (
    build_report,
    carried_keys,
    json_safe,
    markdown,
    tuned_yaml_text,
)
from wheel_rail_adhesion.tuning.runners import (
    Bag,
    DaskRunner,
    EvaluationCache,
    Evaluator,
    LocalRunner,
    Task,
    TuneError,
    recording_digest,
    scheduler_address,
)
from wheel_rail_adhesion.tuning.score import pooled
from wheel_rail_adhesion.tuning.search import (
    DEFAULT_KEYS,
    SELECTION_TOLERANCE,
    candidate_key,
    optimise,
    search_space,
)

DEFAULT_OUT = Path("out") / "tune"
CACHE_NAME = "evaluations.jsonl"
TUNED_NAME = "tuned.yaml"
REPORT_JSON = "tune_report.json"
REPORT_MD = "tune_report.md"


def prepare(bag: Path, params: Path | None, law: str | None) -> Bag:
    """The recording with the configuration the replay would give it."""
    from wheel_rail_adhesion.bag.reader import open_recording
    from wheel_rail_adhesion.config.loading import load_configuration

    bag = Path(bag).resolve()
    if not (bag / METADATA_FILE_NAME).is_file():
        open_recording(bag)  # not a recording folder: the reader says what is wrong
    rig, config = load_configuration(bag, params, law)
    return Bag(bag, recording_digest(bag), rig.to_params() | config.to_params())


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
    out_dir = claim_outputs(  # replaces only its own outputs; the cache resumes a run
        out_dir,
        (CACHE_NAME, TUNED_NAME, REPORT_JSON, REPORT_MD),
        inputs=(params, *(b.path for b in training + held)),
    )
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
    report = build_report(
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
    carried = carried_keys(params)
    tuned = out_dir / TUNED_NAME
    tuned.write_text(tuned_yaml_text(report, carried), encoding="utf-8")
    (out_dir / REPORT_JSON).write_text(
        json.dumps(json_safe(report), indent=2) + "\n", encoding="utf-8"
    )
    (out_dir / REPORT_MD).write_text(markdown(report), encoding="utf-8")
    return TuneResult(report, tuned, out_dir / REPORT_JSON, out_dir / REPORT_MD)
