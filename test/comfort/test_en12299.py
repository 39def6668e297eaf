"""EN 12299 mean and continuous comfort against closed forms."""

import numpy as np
import pytest

from ride_comfort_ros.comfort import en12299
from ride_comfort_ros.comfort.errors import SignalShapeError

FS = 100.0


def _sine(amplitude: float, duration_s: float, f_hz: float = 2.0) -> np.ndarray:
    t = np.arange(int(duration_s * FS)) / FS
    return amplitude * np.sin(2 * np.pi * f_hz * t)


def test_mean_comfort_of_steady_sines_is_six_times_the_root_sum_square():
    n_x, n_y, n_z = (_sine(a, 300.0) for a in (0.1, 0.2, 0.3))
    result = en12299.mean_comfort(n_x, n_y, n_z, FS)
    # every 5-s r.m.s. is A/√2, so is its 95th percentile
    expected = 6 * np.sqrt((0.1**2 + 0.2**2 + 0.3**2) / 2)
    assert result.n_mv == pytest.approx(expected, rel=1e-9)
    assert not result.short_record and len(result.n_mv_periods) == 1


def test_short_record_is_evaluated_whole_and_flagged():
    result = en12299.mean_comfort(*(_sine(0.2, 60.0) for _ in range(3)), FS)
    assert result.short_record
    assert result.n_mv == pytest.approx(6 * np.sqrt(3 * 0.02), rel=1e-9)


def test_each_five_minute_period_gets_its_own_index():
    quiet, rough = _sine(0.1, 300.0), _sine(0.4, 300.0)
    x = np.concatenate([quiet, rough])
    result = en12299.mean_comfort(x, x, x, FS)
    assert result.n_mv_periods == pytest.approx([6 * np.sqrt(3 * 0.005), 6 * np.sqrt(3 * 0.08)])
    assert result.n_mv == pytest.approx(max(result.n_mv_periods))


def test_percentile_ignores_one_short_burst():
    x = _sine(0.1, 300.0)
    x[1000:1500] *= 20  # one 5-s block of 60
    p95 = en12299.mean_comfort(x, x * 0, x * 0, FS).n_mv / 6
    assert p95 == pytest.approx(0.1 / np.sqrt(2), rel=1e-6)


def test_continuous_comfort_is_the_five_second_rms():
    x = np.concatenate([_sine(0.2, 10.0), _sine(0.6, 10.0)])
    t, cc = en12299.continuous_comfort(x, FS)
    assert t[0] == pytest.approx(5.0)
    assert cc[0] == pytest.approx(0.2 / np.sqrt(2), rel=1e-9)
    assert cc[-1] == pytest.approx(0.6 / np.sqrt(2), rel=1e-9)


def test_unequal_axes_are_refused():
    with pytest.raises(SignalShapeError, match='equal length'):
        en12299.mean_comfort(np.zeros(10), np.zeros(11), np.zeros(10), FS)


@pytest.mark.parametrize(('duration_s', 'unused_s'), [
    (349.5, 49.5),   # one 300-s period; 45 s of whole blocks and 4.5 s of a block left over
    (600.0, 0.0),    # two whole periods
    (62.3, 2.3),     # short: whole, but for the last incomplete 5-s block
    (3.0, 3.0),      # not one block
])
def test_the_seconds_in_no_period_are_reported(duration_s, unused_s):
    signal = _sine(0.2, duration_s)
    result = en12299.mean_comfort(signal, signal, signal, FS)
    assert result.unused_s == pytest.approx(unused_s, abs=0.5 / FS)


def test_evaluate_says_which_part_of_a_long_ride_n_mv_leaves_out():
    from ride_comfort_ros.cli.evaluate import format_table
    from ride_comfort_ros.comfort.evaluate import evaluate_record
    n = round(349.5 * FS)
    rng = np.random.default_rng(1)
    accel = rng.normal(0.0, 0.2, size=(n, 3)) + np.array([0.0, 0.0, 9.81])
    result = evaluate_record(accel, FS)
    assert result.en12299.n_mv_unused_s == pytest.approx(49.5, abs=1e-9)
    assert 'the last 49.5 s are in no 5-min period' in format_table(result)
