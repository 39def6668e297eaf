"""EN 12299:2009 comfort indices from weighted accelerations (m/s²).

Mean comfort, standard method: N_MV = 6 sqrt(a_XP95² + a_YP95² + a_ZP95²), where a_XP95 is the
95th percentile of the consecutive 5-s r.m.s. values of the Wd-weighted x acceleration over a
5-minute period (y: Wd, z: Wb in the EN 12299 form). A record shorter than 5 minutes is
evaluated over the whole record and flagged ``short_record``. With several 5-minute periods the
index of each is returned, and ``n_mv`` is the largest of them. What lies after the last whole
period (the last 49.5 s of a 349.5-s ride), or after the last whole 5-s block of a short record,
is in no period: its length is ``unused_s``, so that a result can say so.

Continuous comfort: C_c(t) is the r.m.s. over the 5 s before t of one weighted axis, m/s²,
given here every ``hop_s``.
"""

from dataclasses import dataclass

import numpy as np

from ride_comfort_ros.comfort.errors import SignalShapeError

BLOCK_S = 5.0
PERIOD_S = 300.0
PERCENTILE = 95.0
N_MV_FACTOR = 6.0


@dataclass(frozen=True)
class MeanComfort:
    """N_MV of each 5-minute period, the largest one, whether the record was short, and the
    seconds at the record's end that are in no period (``unused_s``)."""

    n_mv: float | None
    n_mv_periods: list[float]
    short_record: bool
    unused_s: float = 0.0


def block_rms(aw: np.ndarray, sample_rate_hz: float, *, block_s: float = BLOCK_S) -> np.ndarray:
    """r.m.s. of consecutive, non-overlapping blocks of ``block_s`` seconds (incomplete last
    block dropped), m/s²."""
    data = np.asarray(aw, dtype=float)
    block = round(block_s * sample_rate_hz)
    n_blocks = data.size // block
    return rms_of_blocks(data[:n_blocks * block].reshape(n_blocks, block))


def rms_of_blocks(blocks: np.ndarray) -> np.ndarray:
    """r.m.s. of each row of ``blocks`` (n_blocks, block), m/s²."""
    # einsum reads each sample once and writes no temporary array
    return np.sqrt(np.einsum('ij,ij->i', blocks, blocks) / blocks.shape[1])


def n_mv_of_blocks(block_rms: np.ndarray) -> np.ndarray:
    """N_MV of groups of 5-s r.m.s. values: ``block_rms`` (..., 3, n_blocks) m/s² of Wd x, Wd y
    and Wb z gives N_MV (...,): 6 times the root-sum-square of the axes' 95th percentiles."""
    p95 = np.percentile(block_rms, PERCENTILE, axis=-1)
    return N_MV_FACTOR * np.sqrt(np.sum(p95 * p95, axis=-1))


def mean_comfort(ax_wd: np.ndarray, ay_wd: np.ndarray, az_wb: np.ndarray, sample_rate_hz: float
                 ) -> MeanComfort:
    """N_MV of weighted x (Wd), y (Wd), z (Wb EN 12299) accelerations, see module docstring."""
    axes = [np.asarray(a, dtype=float) for a in (ax_wd, ay_wd, az_wb)]
    if len({a.shape for a in axes}) != 1 or axes[0].ndim != 1:
        raise SignalShapeError('x, y, z weighted signals must be 1-D of equal length, got '
                               f'{[a.shape for a in axes]}')
    rms = np.array([block_rms(a, sample_rate_hz) for a in axes])  # (3, n_blocks)
    block_s = round(BLOCK_S * sample_rate_hz) / sample_rate_hz
    return mean_comfort_of_blocks(rms, block_s, axes[0].size / sample_rate_hz)


def mean_comfort_of_blocks(block_rms: np.ndarray, block_s: float, duration_s: float
                           ) -> MeanComfort:
    """N_MV of a record of ``duration_s`` from its consecutive 5-s r.m.s. values
    ``block_rms`` (3, n_blocks) m/s² (blocks of ``block_s``, the sample-rounded 5 s): per
    5-minute period, or over the whole record when it is shorter (module docstring)."""
    rms = np.asarray(block_rms, dtype=float)
    blocks_per_period = round(PERIOD_S / BLOCK_S)
    n_blocks = rms.shape[1]
    if n_blocks == 0:
        return MeanComfort(None, [], True, duration_s)
    short = n_blocks < blocks_per_period
    n_periods = max(1, n_blocks // blocks_per_period)
    period_blocks = n_blocks if short else blocks_per_period
    periods = rms[:, :n_periods * period_blocks].reshape(3, n_periods, period_blocks)
    values = n_mv_of_blocks(periods.transpose(1, 0, 2)).tolist()
    used_s = n_periods * period_blocks * block_s
    return MeanComfort(max(values), values, short, max(0.0, duration_s - used_s))


def continuous_comfort(aw: np.ndarray, sample_rate_hz: float, *, hop_s: float = 1.0
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Times t (s, end of each window) and C_c(t) (m/s²): 5-s r.m.s. every ``hop_s``."""
    data = np.asarray(aw, dtype=float)
    window = round(BLOCK_S * sample_rate_hz)
    hop = max(1, round(hop_s * sample_rate_hz))
    if data.size < window:
        return np.zeros(0), np.zeros(0)
    cumulative = np.concatenate([[0.0], np.cumsum(data * data)])
    ends = np.arange(window, data.size + 1, hop)
    values = np.sqrt(np.maximum(cumulative[ends] - cumulative[ends - window], 0.0) / window)
    return ends / sample_rate_hz, values
