"""The package's exceptions."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from wheel_rail_adhesion.bag.reader import Recording


class RecordingError(Exception):
    """A recording cannot be read: the message names the path and the problem."""


class IncompleteRecordingError(RecordingError):
    """The storage file is damaged; ``recording`` holds what was read before the damage."""

    def __init__(self, message: str, *, recording: Recording) -> None:
        super().__init__(message)
        self.recording = recording


class MessageError(ValueError):
    """An input message that cannot become samples; the text is a one-line reason."""


class TuneError(Exception):
    """The tuning cannot run or was interrupted; the message says why in one line."""
