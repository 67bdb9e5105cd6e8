"""Runs of messages of one layout, read as arrays.

A rig publishes one message layout per topic — the same frame_id, the same axle names, the
same array lengths — so its messages differ only in ``header.stamp`` and the float64
values. :func:`read_run` takes the messages of one topic whose bytes equal the first one's
everywhere else (:class:`~wheel_rail_adhesion.bag.cdr.Layout`: same length, same bytes
outside the stamp and the float64 arrays) and reads their fields at once with numpy: the
same integers and the same float64 bits as :mod:`~wheel_rail_adhesion.bag.cdr` reads one
message at a time, and stamps through the same float arithmetic as
:func:`~wheel_rail_adhesion.estimation.samples.seconds_of` (the int seconds plus the
nanoseconds times 1e-9, in IEEE double). The messages that differ are left for the
message-by-message path.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.bag.cdr import CdrLayoutError, Layout


@dataclass(frozen=True)
class Run:
    """The messages of one layout: their positions in the input [-], ``header.stamp`` [s],
    the float64 values (one row per message, one column per entry) and the layout's
    JointState names (empty for a TwistStamped)."""

    indices: NDArray[np.int64]
    stamps: NDArray[np.float64]
    values: NDArray[np.float64]
    names: tuple[str, ...]


def read_run(raws: Sequence[bytes], layout_of: Callable[[bytes], Layout]) -> Run | None:
    """The messages of ``raws`` that share the layout of the first (``layout_of``, e.g.
    :func:`~wheel_rail_adhesion.bag.cdr.joint_state_layout`), read as arrays; None when
    there are none or the first is not of the layout ``layout_of`` reads (it raises
    CdrLayoutError)."""
    if not raws:
        return None
    try:
        layout = layout_of(raws[0])
    except CdrLayoutError:
        return None
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
    indices = np.flatnonzero(lengths == layout.length)
    joined = b"".join([raws[i] for i in indices.tolist()])
    block = np.frombuffer(joined, dtype=np.uint8).reshape(len(indices), layout.length)
    fixed = np.ones(layout.length, dtype=bool)
    for start, end in layout.variable:
        fixed[start:end] = False
    same = (block[:, fixed] == block[0, fixed]).all(axis=1)
    indices, block = indices[same], block[same]
    sec = _column(block, layout.stamp, 4).view("<i4")[:, 0]
    nanosec = _column(block, layout.stamp + 4, 4).view("<u4")[:, 0]
    stamps = sec.astype(np.float64) + nanosec.astype(np.float64) * 1e-9
    values = _column(block, layout.values, 8 * layout.count).view("<f8")
    return Run(indices, stamps, values, layout.names)


def _column(block: NDArray[np.uint8], offset: int, size: int) -> NDArray[np.uint8]:
    """Bytes [offset, offset + size) of every row, contiguous (to be viewed as numbers)."""
    return np.ascontiguousarray(block[:, offset : offset + size])
