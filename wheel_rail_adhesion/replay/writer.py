"""The files of a replay — ``estimates.csv``, the output bag and the figure — written by a
second process.

Serialising two messages per estimate and writing them, with the CSV row, costs about a
third of what the estimator itself spends per estimate. On a machine with a second core,
:class:`BackgroundWriter` hands the estimates to a child process that does all of that, so
the replay runs at nearly the estimator's pace. The child writes exactly what the replay
produced, in the order produced: :class:`ReplayFiles` — the same CSV rows and the node's
serialised output messages (:mod:`~wheel_rail_adhesion.bag.messages`) — and draws the
figure at the end, having imported matplotlib while the estimator ran.

Nothing is lost on trouble. Ctrl-C at the terminal reaches only the replay, whose
handler closes the writer: the child drains what it was sent and closes the files
properly. The child also closes them when the replay's process vanishes, and when writing
fails it says why, which the writer raises as :class:`WriterError`; a child that dies
(say, on a broken install) is reported with the last line of its stderr, kept aside so
that no traceback reaches the replay's terminal.
"""

from __future__ import annotations

import contextlib
import csv
import operator
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO, NoReturn, TextIO

from wheel_rail_adhesion.errors import WriterError
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate

if TYPE_CHECKING:
    from wheel_rail_adhesion.replay.plot import ReplayFigure

CSV_COLUMNS = (
    "t",
    "axle",
    "vehicle_speed",
    "creepage",
    "adhesion",
    "adhesion_limit",
    "adhesion_limit_std",
    "optimal_creepage",
    "friction_law",
    "optimal_creepage_std",
    "law_probability",
    "status",
    "surface_change",
    "creepage_offset",
)
"""Columns of estimates.csv: t [s], axle, V [m/s], s [-], mu [-], mu_max [-], its std [-],
s_opt [-], the most probable friction law, s_opt's std [-], the law's probability [-], the
status (ok, not_excited, low_confidence, model_mismatch), whether this estimate's
measurement revealed a new surface (True/False), the radius calibration's creepage offset
[-] (:class:`~wheel_rail_adhesion.estimation.outputs.AdhesionEstimate`). A column is only
ever added at the end, so that a reader by position finds the others where it expects."""
_csv_row = operator.attrgetter("stamp", *CSV_COLUMNS[1:])
"""The CSV row of an estimate (column ``t`` is its stamp [s])."""
CSV_NAME = "estimates.csv"
BAG_NAME = "estimates_bag"
BATCH = 64
"""Estimates (and messages) sent to the child at a time: one pickle and one pipe write per
batch instead of per estimate."""

Message = tuple[str, int, bytes]
"""A serialised output message to write as it is: (topic, receive time [ns], CDR bytes)."""


class ReplayFiles:
    """``estimates.csv`` and the output bag of one replay, written as the estimates come.

    Each estimate gives a CSV row (:data:`CSV_COLUMNS`, floats exactly, ``repr``) and its
    ``adhesion_limit`` and ``adhesion_estimate`` messages, stamped with the estimate's
    stamp; other messages (the ``/diagnostics`` reports) are written as given.
    """

    def __init__(self, out_dir: Path) -> None:
        from wheel_rail_adhesion.bag import messages as ros_messages

        self._rm = ros_messages
        out_dir.mkdir(parents=True, exist_ok=True)
        self._csv_file: TextIO = (out_dir / CSV_NAME).open("w", newline="", encoding="utf-8")
        self._csv = csv.writer(self._csv_file)
        self._csv.writerow(CSV_COLUMNS)
        try:
            self._bag = _OutputBag(out_dir / BAG_NAME)
        except BaseException:
            self._csv_file.close()
            raise

    def write(self, items: Sequence[AdhesionEstimate | Message]) -> None:
        """Write estimates and messages in the order given; then flush the CSV, so that a
        reader (or a killed replay) sees every row of the batch."""
        rm, bag, row = self._rm, self._bag, self._csv.writerow
        for item in items:
            if isinstance(item, AdhesionEstimate):
                row(_csv_row(item))
                stamp_ns = rm.seconds_to_nanoseconds(item.stamp)
                for topic, raw in rm.output_messages(item):
                    bag.write(topic, stamp_ns, raw)
            else:
                bag.write(*item)
        self._csv_file.flush()

    def close(self) -> None:
        try:
            self._bag.close()
        finally:
            self._csv_file.close()


