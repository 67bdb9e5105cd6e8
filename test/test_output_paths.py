"""No command replaces an input or a path it did not write (issue 17): every output path of
replay, analyze, tune, curves and simulate, through the command line (one-line error, exit
2, the input intact)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from conftest import BAGS

from wheel_rail_adhesion.cli.main import main
from wheel_rail_adhesion.errors import OutputExistsError
from wheel_rail_adhesion.output_paths import MARKER_NAME, claim_outputs

RECORDING = BAGS / "rig_dry_120kmh"


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture
def recording(tmp_path: Path) -> Path:
    """A copy of a bundled recording, to be misused as an output directory's content."""
    copy = tmp_path / "recording"
    shutil.copytree(RECORDING, copy)
    return copy


def refused(argv: list[str], capsys: pytest.CaptureFixture[str], what: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and what in err, err


# -- claim_outputs ------------------------------------------------------------------------
def test_own_outputs_are_replaced_foreign_ones_refused(tmp_path: Path) -> None:
    out = tmp_path / "out"
    claim_outputs(out, ["a.csv"])
    (out / "a.csv").write_text("first run")
    claim_outputs(out, ["a.csv", "b.png"])  # its own: may be replaced
    assert (out / MARKER_NAME).read_text().split() == ["a.csv", "b.png"]
    (out / "mine.csv").write_text("the user's")
    with pytest.raises(OutputExistsError, match=r"mine\.csv: exists and was not written"):
        claim_outputs(out, ["mine.csv"])
    assert (out / "mine.csv").read_text() == "the user's"


def test_an_output_never_is_contains_or_lies_in_an_input(tmp_path: Path) -> None:
    bag = tmp_path / "out" / "estimates_bag"
    bag.mkdir(parents=True)
    with pytest.raises(OutputExistsError, match="would replace the input"):
        claim_outputs(tmp_path / "out", ["estimates_bag"], inputs=[bag])
    with pytest.raises(OutputExistsError, match="would replace the input"):
        claim_outputs(tmp_path, ["out"], inputs=[bag])  # the output contains the input
    with pytest.raises(OutputExistsError, match="inside the input"):
        claim_outputs(bag / "sub", ["x.csv"], inputs=[bag])
    params = tmp_path / "p" / "model.yaml"
    params.parent.mkdir()
    params.write_text("a: 1\n")
    with pytest.raises(OutputExistsError, match="would replace the input"):
        claim_outputs(params.parent, ["model.yaml"], inputs=[params, None])
    assert bag.is_dir() and params.read_text() == "a: 1\n"


# -- every command ------------------------------------------------------------------------
def test_replay_into_the_folder_holding_its_input_keeps_the_input(
    tmp_path: Path, recording: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    bag = out / "estimates_bag"
    shutil.move(recording, bag)  # the input recording is DIR/estimates_bag
    before = snapshot(bag)
    refused(["replay", str(bag), "--out", str(out)], capsys, "would replace the input")
    assert snapshot(bag) == before


def test_replay_replaces_no_foreign_output(
    tmp_path: Path, recording: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "estimates.csv").write_text("someone's table\n")
    refused(["replay", str(recording), "--out", str(out)], capsys, "was not written by")
    assert (out / "estimates.csv").read_text() == "someone's table\n"
    refused(["replay", str(recording), "--out", str(recording / "out")], capsys, "inside the input")
    params = out / "replay.png"  # a params file where the plot would go
    shutil.copy(recording / "rig.yaml", params)
    (out / "estimates.csv").unlink()
    refused(
        ["replay", str(recording), "--params", str(params), "--out", str(out)],
        capsys,
        "would replace the input",
    )


def test_analyze_keeps_its_params_file_and_foreign_files(
    tmp_path: Path, recording: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "analysis"
    out.mkdir()
    model = out / "model.yaml"
    shutil.copy(recording / "rig.yaml", model)
    before = model.read_bytes()
    argv = ["analyze", str(recording), "--law", "polach_exponential", "--out", str(out)]
    refused([*argv, "--params", str(model)], capsys, "would replace the input")
    refused(argv, capsys, "model.yaml: exists and was not written by")
    assert model.read_bytes() == before
    refused(
        ["analyze", str(recording), "--law", "polach_exponential", "--out", str(recording)],
        capsys,
        "inside the input",
    )


def test_tune_keeps_foreign_files(
    tmp_path: Path, recording: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "tune"
    out.mkdir()
    (out / "tuned.yaml").write_text("mine: 1\n")
    refused(["tune", str(recording), "--out", str(out)], capsys, "was not written by")
    assert (out / "tuned.yaml").read_text() == "mine: 1\n"
    refused(["tune", str(recording), "--out", str(recording)], capsys, "inside the input")


def test_curves_keeps_foreign_files_and_replaces_its_own(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "curves"
    assert main(["curves", "--case", "review-190", "--out", str(out)]) == 0
    assert (
        main(["curves", "--case", "review-190", "--out", str(out)]) == 0
    )  # its own outputs: replaced
    capsys.readouterr()
    other = tmp_path / "other"
    other.mkdir()
    (other / "curves.png").write_bytes(b"a photo")
    refused(["curves", "--case", "review-190", "--out", str(other)], capsys, "was not written by")
    assert (other / "curves.png").read_bytes() == b"a photo"


def test_simulate_never_writes_over_an_existing_folder(
    recording: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = snapshot(recording)
    refused(["simulate", "sweep_dry_120", "--out", str(recording)], capsys, "exists already")
    assert snapshot(recording) == before
