"""Acceleration units at the edge: records in g or mg (phone apps, some loggers) to m/s².

Everything inside the package is in m/s². A record in another unit is converted once, where it
enters (:func:`to_mps2`), by a named factor. A record in the wrong unit is recognised by its
gravity: an accelerometer at rest or riding measures a specific force whose mean is gravity,
9.81 m/s². A mean magnitude about 1 is a record in g, about 1000 one in mg
(:func:`unit_mismatch`); left unconverted, either gives comfort values off by a factor of 9.81
(or 1000) and no error.
"""

import numpy as np

from ride_comfort_ros.constants import STANDARD_GRAVITY_MPS2
from ride_comfort_ros.errors import RideComfortError

# The factor that turns a value in each unit into m/s².
MPS2_PER_UNIT = {'m/s2': 1.0, 'g': STANDARD_GRAVITY_MPS2, 'mg': STANDARD_GRAVITY_MPS2 / 1000.0}
ACCEL_UNITS = tuple(MPS2_PER_UNIT)

# Mean specific-force magnitudes, in the record's own numbers, that betray a unit: gravity
# within a factor of two of 1 (g) or 1000 (mg). A record in m/s² with gravity has about 9.81
# (the vertical motion of a ride averages out), one without gravity about 0: neither band
# holds them.
UNIT_BANDS = {'g': (0.5, 2.0), 'mg': (500.0, 2000.0)}


class AccelerationUnitError(RideComfortError, ValueError):
    """A record whose gravity says it is not in the unit it was read as."""


def to_mps2(values, unit: str) -> np.ndarray:
    """``values`` in ``unit`` (one of :data:`ACCEL_UNITS`) as a new float array in m/s²."""
    if unit not in MPS2_PER_UNIT:
        raise AccelerationUnitError(
            f'acceleration unit must be one of {list(ACCEL_UNITS)}, got {unit!r}')
    return np.asarray(values, dtype=float) * MPS2_PER_UNIT[unit]


def mean_gravity(accel_mps2) -> float:
    """Magnitude of the mean specific-force vector of (n, 3) samples (non-finite rows left
    out); NaN when no row is finite."""
    data = np.asarray(accel_mps2, dtype=float).reshape(-1, 3)
    with np.errstate(over='ignore', invalid='ignore'):
        all_finite = bool(np.isfinite(np.sum(data)))  # one pass, no copy, in the usual case
    finite = data if all_finite else data[np.isfinite(data).all(axis=1)]
    if not len(finite):
        return float('nan')
    # A corrupt 1e300 makes the norm overflow to inf, which is in no unit's band: the check
    # of plausible values, after this one, names it.
    with np.errstate(over='ignore', invalid='ignore'):
        return float(np.linalg.norm(finite.mean(axis=0)))


def unit_mismatch(accel_mps2) -> str | None:
    """The unit (``'g'`` or ``'mg'``) that samples read as m/s² look like they are in, from
    their mean gravity; None when they look like m/s²."""
    gravity = mean_gravity(accel_mps2)
    for unit, (low, high) in UNIT_BANDS.items():
        if low <= gravity <= high:
            return unit
    return None


def unit_mismatch_message(accel_mps2, *, hint: str) -> str | None:
    """One line saying that the samples look like another unit, with ``hint`` ("pass --units
    g"), or None when they look like m/s². ``hint`` may contain ``{unit}``."""
    unit = unit_mismatch(accel_mps2)
    if unit is None:
        return None
    return (f'the mean gravity of the record is {mean_gravity(accel_mps2):.4g} "m/s²", not '
            f'about {STANDARD_GRAVITY_MPS2:.2f}: it looks like a record in {unit}; '
            + hint.format(unit=unit))
