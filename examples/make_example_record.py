"""Write ``examples/icf_coach_100kmh_30s.csv``: the record the README's examples evaluate.

30 s of the seed ICF coach at 100 km/h on its default track profile (seed 0), at its default
measurement point, 200 Hz, as an accelerometer fixed to the floor reads it (specific force,
gravity on z included), simulated without ROS by the package's own chain
(:func:`ride_comfort_ros.report.data.simulate_point`). Generated, not measured: it is ours to
ship under the package's licence. Run from the repository root:
``.venv/bin/python examples/make_example_record.py``.
"""

from pathlib import Path

import numpy as np

from ride_comfort_ros.report.data import simulate_point
from ride_comfort_ros.roughness.spectra import load_profile
from ride_comfort_ros.vehicles import load_vehicle

OUT = Path(__file__).resolve().parent / 'icf_coach_100kmh_30s.csv'
VEHICLE, SPEED_KMH, DURATION_S, RATE_HZ, SEED = 'icf_coach', 100.0, 30.0, 200.0, 0


def example_rows() -> str:
    """The CSV text: header t,ax,ay,az and one row per sample (t in s, m/s²)."""
    model = load_vehicle(VEHICLE)
    accel = simulate_point(model, speed_mps=SPEED_KMH / 3.6,
                           profile=load_profile(model.default_profile),
                           point=model.default_point, duration_s=DURATION_S,
                           sample_rate_hz=RATE_HZ, seed=SEED)
    t = np.arange(len(accel)) / RATE_HZ
    rows = [f'{ti:.3f},{ax:.6f},{ay:.6f},{az:.6f}' for ti, (ax, ay, az) in zip(t, accel,
                                                                              strict=True)]
    return 't,ax,ay,az\n' + '\n'.join(rows) + '\n'


if __name__ == '__main__':
    OUT.write_text(example_rows())
    print(f'wrote {OUT}')
