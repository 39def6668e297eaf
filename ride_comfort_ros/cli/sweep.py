"""``ride-comfort sweep --vehicle NAME --speeds FROM:TO:STEP``: frequency-domain comfort
against speed.

Per speed and measurement point: a_w per axis, a_v and Sperling Wz vertical and lateral, each
equal to ``ride-comfort analyze`` at that speed (same profile, same frequency grid). ``--json``
prints {vehicle, profile, speeds_kmh, results: [the analyze --json object of each speed],
critical_speed_kmh}; ``--plot FILE.png`` draws a_v and Wz against speed over the ISO 2631-1
comfort boundaries and the Sperling scale, with a rail vehicle's hunting speed.
"""

import argparse
import json

from ride_comfort_ros.analysis import AnalysisError
from ride_comfort_ros.analysis.sweep import speed_grid_kmh, sweep
from ride_comfort_ros.cli import UsageError
from ride_comfort_ros.cli.modes import (
    add_vehicle_arguments,
    profile_from_arguments,
    vehicle_from_arguments,
)
from ride_comfort_ros.cli.output import jsonable
from ride_comfort_ros.roughness.errors import RoughnessError


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``sweep`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        'sweep', help='frequency-domain comfort of a vehicle against speed',
        description=__doc__.split('\n\n')[0])
    add_vehicle_arguments(parser)
    parser.add_argument('--speeds', required=True, metavar='FROM:TO:STEP',
                        help='speeds in km/h, e.g. 40:160:10 (TO included)')
    parser.add_argument('--profile', metavar='NAME',
                        help="roughness profile name or YAML path (default: the vehicle's)")
    parser.add_argument('--point', metavar='NAME',
                        help='the measurement point of the table and the plot (default: all '
                             "points in the table, the vehicle's default point in the plot)")
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.add_argument('--plot', metavar='FILE.png', help='draw a_v and Wz against speed')
    parser.set_defaults(handler=run)
    return parser


def parse_speeds(text: str):
    """``'40:160:10'`` as the speed grid (km/h), TO included."""
    parts = text.split(':')
    try:
        start, stop, step = (float(part) for part in parts)
    except ValueError:
        raise UsageError(f'--speeds expects FROM:TO:STEP in km/h, got {text!r}') from None
    try:
        return speed_grid_kmh(start, stop, step)
    except AnalysisError as error:
        raise UsageError(f'--speeds {text}: {error}') from None


def format_table(result, point: str | None = None) -> str:
    """One line per speed and point: a_w x y z, a_v (m/s²), Wz vertical and lateral."""
    lines = [f'{result.vehicle} on {result.profile}, frequency domain', '',
             f"{'km/h':>6}  {'point':<16} {'a_w x':>7} {'a_w y':>7} {'a_w z':>7} {'a_v':>7}"
             f"  {'Wz v':>5} {'Wz l':>5}"]
    for speed, analysis in zip(result.speeds_kmh, result.results, strict=True):
        for name, values in analysis.points.items():
            if point is not None and name != point:
                continue
            iso, sperling = values.iso2631, values.sperling
            lines.append(f'{speed:>6.1f}  {name:<16} '
                         + ' '.join(f'{iso.axis(axis).aw:>7.3f}' for axis in 'xyz')
                         + f' {iso.av:>7.3f}  {sperling.vertical:>5.2f} '
                         f'{sperling.lateral:>5.2f}')
    lines.append('')
    lines.append('a_w and a_v in m/s² (x, y: Wd; z: Wk; a_v seated comfort)')
    critical = result.critical_speed_kmh
    if critical is not None:
        lines.append(f'linear critical (hunting) speed: {critical:.1f} km/h'
                     + ('; values above it are not a steady ride'
                        if critical < max(result.speeds_kmh) else ''))
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    """Analyse the vehicle at every speed; print a table or JSON, draw the plot."""
    speeds = parse_speeds(args.speeds)
    model = vehicle_from_arguments(args)
    if args.point is not None and args.point not in [p.name for p in model.points]:
        raise UsageError(f'--point {args.point}: not a point of {model.name}; points: '
                         f'{", ".join(p.name for p in model.points)}')
    profile = profile_from_arguments(args, model)
    try:
        result = sweep(model, profile, speeds)
    except (AnalysisError, RoughnessError) as error:
        raise UsageError(str(error)) from None
    if args.plot:
        from ride_comfort_ros.report.plots import plot_speed_sweep

        plot_speed_sweep(result, args.plot, point=args.point)
    print(json.dumps(jsonable(result)) if args.json else format_table(result, args.point))
    return 0
