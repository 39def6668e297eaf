"""Domain errors of the roughness package; all are ``RideComfortError`` (and ``ValueError``)."""

from ride_comfort_ros.errors import RideComfortError


class RoughnessError(RideComfortError, ValueError):
    """Base class of every roughness error."""


class ProfileError(RoughnessError):
    """A roughness profile file (or an override) that does not follow the schema."""


class UnknownProfileError(ProfileError):
    """A profile name that is neither a shipped profile nor an existing YAML file."""


class ComponentError(RoughnessError):
    """A spectrum component that the profile does not define ('vertical', 'cross_level', ...)."""


class SpeedError(RoughnessError):
    """A negative (or, where a spectrum in time is asked for, zero) vehicle speed."""


class SampleRateTooLowError(RoughnessError):
    """A sample rate below twice the highest temporal frequency of the profile's band."""


class ContactError(RoughnessError):
    """A contact list that the generator or the cross-spectral matrix cannot use."""
