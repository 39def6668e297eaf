"""The whole-record values of a stream, exactly as ``ride-comfort evaluate --json`` prints them.

:func:`evaluate_json` is the one place where the batch gets whole-record results: it returns
the JSON object of ``evaluate --json`` (the layout of
:func:`ride_comfort_ros.comfort.evaluate.evaluate_record` plus ``input``), so when the result
becomes a typed object with its own JSON function, only this function changes.
:func:`flatten` turns that object into the columns of ``records.parquet``.
"""

from __future__ import annotations

from ride_comfort_ros.cli.output import jsonable
from ride_comfort_ros.comfort.evaluate import EvaluationOptions, evaluate_record
from ride_comfort_ros.io.sample_stream import count_clipped

SEPARATOR = '.'


def evaluate_json(accel, sample_rate_hz: float, information: dict,
                  options: EvaluationOptions) -> dict:
    """What ``ride-comfort evaluate --json`` prints for these samples and this ``input`` block.

    ``information`` is the ``input`` block being built (source, kind, samples, problems);
    the saturation and constant-axis notes are added to its problems as ``evaluate`` adds them.
    """
    result = evaluate_record(accel, sample_rate_hz, options=options)
    information = dict(information, problems=list(information['problems']))
    information['clipped_samples'] = count_clipped(accel)
    if information['clipped_samples']:
        information['problems'].append(
            f"{information['clipped_samples']} samples sit at their axis' largest magnitude "
            'three or more times in a row: the sensor probably saturated, and the record '
            'then under-reads its vibration')
    if result['constant_axes']:
        information['problems'].append(
            f"constant (no vibration, a stuck or unconnected axis?): "
            f"{', '.join(result['constant_axes'])}")
    result['input'] = information
    return jsonable(result)


def flatten(values: dict, prefix: str = '') -> dict:
    """Nested dicts as one level, keys joined by dots (``iso2631.x.aw``); lists stay lists."""
    flat = {}
    for key, value in values.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            flat.update(flatten(value, name + SEPARATOR))
        else:
            flat[name] = value
    return flat
