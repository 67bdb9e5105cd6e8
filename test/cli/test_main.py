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
