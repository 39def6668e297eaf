"""Errors of the input/output layer (bags and record files).

Every error is a ``RideComfortError`` (and a ``ValueError``), which the ``ride-comfort`` command
prints as one line, and
every message names the path (and the topic) at fault together with what was expected.
"""

from ride_comfort_ros.errors import RideComfortError


class BagError(RideComfortError, ValueError):
    """A rosbag2 bag cannot be read or written as asked."""


class NotABagError(BagError):
    """The path is neither a rosbag2 directory (with metadata.yaml) nor a .db3/.mcap file."""


class BagMetadataError(BagError):
    """The bag's metadata.yaml is unreadable, is not YAML or lacks a required entry."""


class UnsupportedBagError(BagError):
    """The bag uses a storage plugin, format version or serialization this reader lacks."""


class TopicNotFoundError(BagError):
    """The requested topic is not in the bag; the message lists the topics that are."""


class TopicTypeError(BagError):
    """The requested topic carries another message type than the one asked for."""


class BagContentError(BagError):
    """The topic exists but holds too few usable messages (for example none at all)."""


class BagUnreadableError(BagError):
    """Not a single message of the topic could be read from the storage files."""


class BagWriteError(BagError):
    """The data handed to a bag writer cannot be written (shape, range, topic, type)."""


class BagExistsError(BagWriteError):
    """The output path exists already; bags are never overwritten."""
