"""Frequency-domain ride analysis (the study's method): D(ω), H(ω), S_yy, comfort."""

from ride_comfort_ros.analysis.errors import AnalysisError
from ride_comfort_ros.analysis.frequency import (
    acceleration_psd,
    analyze,
    frequency_response,
    output_names,
    receptance,
    response_psd,
)

__all__ = [
    'AnalysisError',
    'acceleration_psd',
    'analyze',
    'frequency_response',
    'output_names',
    'receptance',
    'response_psd',
]
