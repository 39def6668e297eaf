"""``ride-comfort evaluate FILE``: ISO 2631-1, Sperling and EN 12299 values of a record.

FILE is a CSV with a header ``t,ax,ay,az`` (s, m/s²; x longitudinal, y lateral, z vertical; t
may be left out when ``--rate`` is given), or a rosbag2 bag (a directory with metadata.yaml, or
its .db3 / .mcap file) whose ``--topic`` carries sensor_msgs/Imu (by default the bag's only Imu
topic, or /imu among several). Without ``--json`` a readable table is printed; with it, one
JSON object in the layout of :func:`ride_comfort_ros.comfort.evaluate.evaluate_record`, plus
``input``.
"""

import argparse
import itertools
import json
from pathlib import Path
import sys

import numpy as np

from ride_comfort_ros.cli import UsageError
from ride_comfort_ros.cli.output import jsonable
from ride_comfort_ros.comfort.errors import ComfortError
from ride_comfort_ros.comfort.evaluate import EvaluationOptions, evaluate_record
from ride_comfort_ros.comfort.metrics import K_PRESETS
from ride_comfort_ros.comfort.sperling import VARIANTS
from ride_comfort_ros.comfort.weighting import WEIGHTING_NAMES
from ride_comfort_ros.io.csv_records import RecordFileError, read_acceleration_csv
from ride_comfort_ros.io.errors import BagError
from ride_comfort_ros.io.sample_stream import StampedSampleConditioner, count_clipped


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``evaluate`` sub-command to ``subparsers``."""
    parser = subparsers.add_parser(
        'evaluate', help='comfort values of an acceleration record (CSV t,ax,ay,az)',
        description=__doc__.split('\n\n')[0])
    parser.add_argument('file', metavar='FILE',
                        help='CSV with header t,ax,ay,az (m/s²), or a rosbag2 bag')
    parser.add_argument('--topic',
                        help='Imu topic when FILE is a bag (default: its only Imu topic, '
                             'or /imu among several)')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.add_argument('--rate', type=float, metavar='HZ',
                        help='sample rate when the file has no t column')
    for axis, default in (('x', 'Wd'), ('y', 'Wd'), ('z', 'Wk')):
        parser.add_argument(f'--weighting-{axis}', default=default, choices=WEIGHTING_NAMES,
                            help=f'ISO 2631-1 weighting of {axis} (default {default})')
    parser.add_argument('--k-preset', default='seated_comfort', choices=tuple(K_PRESETS),
                        help='k factors of the vibration total value (default seated_comfort)')
    parser.add_argument('--sperling-variant', default='continuous', choices=VARIANTS,
                        help='F(f) with the vertical break at 5.9 Hz (continuous, default) or '
                             "5.4 Hz (seed), or the B-filter method")
    parser.add_argument('--remove-tilt', action='store_true',
                        help='rotate onto the slowly estimated gravity direction first')
    parser.set_defaults(handler=run)
    return parser


def _number(value, unit: str = '') -> str:
    if value is None:
        return '-'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    return f'{value:.4g}{unit}'


def format_table(result: dict) -> str:
    """The readable form of an :func:`evaluate_record` result."""
    iso = result['iso2631']
    lines = [f"record: {result['duration_s']:.1f} s at {result['sample_rate_hz']:g} Hz", '',
             'ISO 2631-1      weighting  a_w m/s²  MTVV m/s²  VDV m/s^1.75  crest  '
             'MTVV/a_w  VDV ratio']
    for axis in ('x', 'y', 'z'):
        a = iso[axis]
        lines.append(f"  {axis:<14}{a['weighting']:<11}{_number(a['aw']):<10}"
                     f"{_number(a['mtvv']):<11}{_number(a['vdv']):<14}"
                     f"{_number(a['crest_factor']):<7}{_number(a['mtvv_ratio']):<10}"
                     f"{_number(a['vdv_ratio'])}")
    lines += [f"  a_v ({iso['k_preset']}, k = {iso['k']}): {_number(iso['av'], ' m/s²')}"
              f" -> {', '.join(iso['comfort']) or '-'}",
              f"  MSDV z (Wf): {_number(iso['msdv_z'], ' m/s^1.5')}", '']
    sp = result['sperling']
    lines += [f"Sperling Wz ({sp['variant']}): vertical {_number(sp['vertical'])} "
              f"({sp['ride_quality']['vertical'] or '-'}), lateral {_number(sp['lateral'])} "
              f"({sp['ride_quality']['lateral'] or '-'})"]
    en = result['en12299']
    short = ' (record shorter than 5 min: whole record)' if en['short_record'] else ''
    lines += [f"EN 12299 N_MV: {_number(en['n_mv'])} ({en['comfort'] or '-'}){short}"]
    return '\n'.join(lines)


def is_bag(path: str) -> bool:
    """A rosbag2 directory or storage file (anything else is read as CSV)."""
    candidate = Path(path)
    return candidate.is_dir() or candidate.suffix in ('.db3', '.mcap')


def _progress_printer(enabled: bool):
    if not enabled:
        return None

    def show(done: int, total: int | None) -> None:
        share = f' ({100.0 * done / total:.0f} %)' if total else ''
        print(f'\rreading {done} messages{share}', end='', file=sys.stderr, flush=True)
    return show


DEFAULT_TOPIC = '/imu'


def only_imu_topic(path: str) -> str:
    """The bag's one sensor_msgs/Imu topic; with several, /imu if it is one of them (the
    default before), else an error naming them."""
    from ride_comfort_ros.io.bags import IMU_TYPE, list_topics

    topics = list_topics(path)
    imu = [name for name, kind in topics.items() if kind == IMU_TYPE]
    if len(imu) == 1:
        return imu[0]
    if DEFAULT_TOPIC in imu:
        return DEFAULT_TOPIC
    if imu:
        raise UsageError(f'{path} has {len(imu)} Imu topics ({", ".join(imu)}): choose one '
                         'with --topic (or evaluate them all with ride-comfort batch)')
    listing = ', '.join(f'{name} ({kind})' for name, kind in topics.items()) or 'no topics'
    raise UsageError(f'{path} has no sensor_msgs/msg/Imu topic; it has {listing}')


def read_bag_samples(path: str, topic: str | None, *, progress=None):
    """The bag's Imu samples on one uniform grid, and what had to be done to get them.

    The samples go through the stream conditioner that the evaluator node uses (so a bag gives
    what the node would give live): gaps up to 0.25 s are filled, and if the stream breaks,
    the longest uninterrupted segment is evaluated and the rest reported.
    """
    from ride_comfort_ros.io.bags import read_imu_bag

    if topic is None:
        topic = only_imu_topic(path)
    record = read_imu_bag(path, topic=topic, progress=progress)
    conditioner = StampedSampleConditioner(nominal_rate_hz=record.sample_rate_hz)
    # Pushed in pieces (same blocks): the conditioner's one-step path needs a full window of
    # spacings, so one push of a whole record would go sample by sample.
    first = 2 * conditioner.rate_estimation_samples
    edges = [0, *range(first, record.n_samples, 4096), record.n_samples]
    blocks = [block for start, stop in itertools.pairwise(edges)
              for block in conditioner.push(record.elapsed_s[start:stop],
                                            record.accel[start:stop])]
    segments, current = [], []
    for block in blocks:
        if block.starts_segment and current:
            segments.append(current)
            current = []
        current.append(block.values)
    if current:
        segments.append(current)
    longest = max((np.concatenate(parts) for parts in segments), key=len,
                  default=np.empty((0, 3)))
    notes = list(record.problems.describe())
    if len(segments) > 1:
        notes.append(f'the stream breaks into {len(segments)} segments; the longest '
                     f'({len(longest)} of {record.n_samples} samples) is evaluated')
    information = {'source': record.source, 'kind': 'bag', 'topic': topic,
                   'frame_id': record.frame_id, 'samples_read': record.n_samples,
                   'samples_evaluated': len(longest), 'stream': conditioner.counters.as_dict(),
                   'problems': notes}
    return longest, record.sample_rate_hz, information


def run(args: argparse.Namespace) -> int:
    """Read, evaluate, print; user errors become :class:`UsageError`."""
    try:
        if is_bag(args.file):
            interactive = sys.stderr.isatty() and not args.json
            accel, rate, information = read_bag_samples(
                args.file, args.topic, progress=_progress_printer(interactive))
            if interactive:
                print(file=sys.stderr)
        else:
            record = read_acceleration_csv(args.file, rate_hz=args.rate)
            accel, rate = record.accel, record.sample_rate_hz
            information = {'source': record.source, 'kind': 'csv',
                           'samples_read': len(accel), 'samples_evaluated': len(accel),
                           'problems': []}
        options = EvaluationOptions(weighting_x=args.weighting_x, weighting_y=args.weighting_y,
                                    weighting_z=args.weighting_z, k_preset=args.k_preset,
                                    sperling_variant=args.sperling_variant,
                                    remove_gravity_tilt=args.remove_tilt)
        result = evaluate_record(accel, rate, options=options)
    except (RecordFileError, BagError) as error:
        raise UsageError(str(error)) from None
    except ComfortError as error:
        raise UsageError(f'{args.file}: {error}') from None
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
    if args.json:
        print(json.dumps(jsonable(result)))
    else:
        print(format_table(result))
        for note in information['problems']:
            print(f'note: {note}')
    return 0
