"""Making results what ``json.dumps`` accepts: typed results, numpy scalars and arrays,
non-finite floats. The one conversion is :func:`ride_comfort_ros.comfort.results.result_to_json`;
``jsonable`` is its name for the commands."""

from ride_comfort_ros.comfort.results import result_to_json

jsonable = result_to_json
