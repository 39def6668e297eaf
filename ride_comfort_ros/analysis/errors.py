"""Errors of the frequency-domain analysis."""

from ride_comfort_ros.errors import RideComfortError


class AnalysisError(RideComfortError, ValueError):
    """An analysis request that cannot be computed (bad frequencies, unknown point, ...)."""
