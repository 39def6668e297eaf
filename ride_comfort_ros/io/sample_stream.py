"""From stamped samples, as a sensor or a bag delivers them, to a uniformly sampled stream.

Comfort filters need a fixed sample rate; real streams have jitter, lost messages, duplicates,
samples out of order, NaN, and now and then a change of rate. :class:`StampedSampleConditioner`
sits between the two. It is ROS-free (the evaluator node and the offline bag path share it) and
keeps its state explicitly, so pushing samples one by one or in batches gives the same output.

What it does with each kind of input (each one is counted in :class:`StreamCounters`):

- non-finite values (NaN, Inf): the sample is dropped (``non_finite``);
- values beyond the sensor's plausible range (``max_abs_value``, e.g. 1000 m/s² for an
  accelerometer): the sample is dropped (``implausible``) before it can reach a filter, where
  one 1e300 would overflow the state and spoil every later sample;
- a stamp equal to the last accepted one: dropped as a duplicate (``duplicates``);
- a stamp before the last accepted one: dropped as out of order (``out_of_order``);
- jitter: a sample is put on the next slot of the uniform grid when its stamp is within half a
  period of it, so stamps that wobble do not shift the signal;
- a short gap (up to ``max_fill_s``): the missing slots are filled by linear interpolation
  (``filled_samples``, ``gaps``), so the filters keep their state;
- a long gap or a change of rate: the stream is cut (``breaks``) and restarts on the new timing;
  the consumer restarts its filters there, since no honest value exists for the hole;
- saturation: a sample that repeats, for the third time or more in a row, the largest magnitude
  its channel has reached is counted as clipped (``clipped``). It is kept (dropping it would
  make a hole), but a clipped stream under-reads its vibration, and the counter says so.

The sample rate is not a parameter by default: it is estimated from the median spacing of the
first ``rate_estimation_samples`` stamps, and checked all along.
"""

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ride_comfort_ros.comfort.errors import OptionError


@dataclass
class StreamCounters:
    """How many samples went where; all counts are of samples unless named otherwise."""

    received: int = 0
    used: int = 0
    non_finite: int = 0
    implausible: int = 0
    duplicates: int = 0
    out_of_order: int = 0
    filled_samples: int = 0
    gaps: int = 0
    breaks: int = 0
    rate_changes: int = 0
    clipped: int = 0
    refused_blocks: int = 0
    refused_samples: int = 0

    @property
    def dropped(self) -> int:
        return self.non_finite + self.implausible + self.duplicates + self.out_of_order

    def as_dict(self) -> dict[str, int]:
        values = {name: getattr(self, name) for name in self.__dataclass_fields__}
        values['dropped'] = self.dropped
        return values


@dataclass
class UniformBlock:
    """Consecutive samples on one uniform grid: ``t0_s + k / sample_rate_hz``.

    ``starts_segment`` is true for the first block after a start, a long gap or a rate change:
    the consumer must reset its filters before using it.
    """

    t0_s: float
    sample_rate_hz: float
    values: np.ndarray
    starts_segment: bool
    reason: str = ''

    @property
    def times_s(self) -> np.ndarray:
        return self.t0_s + np.arange(len(self.values)) / self.sample_rate_hz


@dataclass
class _Timing:
    """The grid the stream is on: its rate and the last slot used."""

    sample_rate_hz: float
    last_stamp_s: float
    last_slot_time_s: float
    last_values: np.ndarray


