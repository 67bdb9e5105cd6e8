"""Align the three asynchronous input streams on the sensor clock.

Wheel speed, vehicle speed and brake torque arrive at different rates (e.g. 200 Hz,
100 Hz, 200 Hz), with jitter, gaps and occasional out-of-order or duplicated messages.
Their time is the message ``header.stamp``, never the arrival time. The aligner emits one
:class:`AlignedSample` per wheel-speed stamp, with the vehicle speed and brake torque
interpolated between their bracketing samples. When a channel has no sample after the
wheel-speed stamp yet, the aligner waits until the data clock (the newest stamp seen on any
channel) has passed the stamp by ``alignment_delay``, then holds the last value. A value
older than ``stale_timeout`` (or interpolated across a gap longer than it) is stale: the
sample is emitted flagged, so the estimator can say so instead of estimating on old data.

Everything depends on the stamps alone, so the live node and the offline replay produce
the same aligned samples from the same messages (robot_localization works the same way:
a time-ordered queue on ``header.stamp`` with sensor timeouts).
"""

from __future__ import annotations

import math
from bisect import bisect_left
from collections.abc import Sequence
from dataclasses import dataclass, field

from wheel_rail_adhesion.contract import RejectionReason
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    CHANNELS,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
)


@dataclass(frozen=True, slots=True)
class AlignedSample:
    """Wheel speed omega [rad/s], vehicle speed V [m/s] and brake torque T_b [N m] of one
    axle at ``stamp`` [s]; ``stale`` names the channels whose value is too old to use."""

    stamp: float
    axle: str
    wheel_speed: float
    vehicle_speed: float
    brake_torque: float
    stale: tuple[str, ...] = ()


@dataclass
class AlignerResult:
    """What one :meth:`InputAligner.add` produced: aligned samples, or why the input
    sample was rejected, and whether a backward time jump reset the aligner."""

    aligned: list[AlignedSample] | tuple[()] = field(default_factory=list)
    rejected: str | None = None
    reset: bool = False


_STALE_NAMES = {
    (False, False): (),
    (True, False): (VEHICLE_SPEED,),
    (False, True): (BRAKE_TORQUE,),
    (True, True): (VEHICLE_SPEED, BRAKE_TORQUE),
}
"""Stale channel names by (vehicle speed stale, brake torque stale)."""

_NOTHING = AlignerResult(aligned=())
"""The shared result of an accepted sample that completes nothing (an empty tuple: nothing
a caller could append to)."""

_HISTORY_BATCH = 64
"""History length at which a channel drops its old samples."""
MAX_HISTORY = 8192
"""Most samples one channel (of one axle) holds, whatever the others do [-]: 40 s at
200 Hz; past it the oldest quarter goes. Beyond the trimming by the data clock, the cap
that bounds memory against a flood of distinct stamps."""
TRIM_INTERVAL = 256
"""Samples taken between two trims of every channel by the data clock [-]."""
_RUN_CAP = 64
"""Longest remembered run of samples behind the clock [-] (a run confirms at 3)."""