class _OutputBag:
    """The output rosbag2 (MCAP, version 9) with the node's output topics."""

    def __init__(self, path: Path) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer

        from wheel_rail_adhesion.bag.messages import OUTPUT_TYPES, output_typestore

        if path.exists():  # rosbags never overwrites; a replay replaces its own output
            shutil.rmtree(path)
        self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        # Each connection stores its type's definition (the typestore's, for the typed
        # estimate the interface package's .msg): AnyReader and MCAP tools need nothing else.
        store = output_typestore()
        self._connections = {
            topic: self._writer.add_connection(_absolute(topic), msgtype, typestore=store)
            for topic, msgtype in OUTPUT_TYPES.items()
        }

    def write(self, topic: str, stamp_ns: int, raw: bytes) -> None:
        self._writer.write(self._connections[topic], stamp_ns, raw)

    def close(self) -> None:
        self._writer.close()


def _absolute(topic: str) -> str:
    return topic if topic.startswith("/") else f"/{topic}"


class BackgroundWriter:
    """:class:`ReplayFiles` in a child process (this interpreter running :func:`main`),
    fed pickled batches on its stdin; it answers on its stdout.

    Start it early — the child's imports then overlap with reading the recording — and
    :meth:`open` the output directory once the recording is known to be readable (a
    replay that cannot start writes nothing). :meth:`close` always: it waits until the
    files are closed and raises :class:`WriterError` if writing failed. The child runs in
    a session of its own, so a Ctrl-C at the terminal reaches only the replay.
    """

    def __init__(self) -> None:
        package_root = str(Path(__file__).resolve().parents[2])
        self._stderr = tempfile.TemporaryFile()  # noqa: SIM115 - open while the child lives
        self._process = subprocess.Popen(
            [sys.executable, "-c", _CHILD, package_root],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            start_new_session=True,
        )
        self._batch: list[AdhesionEstimate | Message] = []
        self._error: str | None = None
        self._opened = False
        self._closed = False

    def open(self, out_dir: Path) -> None:
        """Create ``out_dir`` and the files in it; WriterError if they cannot be made."""
        self._send(("open", str(out_dir)))
        self._opened = True
        self._receive("ready")

    def add(self, estimate: AdhesionEstimate) -> None:
        """Queue one estimate (CSV row and its two messages)."""
        self._batch.append(estimate)
        if len(self._batch) >= BATCH:
            self.flush()

    def message(self, topic: str, stamp_ns: int, raw: bytes) -> None:
        """Queue one serialised message, after the estimates queued before it."""
        self._batch.append((topic, stamp_ns, raw))

    def draw(self, path: Path, figure: ReplayFigure) -> None:
        """Have the child draw ``figure`` into ``path`` (:func:`~wheel_rail_adhesion.replay.
        plot.draw_replay`), after the estimates queued before; :meth:`close` waits for it."""
        self.flush()
        self._send(("draw", str(path), figure))

    def flush(self) -> None:
        """Send what is queued; WriterError if the child has stopped (it reported why)."""
        if self._process.poll() is not None:  # the child only stops early on a failure
            self._receive("error")
        if self._batch:
            batch, self._batch = self._batch, []
            self._send(("write", batch))

    def close(self) -> None:
        """Send the rest, close the files (also after an error) and stop the child;
        a second call does nothing."""
        if self._closed:
            return
        self._closed = True
        try:
            if self._error is None:
                if self._opened:
                    self.flush()
                self._send(("close",))
                self._receive("closed")
        finally:
            for pipe in (self._process.stdin, self._process.stdout):
                with contextlib.suppress(OSError):
                    if pipe is not None:
                        pipe.close()
            try:
                self._process.wait(timeout=30.0)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
            self._stderr.close()
        if self._error is not None:
            raise WriterError(self._error)

    def _send(self, request: tuple[Any, ...]) -> None:
        try:
            stdin = self._process.stdin
            assert stdin is not None  # opened with stdin=PIPE
            pickle.dump(request, stdin, protocol=pickle.HIGHEST_PROTOCOL)
            stdin.flush()
        except (BrokenPipeError, ConnectionResetError):
            self._receive("error")  # it stopped: read why

    def _receive(self, expected: str) -> None:
        """Read the child's answer; raise WriterError on its error (or any surprise)."""
        try:
            stdout = self._process.stdout
            assert stdout is not None  # opened with stdout=PIPE
            answer = pickle.load(stdout)
        except (EOFError, OSError, pickle.UnpicklingError):
            self._process.wait()
            reason = f"replay writer process stopped (exit code {self._process.returncode})"
            self._fail(f"{reason}: {last}" if (last := self._last_stderr_line()) else reason)
        if answer[0] == "error":
            self._fail(answer[1])
        if answer[0] != expected:
            self._fail(f"replay writer answered {answer[0]!r}, expected {expected!r}")

    def _last_stderr_line(self) -> str:
        self._stderr.seek(0)
        lines = self._stderr.read().decode(errors="replace").strip().splitlines()
        return lines[-1].strip() if lines else ""

    def _fail(self, reason: str) -> NoReturn:
        self._error = reason
        raise WriterError(reason)


