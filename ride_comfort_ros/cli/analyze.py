"""``ride-comfort analyze --vehicle NAME --speed KMH``: frequency-domain ride comfort.

The study's method: dynamic stiffness D(ω) = K + iωC - ω²M, frequency responses of every
measurement point to every wheel input, response spectra S_yy = H S_r H^H with the roughness
cross-spectral matrix, then ISO 2631-1 a_w, Sperling W_z and one-third-octave r.m.s. per
point. The JSON has the ``iso2631`` and ``sperling`` keys of ``ride-comfort evaluate`` for the
vehicle's default point at top level, and the same per point under ``points``.
"""

import argparse
import json

from ride_comfort_ros.analysis import AnalysisError, analyze
from ride_comfort_ros.analysis.frequency import FrequencyAnalysis
from ride_comfort_ros.cli import UsageError
from ride_comfort_ros.cli.modes import (
    add_vehicle_arguments,
    profile_from_arguments,
    speed_from_arguments,
    vehicle_from_arguments,
    warn_of_rigid_body_modes,
)
from ride_comfort_ros.comfort.results import result_to_json
from ride_comfort_ros.roughness.errors import RoughnessError


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``analyze`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        'analyze', help='frequency-domain ride comfort of a vehicle on a roughness profile',
        description=__doc__.split('\n\n')[0])
    add_vehicle_arguments(parser)
    parser.add_argument('--speed', type=float, required=True, metavar='KMH',
                        help='speed in km/h')
    parser.add_argument('--profile', metavar='NAME',
                        help="roughness profile name or YAML path (default: the vehicle's)")
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(handler=run)
    return parser


def _number(value, digits=3) -> str:
    return '-' if value is None else f'{value:.{digits}f}'


def format_table(result: FrequencyAnalysis) -> str:
    """The readable form of an :func:`analyze` result."""
    grid = result.frequency_hz
    lines = [f'{result.vehicle} at {result.speed_kmh:.1f} km/h on {result.profile} '
             f'({grid.count} frequencies, {grid.min:g}-{grid.max:g} Hz)', '',
             'point              a_w x    a_w y    a_w z    a_v  (m/s²)  Sperling Wz v / l   '
             'comfort (ISO 2631-1 Annex C)']
    for name, point in result.points.items():
        iso, sperling = point.iso2631, point.sperling
        marker = '*' if name == result.point else ' '
        values = '  '.join(f"{_number(iso.axis(axis).aw):>7}" for axis in 'xyz')
        lines.append(f"{marker}{name:<17} {values}  {_number(iso.av):>7}        "
                     f"{_number(sperling.vertical, 2)} / {_number(sperling.lateral, 2)}"
                     f"         {', '.join(iso.comfort) or '-'}")
    lines += ['', '* default point (top level of --json)']
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    """Load vehicle and profile, analyse, print."""
    model = vehicle_from_arguments(args)
    speed = speed_from_arguments(args, model.kind)
    warn_of_rigid_body_modes(model, speed)
    profile = profile_from_arguments(args, model)
    try:
        result = analyze(model, speed_mps=speed, profile=profile)
    except (AnalysisError, RoughnessError) as error:
        raise UsageError(str(error)) from None
    print(json.dumps(result_to_json(result)) if args.json else format_table(result))
    return 0
