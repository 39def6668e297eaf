"""Frequency-domain analysis against closed forms and a second method."""

import copy

import numpy as np
import pytest

from ride_comfort_ros.analysis import (
    AnalysisError,
    analyze,
    frequency_response,
    output_names,
    response_psd,
)
from ride_comfort_ros.comfort.results import result_to_json
from ride_comfort_ros.comfort.weighting import analog_response
from ride_comfort_ros.roughness.spectra import load_profile
from ride_comfort_ros.vehicles import load_vehicle

M_S, M_U, K_S, C_S, K_T, C_T = 250.0, 35.0, 16000.0, 1000.0, 160000.0, 50.0

QUARTER_CAR = {
    'version': 1, 'name': 'quarter_car', 'kind': 'road', 'default_point': 'body',
    'bodies': {'body': {'mass': M_S, 'cg': [0, 0, 0.5], 'dofs': ['z']},
               'wheel': {'mass': M_U, 'cg': [0, 0, 0.3], 'dofs': ['z']}},
    'contacts': {'road': {'x': 0.0, 'y': 0.0}},
    'connections': {
        'suspension': {'direction': [0, 0, 1], 'stiffness': K_S, 'damping': C_S,
                       'elements': [['body', 'wheel', [0, 0, 0.4]]]},
        'tyre': {'direction': [0, 0, 1], 'stiffness': K_T, 'damping': C_T,
                 'elements': [['wheel', 'road', [0, 0, 0]]]}},
    'points': {'body': {'body': 'body', 'at': [0, 0, 0.5]},
               'axle': {'body': 'wheel', 'at': [0, 0, 0.3]}},
}


def quarter_car_body_acceleration(f_hz):
    """Closed form: body acceleration per metre of road, by Cramer's rule on the 2x2 system."""
    w = 2 * np.pi * np.asarray(f_hz)
    suspension = K_S + 1j * w * C_S
    d11 = suspension - w**2 * M_S
    d22 = suspension + K_T + 1j * w * C_T - w**2 * M_U
    z_body = suspension * (K_T + 1j * w * C_T) / (d11 * d22 - suspension**2)
    return -(w**2) * z_body


@pytest.fixture
def quarter_car():
    return load_vehicle(copy.deepcopy(QUARTER_CAR))


@pytest.mark.parametrize('method', ['modal', 'direct'])
def test_quarter_car_transmissibility_matches_the_closed_form(quarter_car, method):
    f = np.geomspace(0.1, 50.0, 400)
    response = frequency_response(quarter_car, speed_mps=10.0, f_hz=f, method=method)
    row = output_names(quarter_car).index('body.f_z')
    np.testing.assert_allclose(response[:, row, 0], quarter_car_body_acceleration(f),
                               rtol=1e-9)


def test_modal_and_direct_responses_agree_for_the_coach():
    coach = load_vehicle('icf_coach')
    f = np.geomspace(0.1, 100.0, 256)
    modal = frequency_response(coach, speed_mps=27.0, f_hz=f, method='modal')
    direct = frequency_response(coach, speed_mps=27.0, f_hz=f, method='direct')
    # two routes to the same function (eigen-decomposition vs one solve per frequency)
    np.testing.assert_allclose(modal, direct, rtol=0, atol=1e-8 * np.abs(direct).max())


