"""The package's exceptions: one base, each class also the built-in it refines."""

from __future__ import annotations

import inspect

import pytest

from wheel_rail_adhesion import errors
from wheel_rail_adhesion.errors import AdhesionError

BUILT_IN = {
    "UsageError": ValueError,
    "ConfigurationError": ValueError,
    "ParamsFileError": ValueError,
    "NodeConfigurationError": ValueError,
    "RecordingError": ValueError,
    "IncompleteRecordingError": ValueError,
    "MessageError": ValueError,
    "ReplayError": RuntimeError,
    "IncompleteReplayError": RuntimeError,
    "TuneError": RuntimeError,
    "WriterError": OSError,
    "OutputExistsError": FileExistsError,
}


def _classes() -> dict[str, type]:
    return {
        name: cls
        for name, cls in inspect.getmembers(errors, inspect.isclass)
        if cls.__module__ == errors.__name__
    }


def test_all_lists_every_error_class() -> None:
    assert sorted(errors.__all__) == sorted(_classes())


@pytest.mark.parametrize("name", sorted(BUILT_IN))
def test_each_error_is_an_adhesion_error_and_its_built_in(name: str) -> None:
    cls = getattr(errors, name)
    assert issubclass(cls, AdhesionError)
    assert issubclass(cls, BUILT_IN[name])


def test_every_class_but_the_base_has_a_built_in() -> None:
    assert set(_classes()) - {"AdhesionError"} == set(BUILT_IN)


def test_the_names_stay_importable_where_they_are_raised() -> None:
    from wheel_rail_adhesion.bag.reader import IncompleteRecordingError, RecordingError
    from wheel_rail_adhesion.config.rig_sheet import ParamsFileError
    from wheel_rail_adhesion.replay.run import IncompleteReplayError, ReplayError
    from wheel_rail_adhesion.replay.writer import WriterError
    from wheel_rail_adhesion.tuning.tune import TuneError

    assert RecordingError is errors.RecordingError
    assert IncompleteRecordingError is errors.IncompleteRecordingError
    assert ParamsFileError is errors.ParamsFileError
    assert (
        ReplayError is errors.ReplayError and IncompleteReplayError is errors.IncompleteReplayError
    )
    assert WriterError is errors.WriterError
    assert TuneError is errors.TuneError


def test_cli_has_no_command_error() -> None:
    from wheel_rail_adhesion.cli import main

    assert not hasattr(main, "CommandError")
