"""Physical quantities: numbers with units, checked by dimension.

A quantity is written ``<number> <unit>`` (``2.7 m``, ``0.20 m/s``, ``22.5 deg``); the checker
converts it to SI (metres, m/s, radians, seconds) and rejects a unit of the wrong dimension —
a length where a speed is expected — naming the units that would be valid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

UNITS: dict[str, tuple[str, float]] = {
    "m": ("length", 1.0),
    "cm": ("length", 0.01),
    "mm": ("length", 0.001),
    "m/s": ("speed", 1.0),
    "cm/s": ("speed", 0.01),
    "deg": ("angle", math.pi / 180.0),
    "rad": ("angle", 1.0),
    "rad/s": ("angular speed", 1.0),
    "m/s2": ("acceleration", 1.0),
    "s": ("time", 1.0),
    "ms": ("time", 0.001),
}
"""unit → (dimension, factor to SI)."""


def units_of(dimension: str) -> list[str]:
    return [u for u, (d, _) in UNITS.items() if d == dimension]


@dataclass(frozen=True)
class Quantity:
    """A value in SI units of ``dimension`` (``"number"`` for a plain number)."""

    value: float
    dimension: str
    unit: str | None = None

    def __str__(self) -> str:
        if self.unit is None:
            return f"{self.value:g}"
        factor = UNITS[self.unit][1]
        return f"{self.value / factor:g} {self.unit}"