class _ClipDetector:
    """Flags samples that sit, three or more in a row, at the largest magnitude their channel
    has reached so far (a channel that has not moved yet is constant, not clipped; a range
    within round-off of its values, as a simulated ride at rest has, is no movement)."""

    RUN = 3
    ROUND_OFF_RANGE = 1e-9  # relative range below which a channel counts as constant

    def __init__(self, n_channels: int):
        self.peak = np.zeros(n_channels)
        self.last = np.full(n_channels, np.nan)
        self.run = np.zeros(n_channels, dtype=int)
        self.low = np.full(n_channels, np.inf)
        self.high = np.full(n_channels, -np.inf)

    def flags(self, samples: np.ndarray) -> np.ndarray:
        """One flag per row of ``samples`` (n, n_channels), state carried to the next call."""
        if len(samples) == 0:
            return np.zeros(0, dtype=bool)
        index = np.arange(len(samples))[:, None]
        previous = np.vstack([self.last, samples[:-1]])
        differs = samples != previous
        # Length of the run of equal values ending at each row, the carried run included.
        last_change = np.maximum.accumulate(np.where(differs, index, -1), axis=0)
        run = np.where(last_change >= 0, index - last_change + 1, self.run + index + 1)
        peak = np.maximum(self.peak, np.maximum.accumulate(np.abs(samples), axis=0))
        low = np.minimum(self.low, np.minimum.accumulate(samples, axis=0))
        high = np.maximum(self.high, np.maximum.accumulate(samples, axis=0))
        moved = (high - low) > self.ROUND_OFF_RANGE * np.maximum(np.abs(high), np.abs(low))
        at_peak = (np.abs(samples) == peak) & (peak > 0.0) & moved
        self.last, self.run = samples[-1].copy(), run[-1].copy()
        self.peak, self.low, self.high = peak[-1].copy(), low[-1].copy(), high[-1].copy()
        return np.any(at_peak & (run >= self.RUN), axis=1)


def count_clipped(values) -> int:
    """Samples of a whole record (n, channels) that :class:`StampedSampleConditioner` would
    count as clipped."""
    data = np.asarray(values, dtype=float)
    data = data.reshape(len(data), -1)
    return int(np.sum(_ClipDetector(data.shape[1]).flags(data)))


@dataclass
class _Run:
    """Rows gathered during one push that lie on one grid, before they become a block."""

    t0_s: float = 0.0
    sample_rate_hz: float = 0.0
    starts_segment: bool = False
    reason: str = ''
    rows: list = field(default_factory=list)

    def start(self, t0_s, sample_rate_hz, *, starts_segment, reason=''):
        self.t0_s, self.sample_rate_hz = t0_s, sample_rate_hz
        self.starts_segment, self.reason = starts_segment, reason

    def close_into(self, blocks: list) -> None:
        if self.rows:
            blocks.append(UniformBlock(
                t0_s=self.t0_s, sample_rate_hz=self.sample_rate_hz, values=np.array(self.rows),
                starts_segment=self.starts_segment, reason=self.reason))
            self.rows = []


