"""Outputs never replace what the tool did not write: one check for every command that
writes into an output directory (replay, analyze, tune, curves; simulate refuses any
existing recording folder itself).

Before writing, a command claims its output names in the directory (:func:`claim_outputs`):

- no output may be, contain or lie inside one of the command's inputs (the recording
  folder, the params files): ``replay BAG --out DIR`` with BAG = ``DIR/estimates_bag``
  would otherwise delete the recording it reads;
- an output that exists already is replaced only if this tool wrote it: the directory's
  :data:`MARKER_NAME` file lists the names it wrote there. Anything else of that name (a
  user's file, a recording) is refused, never deleted.

A refusal is an :class:`~wheel_rail_adhesion.errors.OutputExistsError`: one line, exit 2.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from wheel_rail_adhesion.errors import OutputExistsError, WriterError

MARKER_NAME = ".wheel-rail-adhesion-outputs"
"""File in an output directory listing, one a line, the outputs this tool wrote there."""


def claim_outputs(
    out_dir: Path | str,
    names: Iterable[str],
    *,
    inputs: Iterable[Path | str | None] = (),
    what: str = "outputs",
) -> Path:
    """Check that writing ``names`` into ``out_dir`` replaces nothing this tool did not
    write and touches none of ``inputs`` (None entries are skipped); then create
    ``out_dir`` and record the names in its marker. Returns ``out_dir`` as a Path.

    Raises:
        OutputExistsError: an output would be, contain or lie inside an input, or would
            replace a file or folder this tool did not write, or ``out_dir`` is a file.
        WriterError: ``out_dir`` or its marker cannot be made ("writing the ``what``
            failed").
    """
    out_dir = Path(out_dir)
    names = list(names)
    targets = {name: (out_dir / name).resolve() for name in names}
    for given in inputs:
        if given is None:
            continue
        source = Path(given).resolve()
        for name, target in targets.items():
            if target == source or source.is_relative_to(target):
                raise OutputExistsError(
                    f"{out_dir / name}: would replace the input {given}; "
                    "choose another output directory"
                )
            if target.is_relative_to(source) and source.is_dir():
                raise OutputExistsError(
                    f"{out_dir / name}: inside the input {given}; "
                    "choose an output directory outside it"
                )
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputExistsError(f"{out_dir}: exists and is not a directory")
    written = _written(out_dir)
    for name in names:
        path = out_dir / name
        if (path.exists() or path.is_symlink()) and name not in written:
            raise OutputExistsError(
                f"{path}: exists and was not written by wheel-rail-adhesion; "
                "move it away or choose another output directory"
            )
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        marker = out_dir / MARKER_NAME
        marker.write_text("".join(f"{n}\n" for n in sorted(written | set(names))), "utf-8")
    except OSError as err:
        raise WriterError(f"writing the {what} failed: {type(err).__name__}: {err}") from None
    return out_dir


def _written(out_dir: Path) -> set[str]:
    """The names the marker of ``out_dir`` lists (none when it has no marker)."""
    marker = out_dir / MARKER_NAME
    if not marker.is_file():
        return set()
    try:
        text = marker.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return set()
    return {line.strip() for line in text.splitlines() if line.strip()}
