"""Named, bounded physical parameters and their unbounded filter coordinates.

Friction laws, creep-force reduction factors and (later) model effects all carry a few
parameters with a unit and physical bounds. The estimator tracks them in unbounded
coordinates so that a Gaussian step can never leave the physical range: a parameter with
two finite bounds uses a scaled logistic map, one with only a lower bound an exponential
map, and a free parameter the identity.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class Parameter:
    """One physical parameter: name, unit, default and closed physical bounds."""

    name: str
    unit: str
    default: float
    lower: float
    upper: float
    description: str = ""

    def __post_init__(self) -> None:
        if not self.lower < self.upper:
            raise ValueError(f"parameter {self.name}: lower bound must be below upper bound")
        if not self.lower <= self.default <= self.upper:
            raise ValueError(f"parameter {self.name}: default {self.default} outside bounds")

    def check(self, value: ArrayLike) -> None:
        """Raise ValueError when ``value`` is not finite or lies outside the bounds."""
        v = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"parameter {self.name} must be finite, got {value!r}")
        if np.any(v < self.lower) or np.any(v > self.upper):
            raise ValueError(
                f"parameter {self.name} = {value!r} {self.unit} outside "
                f"[{self.lower}, {self.upper}]"
            )

    def to_unbounded(self, value: ArrayLike) -> NDArray[np.float64]:
        """Map a physical value to the filter's unbounded coordinate."""
        v = np.asarray(value, dtype=float)
        lo, hi = self.lower, self.upper
        if np.isfinite(lo) and np.isfinite(hi):
            p = np.clip((v - lo) / (hi - lo), 1e-12, 1.0 - 1e-12)
            return np.log(p / (1.0 - p))
        if np.isfinite(lo):
            return np.log(np.maximum(v - lo, 1e-300))
        return v

    def from_unbounded(self, u: ArrayLike) -> NDArray[np.float64]:
        """Inverse of :meth:`to_unbounded`; the result always lies inside the bounds."""
        x = np.asarray(u, dtype=float)
        lo, hi = self.lower, self.upper
        if np.isfinite(lo) and np.isfinite(hi):
            return lo + (hi - lo) / (1.0 + np.exp(-np.clip(x, -700.0, 700.0)))
        if np.isfinite(lo):
            return lo + np.exp(np.minimum(x, 700.0))
        return x


def parameter(default: float, unit: str, lower: float, upper: float, description: str = "") -> Any:
    """A dataclass field that carries its :class:`Parameter` description as metadata."""
    return field(
        default=default,
        metadata={"parameter": (unit, lower, upper, description)},
    )


def describe_fields(cls: type) -> tuple[Parameter, ...]:
    """The :class:`Parameter` descriptions of a dataclass built with :func:`parameter`."""
    out = []
    for f in cls.__dataclass_fields__.values():  # type: ignore[attr-defined]
        meta = f.metadata.get("parameter")
        if meta is not None:
            unit, lower, upper, description = meta
            out.append(Parameter(f.name, unit, f.default, lower, upper, description))
    return tuple(out)
