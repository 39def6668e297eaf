"""Frequency-domain comfort against speed: the study's results read as curves.

One :func:`~ride_comfort_ros.analysis.frequency.analyze` per speed, with the same profile and
frequency grid, so each entry equals ``ride-comfort analyze`` at that speed. For a rail
vehicle the linear critical (hunting) speed is given beside the curves: above it the linear
model has no steady response and its comfort values mean nothing.
"""

from dataclasses import dataclass

import numpy as np

from ride_comfort_ros.analysis.errors import AnalysisError
from ride_comfort_ros.analysis.frequency import analyze
from ride_comfort_ros.roughness.units import kmh_from_mps, mps_from_kmh


def speed_grid_kmh(start_kmh: float, stop_kmh: float, step_kmh: float) -> np.ndarray:
    """Speeds from ``start_kmh`` to ``stop_kmh`` inclusive, every ``step_kmh`` (km/h)."""
    for label, value in (('from', start_kmh), ('to', stop_kmh), ('step', step_kmh)):
        if not np.isfinite(value) or value <= 0:
            raise AnalysisError(f'speeds: {label} must be a positive speed in km/h, got {value}')
    if stop_kmh < start_kmh:
        raise AnalysisError(f'speeds: to ({stop_kmh}) is below from ({start_kmh})')
    count = int(np.floor((stop_kmh - start_kmh) / step_kmh + 1e-9)) + 1
    if count > 1000:
        raise AnalysisError(f'speeds: {count} speeds; at most 1000')
    return start_kmh + step_kmh * np.arange(count)


@dataclass(frozen=True)
class SpeedSweep:
    """Frequency-domain comfort of one vehicle on one profile at several speeds.

    ``results`` holds one :class:`~ride_comfort_ros.analysis.frequency.FrequencyAnalysis` per
    speed of ``speeds_kmh``; ``critical_speed_kmh`` is the linear hunting speed of a rail
    vehicle (None for a road vehicle, or when the model does not hunt below 540 km/h).
    """

    vehicle: str
    profile: str
    speeds_kmh: tuple[float, ...]
    results: tuple
    critical_speed_kmh: float | None


def sweep(model, profile, speeds_kmh, *, options=None) -> SpeedSweep:
    """``analyze`` of ``model`` on ``profile`` at every speed of ``speeds_kmh`` (km/h)."""
    from ride_comfort_ros.vehicles.modal import critical_speed

    results = tuple(analyze(model, speed_mps=mps_from_kmh(v), profile=profile, options=options)
                    for v in speeds_kmh)
    critical = critical_speed(model) if model.kind == 'rail' else None
    return SpeedSweep(
        vehicle=model.name, profile=getattr(profile, 'name', str(profile)),
        speeds_kmh=tuple(float(v) for v in speeds_kmh), results=results,
        critical_speed_kmh=None if critical is None else kmh_from_mps(critical))
