"""``ride-comfort evaluate FILE``: ISO 2631-1, Sperling and EN 12299 values of a record.

FILE is a CSV with a header ``t,ax,ay,az`` (s, m/s²; x longitudinal, y lateral, z vertical; t
may be left out when ``--rate`` is given), or a rosbag2 bag (a directory with metadata.yaml, or
its .db3 / .mcap file) whose ``--topic`` carries sensor_msgs/Imu (by default the bag's only Imu
topic, or /imu among several). Without ``--json`` a readable table is printed; with it, one
JSON object: the :class:`~ride_comfort_ros.comfort.results.ComfortResult` of
:func:`ride_comfort_ros.comfort.evaluate.evaluate_record` with its ``input`` account, through
:func:`~ride_comfort_ros.comfort.results.result_to_json`.
"""

import argparse
import dataclasses
import itertools
import json
from pathlib import Path
import sys
from types import MappingProxyType

import numpy as np

from ride_comfort_ros.cli import UsageError
from ride_comfort_ros.cli.output import jsonable
from ride_comfort_ros.comfort.en12299 import BLOCK_S
from ride_comfort_ros.comfort.errors import ComfortError
from ride_comfort_ros.comfort.evaluate import EvaluationOptions, evaluate_record
from ride_comfort_ros.comfort.metrics import K_PRESETS
from ride_comfort_ros.comfort.results import ComfortResult, InputAccount
from ride_comfort_ros.comfort.scales import en12299_mean_comfort_label, label_safe_text
from ride_comfort_ros.comfort.sperling import VARIANTS
from ride_comfort_ros.comfort.weighting import WEIGHTING_NAMES
from ride_comfort_ros.io.accel_units import (
    ACCEL_UNITS,
    AccelerationUnitError,
    to_mps2,
    unit_mismatch_message,
)
from ride_comfort_ros.io.csv_records import RecordFileError, read_acceleration_csv
from ride_comfort_ros.io.errors import BagError
from ride_comfort_ros.io.sample_stream import StampedSampleConditioner, count_clipped
from ride_comfort_ros.pipeline import MAX_ABS_ACCEL_MPS2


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
    parser.add_argument('--frame', metavar='FRAME_ID',
                        help="bags: the header.frame_id to evaluate (default: the first "
                             "message's, as the evaluator node; other frames are named)")
    parser.add_argument('--rate', type=float, metavar='HZ',
                        help='sample rate when the file has no t column')
    parser.add_argument('--units', choices=ACCEL_UNITS,
                        help='unit of the acceleration columns, converted to m/s² as read '
                             '(default m/s², and a record whose gravity is about 1 or 1000 '
                             'is refused as one in g or mg)')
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


def _number(value, unit: str = '', label_of=None) -> str:
    if value is None:
        return '-'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if label_of is not None:  # a value shown beside its class: never rounded into another
        return f'{label_safe_text(value, label_of)}{unit}'
    return f'{value:.4g}{unit}'


def format_table(result: ComfortResult) -> str:
    """The readable form of an :func:`evaluate_record` result."""
    iso = result.iso2631
    lines = [f'record: {result.duration_s:.1f} s at {result.sample_rate_hz:g} Hz', '',
             'ISO 2631-1      weighting  a_w m/s²  MTVV m/s²  VDV m/s^1.75  crest  '
             'MTVV/a_w  VDV ratio']
    for axis in ('x', 'y', 'z'):
        a = iso.axis(axis)
        lines.append(f'  {axis:<14}{a.weighting:<11}{_number(a.aw):<10}'
                     f'{_number(a.mtvv):<11}{_number(a.vdv):<14}'
                     f'{_number(a.crest_factor):<7}{_number(a.mtvv_ratio):<10}'
                     f'{_number(a.vdv_ratio)}')
    lines += [f"  a_v ({iso.k_preset}, k = {list(iso.k)}): {_number(iso.av, ' m/s²')}"
              f" -> {', '.join(iso.comfort) or '-'}",
              f"  MSDV z (Wf): {_number(iso.msdv_z, ' m/s^1.5')}", '']
    sp = result.sperling
    lines += [f'Sperling Wz ({sp.variant}): vertical {_number(sp.vertical)} '
              f"({sp.ride_quality.vertical or '-'}), lateral {_number(sp.lateral)} "
              f"({sp.ride_quality.lateral or '-'})"]
    if sp.das is not None:
        lines += [f'Sperling DAS (seed, half-waves): vertical {_number(sp.das.vertical)} '
                  f'({sp.das.half_waves.vertical} half-waves), lateral '
                  f'{_number(sp.das.lateral)} ({sp.das.half_waves.lateral} half-waves)']
    en = result.en12299
    short = ' (record shorter than 5 min: whole record)' if en.short_record else ''
    if en.n_mv_unused_s is not None and en.n_mv_unused_s >= BLOCK_S:  # a whole block left out
        short += f'; the last {en.n_mv_unused_s:.1f} s are in no 5-min period'
    n_mv = _number(en.n_mv, label_of=en12299_mean_comfort_label)
    lines += [f"EN 12299 N_MV: {n_mv} ({en.comfort or '-'}){short}"]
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


