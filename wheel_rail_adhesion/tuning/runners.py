"""The tuner's evaluations: what one is (:class:`Task`, a recording with a candidate), the
cache of finished ones (``DIR/evaluations.jsonl``) and the runners that execute them, in
local worker processes or on a Dask cluster.

Every task runs :func:`~wheel_rail_adhesion.tuning.score.evaluate`, a plain function of
picklable arguments, so both runners give the same numbers. A task's cache key hashes the
recording's content, the full parameter set, the score version and the package's code
(every ``*.py`` below the package folder, subpackages included): a change to the
estimator invalidates the cache.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from wheel_rail_adhesion.errors import TuneError, UsageError
from wheel_rail_adhesion.tuning.score import SCORE_VERSION, evaluate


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
            raise UsageError(f"--workers must be >= 1, got {workers}")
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
        return self.map(evaluate, [(str(t.bag.path), t.params) for t in tasks])

    def map(
        self,
        function: Callable[..., Any],
        arguments: Sequence[tuple[Any, ...]],
        keys: Sequence[str] | None = None,
    ) -> Iterator[tuple[int, Any]]:
        """(index, ``function(*arguments[index])``) of every call, in completion order: any
        top-level function of picklable arguments (``keys`` is for the Dask runner)."""
        if self._pool is None:
            for i, args in enumerate(arguments):
                yield i, function(*args)
            return
        futures = {self._pool.submit(function, *args): i for i, args in enumerate(arguments)}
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
        """(index, result) of every task, in completion order."""
        arguments = [(str(t.bag.path), t.params) for t in tasks]
        return self.map(evaluate, arguments, [f"tune-evaluate-{t.key}" for t in tasks])

    def map(
        self,
        function: Callable[..., Any],
        arguments: Sequence[tuple[Any, ...]],
        keys: Sequence[str] | None = None,
    ) -> Iterator[tuple[int, Any]]:
        """(index, ``function(*arguments[index])``) of every call, in completion order;
        ``keys`` name the Dask tasks (a key already on the cluster is not run again)."""
        from distributed import as_completed as dask_completed

        futures = [
            self._client.submit(function, *args, key=key, pure=True)
            if key is not None
            else self._client.submit(function, *args, pure=False)
            for args, key in zip(arguments, _keys_or_none(keys, len(arguments)), strict=True)
        ]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for future, result in dask_completed(
                futures, loop=self._client.loop, with_results=True
            ):
                yield index[future.key], result
        finally:
            self._client.cancel([f for f in futures if not f.done()])


def _keys_or_none(keys: Sequence[str] | None, n: int) -> Sequence[str | None]:
    """``keys``, or None for each of ``n`` calls."""
    return [None] * n if keys is None else keys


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
