"""Errors of the report builder (``RideComfortError`` and ``ValueError``: the command line prints
one line)."""

from ride_comfort_ros.errors import RideComfortError


class ReportError(RideComfortError, ValueError):
    """Base class of the report builder's errors."""


class ReportInputError(ReportError):
    """A record or setting the report cannot be built from (too short, wrong shape, ...)."""


class OutputDirectoryError(ReportError):
    """The output directory cannot be used (not a directory, or not empty without force)."""