@dataclasses.dataclass(frozen=True)
class BagSegments:
    """A bag's Imu samples as the evaluator node would condition them, cut into segments.

    ``segments`` holds (start s from the first sample, rate Hz, samples (n, 3)) of every
    uninterrupted segment; ``longest`` is the index of the longest one in time.
    """

    record: object
    topic: str
    segments: tuple
    conditioner: StampedSampleConditioner

    @property
    def longest(self) -> int | None:
        if not self.segments:
            return None
        return max(range(len(self.segments)),
                   key=lambda k: len(self.segments[k][2]) / self.segments[k][1])


def accel_in_mps2(accel, units: str | None) -> np.ndarray:
    """Samples (n, 3) read in ``units`` as m/s². ``units`` None means m/s² unless the record's
    gravity says g or mg, which is refused (:class:`AccelerationUnitError`) with the option
    that converts it; a unit given explicitly is trusted."""
    converted = to_mps2(accel, units or 'm/s2')
    if units is None:
        message = unit_mismatch_message(
            converted, hint='pass --units {unit} to convert it (or --units m/s2 if it really '
                            'is in m/s²)')
        if message:
            raise AccelerationUnitError(message)
    return converted


def condition_bag(path: str, topic: str | None, *, progress=None,
                  units: str | None = 'm/s2', frame: str | None = None) -> BagSegments:
    """Read an Imu topic and put it through the stream conditioner the evaluator node uses:
    gaps up to 0.25 s filled, implausible values dropped, a long gap or a change of rate
    starting a new segment with its own rate. ``units``: of the bag's linear_acceleration,
    converted before anything else (None: m/s², checked, see :func:`accel_in_mps2`)."""
    from ride_comfort_ros.io.bags import read_imu_bag

    if topic is None:
        topic = only_imu_topic(path)
    record = read_imu_bag(path, topic=topic, progress=progress, frame=frame)
    accel = accel_in_mps2(record.accel, units)

    def conditioned(nominal_rate_hz):
        conditioner = StampedSampleConditioner(nominal_rate_hz=nominal_rate_hz,
                                               max_abs_value=MAX_ABS_ACCEL_MPS2)
        # Pushed in pieces (same blocks): the conditioner's one-step path needs a full window
        # of spacings, so one push of a whole record would go sample by sample.
        first = 2 * conditioner.rate_estimation_samples
        edges = [0, *range(first, record.n_samples, 4096), record.n_samples]
        return conditioner, [block for start, stop in itertools.pairwise(edges)
                             for block in conditioner.push(record.elapsed_s[start:stop],
                                                           accel[start:stop])]

    # The bag's rate (from all its stamps) is the most exact one; only when the rate changes
    # within the bag does every segment need its own estimate.
    conditioner, blocks = conditioned(record.sample_rate_hz)
    if conditioner.counters.rate_changes:
        conditioner, blocks = conditioned(None)
    segments: list[tuple[float, float, list[np.ndarray]]] = []
    for block in blocks:
        if block.starts_segment or not segments:
            segments.append((block.t0_s, block.sample_rate_hz, []))
        segments[-1][2].append(block.values)
    return BagSegments(record, topic, tuple((t0, rate, np.concatenate(parts))
                                            for t0, rate, parts in segments), conditioner)


def bag_input_account(bag: BagSegments):
    """(samples, rate, InputAccount) of the longest segment: what ``evaluate`` evaluates."""
    record = bag.record
    if bag.longest is None:
        rate, longest = record.sample_rate_hz, np.empty((0, 3))
    else:
        _, rate, longest = bag.segments[bag.longest]
    notes = list(record.problems.describe())
    implausible = bag.conditioner.counters.implausible
    if implausible:
        notes.append(f'{implausible} samples beyond the plausible {MAX_ABS_ACCEL_MPS2:g} m/s² '
                     '(corrupt, or a wrong unit) were dropped and refilled by interpolation')
    if len(bag.segments) > 1:
        notes.append(f'the stream breaks into {len(bag.segments)} segments; the longest '
                     f'({len(longest)} of {record.n_samples} samples, {len(longest) / rate:.1f} s '
                     f'at {rate:.6g} Hz) is evaluated')
    if bag.conditioner.awaiting_rate:
        notes.append(f'the last {bag.conditioner.awaiting_rate} samples, after a break, are too '
                     'few to estimate their rate (not evaluated)')
    information = InputAccount(
        source=record.source, kind='bag', topic=bag.topic, frame_id=record.frame_id,
        samples_read=record.n_samples, samples_evaluated=len(longest),
        stream=MappingProxyType(bag.conditioner.counters.as_dict()), problems=tuple(notes))
    return longest, rate, information


