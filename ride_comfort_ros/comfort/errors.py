"""Errors of the comfort core.

Every error is a ``RideComfortError`` (and a ``ValueError``), which the ``ride-comfort`` command
prints as one line; each
message says what was expected and what arrived.
"""

import numpy as np

from ride_comfort_ros.errors import RideComfortError


class ComfortError(RideComfortError, ValueError):
    """Base class of the comfort core's errors."""


class UnknownWeightingError(ComfortError):
    """A frequency weighting name that the core does not define."""


class SampleRateError(ComfortError):
    """A sample rate outside the range a digital design supports, or not a positive number."""


class SignalShapeError(ComfortError):
    """An array with the wrong shape, too few samples or non-finite values."""


class OptionError(ComfortError):
    """An evaluation option (preset, variant, window length) that is unknown or impossible."""


def non_finite_message(samples: np.ndarray) -> str:
    """What is wrong with a chunk (n, channels) whose computation turned non-finite: the
    first sample with a NaN or Inf, or else magnitudes too large to compute with."""
    bad = np.flatnonzero(~np.isfinite(samples).all(axis=1))
    if bad.size:
        return f'non-finite acceleration at sample {bad[0]} of the chunk'
    return (f'the chunk overflowed: it holds magnitudes up to {np.max(np.abs(samples)):.3g}, '
            f'far beyond any acceleration in m/s²')