def serve(requests: BinaryIO, answers: BinaryIO) -> None:
    """The child: open the files when told, write every batch, close on request, on an
    error (answered with its one-line reason) or when the replay's end of the pipe
    closes (the replay is gone: what was written is kept)."""
    files: ReplayFiles | None = None
    answer: tuple[str, ...] = ("closed",)
    try:
        while True:
            try:
                request = pickle.load(requests)
            except EOFError:
                break
            kind = request[0]
            if kind == "open":
                files = ReplayFiles(Path(request[1]))
                _answer(answers, ("ready",))
            elif kind == "write" and files is not None:
                files.write(request[1])
            elif kind == "draw":
                from wheel_rail_adhesion.replay.plot import draw_replay

                draw_replay(Path(request[1]), request[2])
            elif kind == "close":
                break
    except Exception as err:  # every failure goes back, as one line
        answer = ("error", f"writing the replay outputs failed: {type(err).__name__}: {err}")
    finally:
        if files is not None:
            try:
                files.close()
            except Exception as err:
                answer = ("error", f"closing the replay outputs failed: {err}")
    with contextlib.suppress(OSError):
        _answer(answers, answer)


def _answer(answers: BinaryIO, answer: tuple[str, ...]) -> None:
    pickle.dump(answer, answers, protocol=pickle.HIGHEST_PROTOCOL)
    answers.flush()


def _import_ahead() -> None:
    """Import what the files and the figure are written with (the message modules ~0.15 s,
    matplotlib ~0.5 s) before the first request: the replay imports its estimator and
    reads the recording meanwhile, and the figure is drawn at the end."""
    from wheel_rail_adhesion.bag import messages  # noqa: F401

    with contextlib.suppress(Exception):  # drawing imports it again and reports the failure
        import matplotlib.backends.backend_agg
        import matplotlib.figure  # noqa: F401


def main() -> NoReturn:
    """The child process: :func:`serve` on stdin and stdout (its imports done ahead:
    :func:`_import_ahead`), then exit at once — the files are closed and the answer is
    sent, and the interpreter's teardown of numpy and the message modules (~0.1 s) would
    only keep the replay waiting."""
    _import_ahead()
    serve(sys.stdin.buffer, sys.stdout.buffer)
    sys.stdout.flush()
    os._exit(0)


_CHILD = (
    "import sys; sys.path[0] = sys.argv[1]; "
    "from wheel_rail_adhesion.replay.writer import main; main()"
)
"""The child's program; its argument is the directory holding this package, which takes
the place of the working directory on the module path: the child imports the replay's own
copy of the package, whatever checkout it runs in."""
