"""The package's exceptions: one base, :class:`AdhesionError`, and a class per kind of
trouble, each also derived from the built-in exception it refines (a
:class:`ConfigurationError` is a ``ValueError``, a :class:`WriterError` an ``OSError``), so
callers may catch either the package's errors as a whole or the built-in kind.

An ``AdhesionError`` is a problem of the input — a recording, a params file, a name or a
value given on the command line — or of the outputs' files, and its message says in one
line what is wrong and where; the command line prints it as
``wheel-rail-adhesion: error: <message>`` (exit status 2). Any other exception is a bug
and keeps its traceback.

The classes are importable from here and from the modules that raise them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from wheel_rail_adhesion.bag.reader import Recording
    from wheel_rail_adhesion.replay.run import ReplaySummary

__all__ = [
    "AdhesionError",
    "ConfigurationError",
    "IncompleteRecordingError",
    "IncompleteReplayError",
    "MessageError",
    "NodeConfigurationError",
    "OutputExistsError",
    "ParamsFileError",
    "RecordingError",
    "ReplayError",
    "TuneError",
    "UsageError",
    "WriterError",
]


class AdhesionError(Exception):
    """Base of the package's errors: a problem of the input or the outputs' files, told in
    one line (what and where)."""


class UsageError(AdhesionError, ValueError):
    """A name or value given by the caller that the package does not know or allow (an
    unknown case study, a malformed ``--set``, a count below 1)."""


class ConfigurationError(AdhesionError, ValueError):
    """A configuration the estimator or simulator cannot run with: an unknown friction law,
    effect, key or scenario field, a value out of its range, a missing rig key."""


class ParamsFileError(ConfigurationError):
    """A ROS 2 params file that cannot be read or does not have the expected shape."""


class NodeConfigurationError(ConfigurationError):
    """The node's parameters cannot configure the estimator (the node exits with status 2)."""


class RecordingError(AdhesionError, ValueError):
    """A recording cannot be read: the message names the path and the problem."""


class IncompleteRecordingError(RecordingError):
    """The storage file is damaged; ``recording`` holds what was read before the damage."""

    def __init__(self, message: str, *, recording: Recording) -> None:
        super().__init__(message)
        self.recording = recording


class MessageError(AdhesionError, ValueError):
    """An input message that cannot become samples; the text is a one-line reason."""


class ReplayError(AdhesionError, RuntimeError):
    """The replay cannot run or was stopped; the message is one line saying why."""


class IncompleteReplayError(ReplayError):
    """The recording is damaged: its readable part was replayed and written (``summary``)."""

    def __init__(self, message: str, *, summary: ReplaySummary) -> None:
        super().__init__(message)
        self.summary = summary


class TuneError(AdhesionError, RuntimeError):
    """The tuning cannot run or was interrupted; the message says why in one line."""


class WriterError(AdhesionError, OSError):
    """Writing an output file failed; the message says which and why."""


class OutputExistsError(AdhesionError, FileExistsError):
    """An output that must be new (a recording folder) exists already."""
