"""The comfort values of many spectra on one frequency grid at once.

The formulas of :func:`~ride_comfort_ros.comfort.evaluate.evaluate_spectra` for the numbers a
design comparison reads, vectorised over measurement points: per point and axis
a_w = sqrt(∫ |W(f)|² G(f) df) and the unweighted r.m.s. sqrt(∫ G df) (trapezoid on the grid),
a_v, and Sperling's Wz vertical (from z) and lateral (from y) by
:func:`~ride_comfort_ros.comfort.sperling.wz_from_psd_columns`.

Each value is the one ``evaluate_spectra`` gives the same spectrum, to the last bit: a_w and
r.m.s. by its trapezoid, the weightings' |W|² kept per grid (a design study evaluates
hundreds of designs on one grid), the Wz of all columns in one call whose every column is
computed as if alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ride_comfort_ros.comfort import metrics, sperling
from ride_comfort_ros.comfort.errors import SignalShapeError
from ride_comfort_ros.comfort.grid_cache import KeptPerGrid
from ride_comfort_ros.comfort.options import EvaluationOptions
from ride_comfort_ros.comfort.weighting import analog_power_gain

# Gains kept (least recently used out first): one entry per grid and weightings, 3 rows of
# n_f floats.
_GAINS = KeptPerGrid(32)


@dataclass(frozen=True)
class SpectralValues:
    """Per point (rows, in the order of the spectra given): ``aw`` (n, 3) m/s², x, y, z
    weighted by the options' weightings; ``av`` (n,) m/s²; ``rms`` (n, 3) m/s² unweighted;
    ``sperling`` (n, 2), Wz vertical and lateral (dimensionless)."""

    aw: np.ndarray
    av: np.ndarray
    rms: np.ndarray
    sperling: np.ndarray


def spectral_values(f_hz: ArrayLike, psd: ArrayLike, *,
                    options: EvaluationOptions | None = None) -> SpectralValues:
    """a_w, a_v, r.m.s. and Sperling Wz of every point's one-sided PSDs.

    Parameters
    ----------
    f_hz : array_like, shape (n_f,)
        Increasing frequencies, Hz, >= 0.
    psd : array_like, shape (n_points, 3, n_f)
        One-sided PSD of x, y, z of each point, (m/s²)²/Hz, finite and >= 0.
    options : EvaluationOptions, optional
        The weightings, k factors and Sperling variant (default as ``evaluate_spectra``).
    """
    options = options or EvaluationOptions()
    f = np.asarray(f_hz, dtype=float)
    spectra = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0) or f[0] < 0:
        raise SignalShapeError(f'frequencies must be increasing, ≥ 0 and of shape (n ≥ 2,), got '
                               f'shape {f.shape}')
    if spectra.ndim != 3 or spectra.shape[1:] != (3, f.size):
        raise SignalShapeError(f'PSD must have shape (n_points, 3, {f.size}) [x, y, z], got '
                               f'{spectra.shape}')
    if not np.all(np.isfinite(spectra)) or np.any(spectra < 0):
        raise SignalShapeError('PSD must be finite and ≥ 0')
    # a_w and r.m.s. by evaluate_spectra's trapezoid; along the last, contiguous axis numpy
    # sums each spectrum as it sums one alone (pairwise), so that every value is
    # evaluate_spectra's to the last bit (tested)
    spectra = np.ascontiguousarray(spectra)
    aw = np.sqrt(np.trapezoid(spectra * _power_gains(f, options.weightings), f, axis=-1))
    rms = np.sqrt(np.trapezoid(spectra, f, axis=-1))
    av = metrics.vibration_total_values(aw, metrics.k_preset(options.k_preset).k)
    # Wz vertical from z, lateral from y, of every point in one call
    columns = np.concatenate([spectra[:, 2], spectra[:, 1]]).T
    directions = ('vertical',) * len(spectra) + ('lateral',) * len(spectra)
    wz = sperling.wz_from_psd_columns(f, columns, directions,
                                      variant=options.sperling_variant)
    return SpectralValues(aw=aw, av=av, rms=rms,
                          sperling=wz.reshape(2, len(spectra)).T)


def _power_gains(f: np.ndarray, weightings: tuple[str, str, str]) -> np.ndarray:
    """|W|² of each axis's weighting on the grid ``f``, (3, n_f) (kept per grid and
    weightings)."""
    def make() -> np.ndarray:
        gains = np.stack([analog_power_gain(name, f) for name in weightings])
        gains.flags.writeable = False
        return gains

    return _GAINS.get(f, tuple(weightings), make)