class _Channel:
    """Time-sorted (stamp, value) history of one input channel."""

    __slots__ = ("stamps", "values")

    def __init__(self) -> None:
        self.stamps: list[float] = []
        self.values: list[float] = []

    def insert(self, stamp: float, value: float) -> bool:
        """Insert in stamp order; False for a duplicated stamp. Past MAX_HISTORY samples
        the oldest quarter is dropped."""
        if len(self.stamps) >= MAX_HISTORY:
            del self.stamps[: MAX_HISTORY // 4]
            del self.values[: MAX_HISTORY // 4]
        if not self.stamps or stamp > self.stamps[-1]:
            self.stamps.append(stamp)
            self.values.append(value)
            return True
        i = bisect_left(self.stamps, stamp)
        if i < len(self.stamps) and self.stamps[i] == stamp:
            return False
        self.stamps.insert(i, stamp)
        self.values.insert(i, value)
        return True

    def forget_before(self, stamp: float) -> None:
        """Drop history older than ``stamp``, keeping one sample at or before it (in
        batches: only once the history has grown past _HISTORY_BATCH samples)."""
        if len(self.stamps) < _HISTORY_BATCH:
            return
        i = bisect_left(self.stamps, stamp) - 1
        if i > 0:
            del self.stamps[:i]
            del self.values[:i]


BACKWARD_JUMP = 1.0
"""Default ``backward_jump`` [s]: samples this far behind the data clock may mean a
restarted clock."""
JUMP_CONFIRMATION = 3
"""Distinct samples in a row, stamps running forward, behind the data clock by more than
``backward_jump``, that confirm a restarted clock when they come from more than one channel
and from every channel live at the old clock."""


def default_backward_jump(stale_timeout: float, alignment_delay: float) -> float:
    """``backward_jump`` [s] of an aligner with this timing: BACKWARD_JUMP, or twice the
    oldest a used value can be (stale_timeout + alignment_delay) when that is longer, so
    every documented stale_timeout has a jump threshold above it."""
    return max(BACKWARD_JUMP, 2.0 * (stale_timeout + alignment_delay))


class InputAligner:
    """Per-axle alignment of wheel speed, vehicle speed and brake torque (see module doc).

    ``alignment_delay`` [s]: how long past a wheel-speed stamp to wait for a late channel.
    ``stale_timeout`` [s]: the oldest a held value, or the widest gap interpolated across,
    may be. ``backward_jump`` [s]: samples this much older than the data clock are taken
    as a restarted clock (a looping bag) once ``JUMP_CONFIRMATION`` distinct ones with
    forward-running stamps, from more than one channel and from each channel still live
    at the old clock, come in a row; others are refused
    as ``stale_stamp``, so neither one badly stamped message, nor a flood of one stale
    message, nor one channel lagging far behind the others can wipe the state. None means
    :func:`default_backward_jump` of the timing.

    Memory is bounded whatever a channel does: every TRIM_INTERVAL samples each channel
    drops what lies before ``clock - backward_jump`` (keeping the one sample that brackets
    it: nothing older can be asked for, an older wheel-speed sample is refused), so a dead
    sensor holds back no other channel's history; MAX_HISTORY caps each channel.

    A sample tries to release waiting wheel-speed samples of its own axle only, unless it
    is a vehicle speed (every axle waits on it) or the data clock has passed
    ``_next_release``: a lower bound on when any other axle's oldest waiting sample is
    released by waiting alone (its stamp + ``alignment_delay``). So the work per sample
    does not grow with the number of axles; what is emitted is the same.
    """

    def __init__(
        self,
        axles: Sequence[str],
        *,
        alignment_delay: float = 0.15,
        stale_timeout: float = 0.3,
        backward_jump: float | None = None,
    ) -> None:
        if not axles:
            raise ValueError("the aligner needs at least one axle name")
        if backward_jump is None:
            backward_jump = default_backward_jump(stale_timeout, alignment_delay)
        if alignment_delay < 0.0 or stale_timeout <= 0.0 or backward_jump <= stale_timeout:
            raise ValueError(
                "need alignment_delay >= 0, stale_timeout > 0, backward_jump > stale_timeout"
            )
        self.axles = tuple(axles)
        self.alignment_delay = alignment_delay
        self.stale_timeout = stale_timeout
        self.backward_jump = backward_jump
        self.reset()

    def reset(self) -> None:
        """Forget all history (after a backward time jump)."""
        self.clock = -math.inf
        self._vehicle = _Channel()
        self._torque = {a: _Channel() for a in self.axles}
        self._pending = {a: _Channel() for a in self.axles}
        self._last_emitted = dict.fromkeys(self.axles, -math.inf)
        self._backward_run: list[tuple[str, str | None, float]] = []
        self._until_trim = TRIM_INTERVAL
        self._next_release = -math.inf

    def last_wheel_speed_stamp(self, axle: str) -> float:
        """Stamp [s] of the newest wheel-speed sample emitted or pending for ``axle``."""
        pending = self._pending[axle].stamps
        return pending[-1] if pending else self._last_emitted[axle]

    def add(self, sample: Sample) -> AlignerResult:
        """Take one sample; return the aligned samples it completes, or why it was refused."""
        reason = self._validate(sample)
        if reason is not None:
            return AlignerResult(rejected=reason)
        reset = False
        if sample.stamp < self.clock - self.backward_jump:
            if not self._continues_restart(sample):
                return AlignerResult(rejected=RejectionReason.STALE_STAMP)
            self.reset()
            reset = True
        elif self._backward_run:
            self._backward_run = []
        if not self._insert(sample):
            return AlignerResult(rejected=RejectionReason.DUPLICATE_STAMP)
        if sample.stamp > self.clock:
            self.clock = sample.stamp
        self._until_trim -= 1
        if self._until_trim <= 0:
            self._trim()
        aligned: list[AlignedSample] = []
        if sample.channel == VEHICLE_SPEED or not self.clock < self._next_release:
            self._next_release = math.inf  # every waiting axle is tried: _emit lowers it
            for axle, pending in self._pending.items():
                if pending.stamps:
                    aligned += self._emit(axle)
        elif self._pending[sample.axle].stamps:  # type: ignore[index]
            aligned = self._emit(sample.axle)  # type: ignore[arg-type]
        return AlignerResult(aligned, reset=reset) if aligned or reset else _NOTHING

    def _continues_restart(self, sample: Sample) -> bool:
        """Whether ``sample``, far behind the data clock, confirms a restarted clock: the
        JUMP_CONFIRMATION-th in a row of distinct samples whose stamps run forward, from
        more than one channel and from every channel still live at the old clock. Neither
        a flood of one stale message, nor the backlog of one lagging channel (its samples
        come between the others' current ones), nor two channels delivered late while the
        third runs on does."""
        key = (sample.channel, sample.axle, sample.stamp)
        run = self._backward_run
        if run and key != run[-1] and sample.stamp >= run[-1][2]:
            run.append(key)
            if len(run) > _RUN_CAP:
                del run[: len(run) - _RUN_CAP]
        else:
            self._backward_run = run = [key]
        if len(run) < JUMP_CONFIRMATION:
            return False
        channels = {k[0] for k in run}
        return len(channels) > 1 and channels >= self._live_channels()

    def _live_channels(self) -> set[str]:
        """The channels heard from within ``stale_timeout`` of the data clock: a restarted
        clock restarts every one of them, while a channel that keeps arriving at the old
        clock shows that the others are only delivered late (a consumer's backlog)."""
        horizon = self.clock - self.stale_timeout
        live = set()
        if self._vehicle.stamps and self._vehicle.stamps[-1] >= horizon:
            live.add(VEHICLE_SPEED)
        if any(c.stamps and c.stamps[-1] >= horizon for c in self._torque.values()):
            live.add(BRAKE_TORQUE)
        if any(self.last_wheel_speed_stamp(a) >= horizon for a in self.axles):
            live.add(WHEEL_SPEED)
        return live

    def flush(self) -> list[AlignedSample]:
        """Emit everything still pending (end of a recording), holding the last values."""
        out: list[AlignedSample] = []
        self._next_release = math.inf
        for axle in self.axles:
            out.extend(self._emit(axle, final=True))
        return out

    # -- internals ------------------------------------------------------------------
    def _trim(self) -> None:
        """Drop every channel's history before ``clock - backward_jump`` (see class doc)."""
        self._until_trim = TRIM_INTERVAL
        horizon = self.clock - self.backward_jump
        for channel in (self._vehicle, *self._torque.values()):
            channel.forget_before(horizon)

    def _validate(self, sample: Sample) -> str | None:
        if sample.channel not in CHANNELS:
            return RejectionReason.UNKNOWN_CHANNEL
        if not (math.isfinite(sample.stamp) and math.isfinite(sample.value)):
            return RejectionReason.NON_FINITE
        if sample.channel != VEHICLE_SPEED and sample.axle not in self._pending:
            return RejectionReason.UNKNOWN_AXLE
        axle = sample.axle
        if sample.channel == WHEEL_SPEED and axle and sample.stamp <= self._last_emitted[axle]:
            backward = sample.stamp < self.clock - self.backward_jump
            return None if backward else RejectionReason.OUT_OF_ORDER
        return None

    def _insert(self, sample: Sample) -> bool:
        if sample.channel == VEHICLE_SPEED:
            return self._vehicle.insert(sample.stamp, sample.value)
        if sample.channel == BRAKE_TORQUE:
            return self._torque[sample.axle].insert(sample.stamp, sample.value)  # type: ignore[index]
        return self._pending[sample.axle].insert(sample.stamp, sample.value)  # type: ignore[index]

    def _emit(self, axle: str, *, final: bool = False) -> list[AlignedSample]:
        pending = self._pending[axle]
        torque = self._torque[axle]
        out: list[AlignedSample] = []
        while pending.stamps:
            t = pending.stamps[0]
            v = self._value_at(self._vehicle, t, final)
            if v is None:  # vehicle speed (the slower channel) first: it waits most often
                break
            tb = self._value_at(torque, t, final)
            if tb is None:
                break
            stale = _STALE_NAMES[v[1], tb[1]]
            out.append(AlignedSample(t, axle, pending.values[0], v[0], tb[0], stale))
            del pending.stamps[0]
            del pending.values[0]
            self._last_emitted[axle] = t
        if pending.stamps:
            self._next_release = min(self._next_release, pending.stamps[0] + self.alignment_delay)
        if out:
            horizon = out[-1].stamp - self.stale_timeout - self.alignment_delay
            torque.forget_before(horizon)
            if len(self._vehicle.stamps) >= _HISTORY_BATCH:
                oldest = min(self.last_wheel_speed_stamp(a) for a in self.axles)
                self._vehicle.forget_before(oldest - self.stale_timeout - self.alignment_delay)
        return out

    def _value_at(self, channel: _Channel, t: float, final: bool) -> tuple[float, bool] | None:
        """(value, stale) of ``channel`` at ``t``, or None to wait for more data (unless
        ``final``: no more data will come)."""
        stamps, values = channel.stamps, channel.values
        i = bisect_left(stamps, t)
        if i < len(stamps) and stamps[i] == t:
            return values[i], False
        if i == len(stamps):  # nothing after t yet
            if not final and self.clock < t + self.alignment_delay:
                return None
            if i == 0:
                return math.nan, True
            return values[i - 1], t - stamps[i - 1] > self.stale_timeout
        if i == 0:  # only later samples: hold the first one backwards
            return values[0], stamps[0] - t > self.stale_timeout
        t0, t1 = stamps[i - 1], stamps[i]
        w = (t - t0) / (t1 - t0)
        return values[i - 1] + w * (values[i] - values[i - 1]), t1 - t0 > self.stale_timeout
