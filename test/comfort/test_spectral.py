"""The vectorised spectral core (many points, both Sperling directions at once) against
evaluate_spectra and wz_from_psd one spectrum at a time, and closed forms."""

import numpy as np
import pytest

from ride_comfort_ros.comfort import sperling
from ride_comfort_ros.comfort.errors import OptionError, SignalShapeError
from ride_comfort_ros.comfort.evaluate import EvaluationOptions, evaluate_spectra
from ride_comfort_ros.comfort.spectral import spectral_values
from ride_comfort_ros.comfort.weighting import analog_power_gain


def _resonances(f, rng, count):
    """``count`` PSDs (x, y, z) of lightly damped resonators at random frequencies."""
    spectra = np.empty((count, 3, f.size))
    for index in np.ndindex(count, 3):
        centre, ratio = rng.uniform(0.8, 25.0), rng.uniform(0.01, 0.3)
        spectra[index] = 0.05 * centre**4 / ((centre**2 - f**2) ** 2
                                             + (2 * ratio * centre * f) ** 2)
    return spectra


@pytest.mark.parametrize('variant', ['continuous', 'study', 'b_filter'])
def test_every_point_gets_what_evaluate_spectra_gives_it(variant):
    rng = np.random.default_rng(11)
    f = np.geomspace(0.1, 100.0, 1500)
    spectra = _resonances(f, rng, 4)
    options = EvaluationOptions(sperling_variant=variant, weighting_x='Wc')
    values = spectral_values(f, spectra, options=options)
    for point, psd in enumerate(spectra):
        alone = evaluate_spectra(f, dict(zip('xyz', psd, strict=True)), options=options)
        # the same operations on the same numbers: equal to the last bit (a design study's
        # values are analyze's, whatever the number of points evaluated together)
        aw = [alone.iso2631.x.aw, alone.iso2631.y.aw, alone.iso2631.z.aw]
        assert values.aw[point].tolist() == aw
        assert values.av[point] == alone.iso2631.av
        assert values.sperling[point].tolist() == [alone.sperling.vertical,
                                                   alone.sperling.lateral]
        assert values.rms[point].tolist() == [float(np.sqrt(np.trapezoid(axis, f)))
                                              for axis in psd]


def test_a_white_spectrum_gives_the_band_integrals():
    # G0 on 0.1-100 Hz: r.m.s.² = G0 (100 - 0.1) exactly for the trapezoid; a_w² the
    # integral of G0 |W|² (here on a grid fine enough for the trapezoid to be 1e-7 off)
    f = np.linspace(0.1, 100.0, 200_001)
    g0 = 0.03
    values = spectral_values(f, np.full((1, 3, f.size), g0))
    np.testing.assert_allclose(values.rms[0], np.sqrt(g0 * 99.9), rtol=1e-12)
    fine = np.linspace(0.1, 100.0, 2_000_001)
    for axis, name in enumerate(('Wd', 'Wd', 'Wk')):
        expected = np.sqrt(g0 * np.trapezoid(analog_power_gain(name, fine), fine))
        assert values.aw[0, axis] == pytest.approx(expected, rel=1e-7)


def test_spectral_values_refuses_bad_shapes_and_values():
    f = np.linspace(0.0, 50.0, 11)
    with pytest.raises(SignalShapeError, match=r'\(n_points, 3, 11\)'):
        spectral_values(f, np.ones((3, f.size)))
    with pytest.raises(SignalShapeError, match='finite'):
        spectral_values(f, np.full((1, 3, f.size), -1.0))
    with pytest.raises(SignalShapeError, match='increasing'):
        spectral_values(f[::-1], np.ones((1, 3, f.size)))


@pytest.mark.parametrize('variant', ['continuous', 'study', 'b_filter'])
@pytest.mark.parametrize('statistics', ['gaussian', 'deterministic'])
def test_the_columns_are_each_wz_from_psd(variant, statistics):
    rng = np.random.default_rng(5)
    f = np.geomspace(0.2, 60.0, 900)
    columns = _resonances(f, rng, 2).reshape(6, f.size).T
    directions = ('vertical', 'lateral', 'lateral', 'vertical', 'vertical', 'lateral')
    got = sperling.wz_from_psd_columns(f, columns, directions, variant=variant,
                                       statistics=statistics)
    expected = [sperling.wz_from_psd(f, columns[:, k], d, variant=variant,
                                     statistics=statistics)
                for k, d in enumerate(directions)]
    assert got.tolist() == expected     # every column computed as if alone: to the last bit


def test_a_kept_plan_gives_each_spectrum_its_own_value():
    # the grid's plan is kept between calls: a second spectrum on the grid must not see the
    # first, and a finer grid gets a plan of its own (the value converges, test_sperling)
    f = np.linspace(0.0, 40.0, 4001)
    first = 1e-3 / (1.0 + (f - 3.0) ** 2)
    second = 1e-3 / (1.0 + (f - 12.0) ** 2)
    a = sperling.wz_from_psd(f, first, 'vertical', variant='continuous')
    b = sperling.wz_from_psd(f, second, 'vertical', variant='continuous')
    assert a != b
    assert sperling.wz_from_psd(f, first, 'vertical', variant='continuous') == a
    finer = np.linspace(0.0, 40.0, 8001)
    assert sperling.wz_from_psd(finer, 1e-3 / (1.0 + (finer - 3.0) ** 2), 'vertical',
                                variant='continuous') == pytest.approx(a, rel=1e-6)


def test_the_columns_refuse_a_direction_count_that_does_not_match():
    f = np.linspace(0.0, 40.0, 101)
    with pytest.raises(OptionError, match=r'one per column \(2\)'):
        sperling.wz_from_psd_columns(f, np.ones((f.size, 2)), ('vertical',),
                                     variant='continuous')
    with pytest.raises(OptionError, match='vertical'):
        sperling.wz_from_psd_columns(f, np.ones((f.size, 1)), ('up',), variant='continuous')
    with pytest.raises(SignalShapeError, match=r'\(n, m\)'):
        sperling.wz_from_psd_columns(f, np.ones(f.size), ('vertical',), variant='continuous')
    assert np.all(sperling.wz_from_psd_columns([100.0, 150.0], np.ones((2, 2)),
                                               ('vertical', 'lateral'),
                                               variant='continuous') == 0.0)
