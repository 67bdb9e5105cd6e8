"""The command line, run as a user runs it: ``python -m wheel_rail_adhesion ...``."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from wheel_rail_adhesion.cli.main import main

REPO = Path(__file__).resolve().parents[2]


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(
            p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p
        ),
    }
    return subprocess.run(
        [sys.executable, "-m", "wheel_rail_adhesion", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_curves_writes_both_files_with_the_right_columns(tmp_path: Path) -> None:
    out = tmp_path / "curves-200"
    result = _run("curves", "--case", "review-200", "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    with (out / "curves.csv").open() as stream:
        header = next(csv.reader(stream))
    assert header == ["creepage", "coulomb", "linear", "rational", "exponential"]
    assert (out / "curves.png").read_bytes()[:4] == b"\x89PNG"
    assert str(out / "curves.csv") in result.stdout


def test_unknown_case_exits_2_with_one_line(tmp_path: Path) -> None:
    result = _run("curves", "--case", "review-999", "--out", str(tmp_path), cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("wheel-rail-adhesion: error: ")
    assert "review-190" in lines[0] and "review-200" in lines[0]
    assert not (tmp_path / "curves.csv").exists()


def test_unwritable_output_is_a_one_line_user_error(tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    assert main(["curves", "--case", "review-190", "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("wheel-rail-adhesion: error: ")


@pytest.mark.parametrize(
    "argv", [[], ["curves"], ["curves", "--case", "review-190"], ["replay-everything"]]
)
def test_usage_errors_exit_2_with_one_line(argv: list[str], capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("wheel-rail-adhesion: error: ")


def test_help_exits_0(capsys) -> None:
    assert main(["--help"]) == 0
    assert "curves" in capsys.readouterr().out


# --- user errors and bugs ------------------------------------------------------------------


def _bug(*_args: object, **_kwargs: object) -> None:
    raise ValueError("a bug: not the user's")


def test_a_bug_inside_a_command_keeps_its_traceback(tmp_path: Path, monkeypatch) -> None:
    """A plain ValueError from inside a command is a bug: main lets it through."""
    from wheel_rail_adhesion.physics import review_case

    monkeypatch.setattr(review_case, "write_case_study", _bug)
    with pytest.raises(ValueError, match="a bug"):
        main(["curves", "--case", "review-190", "--out", str(tmp_path)])


def test_a_bug_prints_a_traceback_and_exits_1(tmp_path: Path) -> None:
    code = (
        "import sys\n"
        "from wheel_rail_adhesion.physics import review_case\n"
        "def bug(*a, **k):\n"
        "    raise KeyError('a bug')\n"
        "review_case.write_case_study = bug\n"
        "from wheel_rail_adhesion.cli.main import main\n"
        f"sys.exit(main(['curves', '--case', 'review-190', '--out', {str(tmp_path)!r}]))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 1
    assert "Traceback (most recent call last)" in result.stderr
    assert "KeyError: 'a bug'" in result.stderr
    assert "wheel-rail-adhesion: error:" not in result.stderr


def test_an_os_error_off_the_users_paths_keeps_its_traceback(tmp_path: Path, monkeypatch) -> None:
    from wheel_rail_adhesion.physics import review_case

    def internal(*_args: object, **_kwargs: object) -> None:
        raise FileNotFoundError(2, "No such file or directory", "/nonexistent-package-data/x")

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(review_case, "write_case_study", internal)
    with pytest.raises(FileNotFoundError):
        main(["curves", "--case", "review-190", "--out", str(tmp_path / "out")])


def test_an_os_error_on_the_users_path_is_one_line(tmp_path: Path, monkeypatch, capsys) -> None:
    from wheel_rail_adhesion.physics import review_case

    out = tmp_path / "out"

    def denied(*_args: object, **_kwargs: object) -> None:
        raise PermissionError(13, "Permission denied", str(out / "curves.csv"))

    monkeypatch.setattr(review_case, "write_case_study", denied)
    assert main(["curves", "--case", "review-190", "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("wheel-rail-adhesion: error: ") and "Permission denied" in line


def test_an_adhesion_error_is_one_line(tmp_path: Path, monkeypatch, capsys) -> None:
    from wheel_rail_adhesion.errors import ConfigurationError
    from wheel_rail_adhesion.physics import review_case

    def refused(*_args: object, **_kwargs: object) -> None:
        raise ConfigurationError("rig parameter wheel_radius must be positive")

    monkeypatch.setattr(review_case, "write_case_study", refused)
    assert main(["curves", "--case", "review-190", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        "wheel-rail-adhesion: error: rig parameter wheel_radius must be positive\n"
    )


def test_help_imports_no_command_dependency() -> None:
    """``--help`` loads the CLI modules and errors only: no numpy, matplotlib, dask, rosbags,
    rclpy, no other module of the package."""
    code = (
        "import sys\n"
        "from wheel_rail_adhesion.cli.main import main\n"
        "assert main(['--help']) == 0\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "{'numpy', 'scipy', 'matplotlib', 'dask', 'distributed', 'numba', 'rosbags', "
        "'rclpy', 'filterpy', 'yaml'})\n"
        "package = sorted(m for m in sys.modules if m.startswith('wheel_rail_adhesion.') "
        "and not m.startswith('wheel_rail_adhesion.cli'))\n"
        "print(heavy, package)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == "[] ['wheel_rail_adhesion.errors']"


def test_the_console_script_returns_main_s_status_and_skips_the_exit_collections() -> None:
    probe = (
        "import gc, sys\n"
        "sys.argv = ['wheel-rail-adhesion', 'no-such-command']\n"
        "from wheel_rail_adhesion.cli.main import console_script\n"
        "status = console_script()\n"
        "print(status, gc.get_freeze_count() > 0)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["2", "True"]