@dataclass
class StampedSampleConditioner:
    """Turns stamped samples into :class:`UniformBlock` s, counting every irregularity.

    Parameters
    ----------
    n_channels : int
        Values per sample (3 for an accelerometer).
    rate_estimation_samples : int
        Stamps used to estimate the rate at the start of each segment.
    max_fill_s : float
        Longest gap, s, filled by interpolation; a longer one cuts the stream.
    rate_tolerance : float
        Relative change of the median sample spacing that counts as a change of rate. The
        median of 32 spacings moves by about 5 % of a period under extreme jitter (stamps
        uniformly within +-0.3 periods), so 25 % never fires on jitter, and rates that change
        in practice change by factors (100 -> 200 Hz).
    nominal_rate_hz : float or None
        A known rate, Hz; skips the estimate (stamps are still checked against it).
    max_abs_value : float
        Largest plausible magnitude of a value (unit of the values); a sample with a value
        beyond it is dropped and counted as ``implausible``. Default: no limit.
    """

    n_channels: int = 3
    rate_estimation_samples: int = 32
    max_fill_s: float = 0.25
    rate_tolerance: float = 0.25
    nominal_rate_hz: float | None = None
    max_abs_value: float = np.inf
    counters: StreamCounters = field(default_factory=StreamCounters)

    def __post_init__(self):
        if self.n_channels < 1:
            raise OptionError(f'n_channels must be >= 1, got {self.n_channels}')
        if self.rate_estimation_samples < 3:
            raise OptionError(
                f'rate_estimation_samples must be >= 3, got {self.rate_estimation_samples}')
        if not self.max_fill_s >= 0.0:
            raise OptionError(f'max_fill_s must be >= 0 s, got {self.max_fill_s}')
        if self.nominal_rate_hz is not None and not self.nominal_rate_hz > 0.0:
            raise OptionError(f'nominal_rate_hz must be > 0 Hz, got {self.nominal_rate_hz}')
        if not self.max_abs_value > 0.0:
            raise OptionError(f'max_abs_value must be > 0, got {self.max_abs_value}')
        self._pending: list[tuple[float, np.ndarray]] = []  # stamps waiting for a rate
        self._timing: _Timing | None = None
        self._recent_spacings: deque[float] = deque(maxlen=self.rate_estimation_samples)
        self._pending_reason = 'start'
        self._clip = _ClipDetector(self.n_channels)

    @property
    def sample_rate_hz(self) -> float | None:
        """The rate of the current segment, Hz, or None while it is being estimated."""
        return None if self._timing is None else self._timing.sample_rate_hz

    @property
    def awaiting_rate(self) -> int:
        """Samples taken in and held while the rate of a new segment is being estimated (they
        come out once ``rate_estimation_samples`` stamps are in)."""
        return len(self._pending)

    def push(self, stamps_s, values) -> list[UniformBlock]:
        """Take samples in arrival order; return the uniform blocks that are complete.

        Parameters
        ----------
        stamps_s : array_like, shape (n,)
            Sample times, s.
        values : array_like, shape (n, n_channels)
            Sample values (any unit; they are passed through unchanged).
        """
        stamps = np.atleast_1d(np.asarray(stamps_s, dtype=float))
        samples = np.asarray(values, dtype=float).reshape(len(stamps), self.n_channels)
        regular = self._regular_batch(stamps, samples)
        if regular is not None:
            return [regular]
        blocks: list[UniformBlock] = []
        run = _Run()
        for stamp, sample in zip(stamps, samples, strict=True):
            for event in self._accept(float(stamp), sample):
                if event[0] == 'segment':
                    run.close_into(blocks)
                    _kind, t0, reason, rows = event
                    run.start(t0, self._timing.sample_rate_hz, starts_segment=True, reason=reason)
                elif not run.rows:
                    _kind, t0, rows = event
                    run.start(t0, self._timing.sample_rate_hz, starts_segment=False)
                else:
                    rows = event[2]
                run.rows.extend(rows)
        run.close_into(blocks)
        return blocks

    def _regular_batch(self, stamps: np.ndarray, samples: np.ndarray) -> UniformBlock | None:
        """The whole batch as one block when nothing in it needs the per-sample path.

        That is the common case (a healthy sensor): a known rate, a full window of recent
        spacings, every value finite, every stamp after the last one, within the rate
        tolerance of the period and less than 1.5 periods past its slot. Then the per-sample
        path would place every sample on the next slot and never see a change of rate (the
        recent median cannot leave the band when only spacings inside it come in), so
        doing it at once gives the same blocks and counters.
        """
        timing = self._timing
        if (timing is None or len(stamps) == 0
                or len(self._recent_spacings) < self._recent_spacings.maxlen):
            return None
        # abs <= limit is false for NaN too: one comparison checks both
        if not (np.all(np.abs(samples) <= self.max_abs_value) and np.all(np.isfinite(samples))
                and np.all(np.isfinite(stamps))):
            return None
        period = 1.0 / timing.sample_rate_hz
        spacings = np.diff(stamps, prepend=timing.last_stamp_s)
        if np.any(spacings <= 0.0) or np.any(
                np.abs(spacings - period) > self.rate_tolerance * period):
            return None
        slots_before = timing.last_slot_time_s + np.arange(len(stamps)) * period
        if np.any(stamps - slots_before >= 1.5 * period):
            return None
        self.counters.received += len(stamps)
        self.counters.used += len(stamps)
        self.counters.clipped += int(np.sum(self._clip.flags(samples)))
        self._recent_spacings.extend(spacings.tolist())
        block = UniformBlock(t0_s=timing.last_slot_time_s + period,
                             sample_rate_hz=timing.sample_rate_hz, values=samples.copy(),
                             starts_segment=False)
        timing.last_slot_time_s += len(stamps) * period
        timing.last_stamp_s = float(stamps[-1])
        timing.last_values = samples[-1].copy()
        return block

    def _accept(self, stamp: float, sample: np.ndarray):
        """Yield ('segment', t0, reason, rows) or ('rows', t_first, rows) events."""
        counters = self.counters
        counters.received += 1
        if not np.all(np.isfinite(sample)) or not np.isfinite(stamp):
            counters.non_finite += 1
            return
        if np.any(np.abs(sample) > self.max_abs_value):
            counters.implausible += 1
            return
        if self._clip.flags(sample[None, :])[0]:
            counters.clipped += 1
        last_stamp = self._last_stamp()
        if last_stamp is not None and stamp <= last_stamp:
            if stamp == last_stamp:
                counters.duplicates += 1
            else:
                counters.out_of_order += 1
            return
        if self._timing is None:
            yield from self._collect_for_rate(stamp, sample)
            return
        yield from self._place_on_grid(stamp, sample)

    def _last_stamp(self) -> float | None:
        if self._timing is not None:
            return self._timing.last_stamp_s
        return self._pending[-1][0] if self._pending else None

    def _collect_for_rate(self, stamp: float, sample: np.ndarray):
        self._pending.append((stamp, sample.copy()))
        if self.nominal_rate_hz is None and len(self._pending) < self.rate_estimation_samples:
            return
        stamps = np.array([pending_stamp for pending_stamp, _ in self._pending])
        if self.nominal_rate_hz is not None:
            rate = float(self.nominal_rate_hz)
        else:
            rate = _estimate_rate(stamps)
        pending, self._pending = self._pending, []
        first_stamp, first_sample = pending[0]
        self._timing = _Timing(rate, first_stamp, first_stamp, first_sample)
        self._recent_spacings.clear()
        self.counters.used += 1
        yield ('segment', first_stamp, self._pending_reason, [first_sample])
        for later_stamp, later_sample in pending[1:]:
            if self._timing is None:  # a gap among them restarted the stream: collect anew
                yield from self._collect_for_rate(later_stamp, later_sample)
            else:
                yield from self._place_on_grid(later_stamp, later_sample)

    def _place_on_grid(self, stamp: float, sample: np.ndarray):
        timing = self._timing
        period = 1.0 / timing.sample_rate_hz
        spacing = stamp - timing.last_stamp_s
        self._recent_spacings.append(spacing)
        if self._rate_has_changed(period):
            yield from self._restart(stamp, sample, 'rate change')
            self.counters.rate_changes += 1
            return
        slots_ahead = max(1, round((stamp - timing.last_slot_time_s) / period))
        missing = slots_ahead - 1
        if missing * period > self.max_fill_s:
            yield from self._restart(stamp, sample, f'gap of {spacing:.3f} s')
            self.counters.gaps += 1
            return
        rows = []
        if missing:
            self.counters.gaps += 1
            self.counters.filled_samples += missing
            weights = np.arange(1, missing + 1) / slots_ahead
            rows.extend(timing.last_values + np.outer(weights, sample - timing.last_values))
        rows.append(sample.copy())
        first_time = timing.last_slot_time_s + period
        timing.last_slot_time_s += slots_ahead * period
        timing.last_stamp_s = stamp
        timing.last_values = sample.copy()
        self.counters.used += 1
        yield ('rows', first_time, rows)

    def _rate_has_changed(self, period: float) -> bool:
        if len(self._recent_spacings) < self._recent_spacings.maxlen:
            return False
        median_spacing = float(np.median(self._recent_spacings))
        return abs(median_spacing - period) > self.rate_tolerance * period

    def _restart(self, stamp: float, sample: np.ndarray, reason: str):
        """Cut the stream here and estimate the timing anew from this sample on."""
        self.counters.breaks += 1
        self._timing = None
        self._recent_spacings.clear()
        self._pending_reason = reason
        yield from self._collect_for_rate(stamp, sample)


def _estimate_rate(stamps: np.ndarray) -> float:
    """Rate from stamps that may jitter and miss samples, Hz.

    The median spacing gives a rough period robust to lost samples; with it each stamp gets
    its slot number, and a straight-line fit of stamp against slot gives the period with the
    jitter averaged out (its error falls as n^-1.5, against n^0 for the median).
    """
    rough_period = float(np.median(np.diff(stamps)))
    slots = np.round((stamps - stamps[0]) / rough_period)
    period = np.polyfit(slots, stamps, 1)[0]
    return 1.0 / float(period)