def read_bag_samples(path: str, topic: str | None, *, progress=None,
                     units: str | None = 'm/s2', frame: str | None = None):
    """The bag's Imu samples on one uniform grid, and what had to be done to get them.

    ``units``: of the bag's linear_acceleration, converted before anything else (None: m/s²,
    checked, see :func:`accel_in_mps2`).

    The samples go through the stream conditioner that the evaluator node uses (so a bag gives
    what the node would give live): gaps up to 0.25 s are filled, implausible values dropped,
    and if the stream breaks (a long gap, a change of rate), the longest segment in time is
    evaluated, at its own rate, and the rest reported.
    """
    return bag_input_account(condition_bag(path, topic, progress=progress, units=units,
                                           frame=frame))


def refuse_implausible(path: str, accel: np.ndarray) -> None:
    """A CSV value beyond the plausible range is refused, naming its row, as a NaN is: a
    whole record has no stream to drop it from without a hole."""
    beyond = np.abs(accel) > MAX_ABS_ACCEL_MPS2
    if beyond.any():
        row, column = np.argwhere(beyond)[0]
        raise UsageError(f'{path}: row {row + 2}, column a{"xyz"[column]}: acceleration '
                         f'{accel[row, column]:.6g} m/s² is beyond the plausible '
                         f'{MAX_ABS_ACCEL_MPS2:g} m/s² (wrong unit, or a corrupt value?)')


def with_input_account(result, accel: np.ndarray, information: InputAccount):
    """``result`` with its ``input`` account: ``information`` plus the notes that only the
    evaluated samples can give (saturation, constant axes). ``evaluate`` and ``batch`` alike."""
    clipped = count_clipped(accel)
    problems = list(information.problems)
    if clipped:
        problems.append(
            f"{clipped} samples sit at their axis' largest magnitude three or more times in a "
            'row: the sensor probably saturated, and the record then under-reads its '
            'vibration')
    if result.constant_axes:
        problems.append('constant (no vibration, a stuck or unconnected axis?): '
                        f"{', '.join(result.constant_axes)}")
    information = dataclasses.replace(information, clipped_samples=clipped,
                                      problems=tuple(problems))
    return dataclasses.replace(result, input=information)


def run(args: argparse.Namespace) -> int:
    """Read, evaluate, print; user errors become :class:`UsageError`."""
    try:
        if is_bag(args.file):
            if args.rate is not None:   # a bag's stamps give its rate: say so, never ignore it
                raise UsageError(f'--rate {args.rate:g}: a bag is timed by its stamps; --rate '
                                 'is for a CSV record without a t column')
            interactive = sys.stderr.isatty() and not args.json
            accel, rate, information = read_bag_samples(
                args.file, args.topic, progress=_progress_printer(interactive),
                units=args.units, frame=args.frame)
            if interactive:
                print(file=sys.stderr)
        else:
            if args.frame is not None:
                raise UsageError(f'--frame {args.frame}: a CSV record has no frames')
            record = read_acceleration_csv(args.file, rate_hz=args.rate)
            accel, rate = accel_in_mps2(record.accel, args.units), record.sample_rate_hz
            refuse_implausible(args.file, accel)
            information = InputAccount(source=record.source, kind='csv',
                                       samples_read=len(accel), samples_evaluated=len(accel))
        options = EvaluationOptions(weighting_x=args.weighting_x, weighting_y=args.weighting_y,
                                    weighting_z=args.weighting_z, k_preset=args.k_preset,
                                    sperling_variant=args.sperling_variant,
                                    remove_gravity_tilt=args.remove_tilt)
        result = evaluate_record(accel, rate, options=options)
    except (RecordFileError, BagError) as error:
        raise UsageError(str(error)) from None
    except AccelerationUnitError as error:
        raise UsageError(f'{args.file}: {error}') from None
    except ComfortError as error:
        raise UsageError(f'{args.file}: {error}') from None
    result = with_input_account(result, accel, information)
    information = result.input
    if args.json:
        print(json.dumps(jsonable(result)))
    else:
        print(format_table(result))
        for note in information.problems:
            print(f'note: {note}')
    return 0