def test_white_acceleration_input_gives_the_closed_form_variance():
    # one-degree-of-freedom mass on a spring-damper over the road; the road's acceleration is
    # white (S_u = S0 / (2πf)^4), so the body acceleration variance is, from the integral
    # table for (b0 + b1 s) / (a0 + a1 s + a2 s²): S0 (c² + k m) / (4 c m)
    sdof = copy.deepcopy(QUARTER_CAR)
    sdof['bodies'].pop('wheel')
    sdof['points'].pop('axle')
    sdof['connections'].pop('tyre')
    sdof['connections']['suspension']['elements'] = [['body', 'road', [0, 0, 0.4]]]
    model = load_vehicle(sdof)
    f = np.geomspace(1e-3, 1e4, 20000)
    s0 = 2.0e-3
    input_csd = (s0 / (2 * np.pi * f) ** 4).astype(complex)[:, None, None]
    h = frequency_response(model, speed_mps=10.0, f_hz=f)
    psd = response_psd(h, input_csd)[:, output_names(model).index('body.f_z')]
    variance = np.trapezoid(psd, f)
    expected = s0 * (C_S**2 + K_S * M_S) / (4 * C_S * M_S)
    # tails outside [1e-3, 1e4] Hz hold < 3e-4 of the variance; log-grid trapezoid < 1e-5
    assert variance == pytest.approx(expected, rel=1e-3)


def test_response_psd_refuses_a_mismatched_input_matrix(quarter_car):
    h = frequency_response(quarter_car, speed_mps=10.0, f_hz=[1.0, 2.0])
    with pytest.raises(AnalysisError, match='input_csd'):
        response_psd(h, np.ones((2, 3, 3)))


def test_negative_frequencies_are_refused(quarter_car):
    with pytest.raises(AnalysisError, match='f_hz'):
        frequency_response(quarter_car, speed_mps=10.0, f_hz=[-1.0, 2.0])


def test_analyze_of_a_quarter_car_equals_the_weighted_integral_by_hand(quarter_car):
    profile = load_profile('iso8608_C')
    speed = 15.0
    f = np.geomspace(0.1, 100.0, 3000)
    result = analyze(quarter_car, speed_mps=speed, profile=profile, f_hz=f)
    # second route: temporal PSD of the road straight from the profile, |H|², Wk weighting
    road_psd = profile.temporal_psd('vertical', f, speed)
    body_psd = np.abs(quarter_car_body_acceleration(f)) ** 2 * road_psd
    weighted = np.abs(analog_response('Wk', f)) ** 2 * body_psd
    expected_aw = np.sqrt(np.trapezoid(weighted, f))
    body = result.default
    assert body.iso2631.z.aw == pytest.approx(expected_aw, rel=1e-9)
    assert body.rms_acceleration.z == pytest.approx(
        np.sqrt(np.trapezoid(body_psd, f)), rel=1e-9)
    assert body.iso2631.x.aw == 0.0 and body.iso2631.y.aw == 0.0
    # x and y have no input at all: their PSDs are zero, and they are listed as constant
    assert body.constant_axes == ('x', 'y')


def test_analyze_reports_every_point_and_the_default_one_at_top_level():
    model = load_vehicle('four_wheeler')
    result = analyze(model, speed_mps=50 / 3.6, profile=load_profile(model.default_profile))
    assert set(result.points) == {p.name for p in model.points}
    assert result.default is result.points[model.default_point]
    assert result.speed_kmh == pytest.approx(50.0)
    assert result.vehicle == 'four_wheeler'
    assert result.profile == model.default_profile
    assert result.frequency_hz.count == 2048
    # JSON: the default point's result at top level, every point under points
    layout = result_to_json(result)
    assert layout['iso2631'] == result_to_json(result.default.iso2631)
    assert layout['points'][model.default_point]['sperling'] == layout['sperling']
    assert layout['frequency_hz'] == {'min': 0.1, 'max': 100.0, 'count': 2048}


def test_rear_seat_of_the_car_shakes_more_than_the_driver_seat_vertically():
    # pitch adds to bounce behind the c.g. and the rear suspension is stiffer (1.5 vs 1.3 Hz)
    model = load_vehicle('four_wheeler')
    result = analyze(model, speed_mps=50 / 3.6, profile=load_profile(model.default_profile))
    points = result.points
    assert points['rear_seat'].iso2631.z.aw > points['driver_seat'].iso2631.z.aw


def test_analyze_refuses_speed_zero(quarter_car):
    with pytest.raises(AnalysisError, match='speed'):
        analyze(quarter_car, speed_mps=0.0, profile=load_profile('iso8608_C'))
