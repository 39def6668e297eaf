"""The root of the package's errors: what a user can fix, as opposed to a bug.

Every error that the package raises on purpose (a bad file, an impossible parameter, an
unreadable bag) derives from :class:`RideComfortError`, through its subpackage's own base
(``ComfortError``, ``VehicleModelError``, ``BagError``, ...). The ``ride-comfort`` command and the
nodes catch this one class and print its message as one line; anything else is a bug and shows
its traceback. The subpackage errors stay ``ValueError`` too, so existing ``except ValueError``
code keeps working.
"""


class RideComfortError(Exception):
    """An error with a message for the user: what was expected, what arrived, where."""
