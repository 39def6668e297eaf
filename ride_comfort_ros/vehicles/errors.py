"""Errors of the vehicle models: bad model descriptions and impossible requests."""

from ride_comfort_ros.errors import RideComfortError


class VehicleModelError(RideComfortError, ValueError):
    """A vehicle description (YAML or dict) that cannot be turned into a model.

    The message names the key at fault (e.g. ``bodies.car_body.mass``), what was expected
    and what arrived.
    """


class VehicleSpeedError(RideComfortError, ValueError):
    """A speed for which the model is not defined (creep damping is proportional to 1/V)."""
