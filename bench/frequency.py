"""Frequency-domain sweep of the coach over 2048 frequencies, against a per-frequency solve loop.

``frequency_response(icf_coach, speed 100 km/h, f = 2048 log-spaced 0.1-100 Hz)``: every output
(3 points × 6 channels) to every input (12 contacts). 'cold' clears the caches first (the
continuous system and the eigen-decomposition are computed as on a CLI call), 'warm' reuses
them (a speed sweep at one speed; an ``analyze`` after ``modes``). Baseline: for each frequency
``np.linalg.solve(D(ω), K_u + iω C_u)`` and the output map, in a Python loop.

``sweep``: ``ride-comfort sweep --vehicle icf_coach --speeds 40:160:10`` without the printing
(13 speeds: H, S_yy, weighted comfort of every point, and the hunting speed), cold; its baseline
is the per-frequency solve loop at each of the 13 speeds (H alone).
"""

import numpy as np

from bench._common import Row, at_most, best_time
from ride_comfort_ros.analysis import frequency
from ride_comfort_ros.analysis.frequency import default_frequencies, frequency_response
from ride_comfort_ros.analysis.sweep import speed_grid_kmh, sweep
from ride_comfort_ros.roughness.spectra import load_profile
from ride_comfort_ros.vehicles import load_vehicle, state_space

SPEED_MPS = 100.0 / 3.6
GOAL = at_most(0.1, '≤ 0.1 s')
SWEEP_GOAL = at_most(2.0, '≤ 2 s')


def solve_loop(model, f_hz, speed_mps=SPEED_MPS) -> np.ndarray:
    """The baseline: one dense complex solve per frequency."""
    mass, damping, stiffness, stiffness_u, damping_u = model.matrices(speed_mps)
    outputs = state_space.output_map(model)
    responses = []
    for f in f_hz:
        omega = 2.0 * np.pi * f
        dynamic = stiffness + 1j * omega * damping - omega**2 * mass
        q = np.linalg.solve(dynamic, stiffness_u + 1j * omega * damping_u)
        to_output = (outputs.displacement + 1j * omega * outputs.velocity
                     - omega**2 * outputs.acceleration)
        responses.append(to_output @ q)
    return np.array(responses)


def _clear_caches() -> None:
    frequency._modal_response.cache_clear()
    state_space.continuous_system.cache_clear()


def _cold(model, f, method):
    _clear_caches()
    return frequency_response(model, speed_mps=SPEED_MPS, f_hz=f, method=method)


def run() -> list[Row]:
    model = load_vehicle('icf_coach')
    f = default_frequencies()
    baseline_s = best_time(lambda: solve_loop(model, f), repeats=2)
    reference = solve_loop(model, f)
    rows = [Row('coach sweep 2048 f: per-frequency solve loop', baseline_s, 's',
                note='baseline')]
    cases = [('modal, cold', lambda: _cold(model, f, 'modal')),
             ('modal, warm', lambda: frequency_response(model, speed_mps=SPEED_MPS, f_hz=f)),
             ('direct (batched solve), cold', lambda: _cold(model, f, 'direct'))]
    for label, function in cases:
        result = function()
        error = np.max(np.abs(result - reference)) / np.max(np.abs(reference))
        elapsed = best_time(function)
        goal = GOAL if label.startswith('modal') else None  # 'modal' is the default method
        rows.append(Row(f'coach sweep 2048 f: {label}', elapsed, 's', goal, baseline_s,
                        baseline_s / elapsed, 'speed-up',
                        note=f'{label}: max |H - H_loop| / max |H_loop| = {error:.1e}'))
    return rows + _sweep_rows(model, f)


def _sweep_rows(model, f) -> list[Row]:
    speeds = speed_grid_kmh(40.0, 160.0, 10.0)
    profile = load_profile(model.default_profile)
    baseline_s = best_time(lambda: [solve_loop(model, f, v / 3.6) for v in speeds], repeats=1)

    def cold_sweep():
        _clear_caches()
        return sweep(model, profile, speeds)

    elapsed = best_time(cold_sweep, repeats=2)
    return [Row(f'coach sweep: per-frequency solve loop at {speeds.size} speeds', baseline_s,
                's', note='baseline'),
            Row(f'coach sweep: ride-comfort sweep, {speeds.size} speeds, cold', elapsed, 's',
                SWEEP_GOAL, baseline_s, baseline_s / elapsed, 'speed-up',
                note='sweep: every point\'s comfort at 13 speeds and the hunting speed')]
