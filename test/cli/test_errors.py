"""The command prints a user's error as one line and lets a bug show its traceback."""

import pytest

from ride_comfort_ros import cli
from ride_comfort_ros.analysis.errors import AnalysisError
from ride_comfort_ros.comfort.errors import ComfortError
from ride_comfort_ros.errors import RideComfortError
from ride_comfort_ros.io.errors import BagError
from ride_comfort_ros.report.errors import ReportError
from ride_comfort_ros.resources import ConfigNotFoundError
from ride_comfort_ros.roughness.errors import RoughnessError
from ride_comfort_ros.vehicles.errors import VehicleModelError, VehicleSpeedError


@pytest.mark.parametrize('error', [AnalysisError, ComfortError, BagError, ReportError,
                                   ConfigNotFoundError, RoughnessError, VehicleModelError,
                                   VehicleSpeedError, cli.UsageError])
def test_every_subpackage_error_derives_from_the_root(error):
    assert issubclass(error, RideComfortError)


def _run_with_handler(monkeypatch, raised):
    """``ride-comfort modes`` whose handler raises ``raised`` (registered at parser build)."""
    from ride_comfort_ros.cli import modes

    def handler(args):
        raise raised

    monkeypatch.setattr(modes, 'run', handler)
    return cli.main(['modes', '--vehicle', 'four_wheeler'])


def test_a_user_error_is_one_line_and_exit_status_2(monkeypatch, capsys):
    assert _run_with_handler(monkeypatch, VehicleModelError('bodies.x.mass: negative')) == 2
    assert capsys.readouterr().err.strip() == \
        'ride-comfort modes: error: bodies.x.mass: negative'


def test_a_missing_file_named_by_the_user_is_one_line(monkeypatch, capsys):
    missing = FileNotFoundError(2, 'No such file or directory', '/no/such/ride.csv')
    assert _run_with_handler(monkeypatch, missing) == 2
    assert '/no/such/ride.csv' in capsys.readouterr().err


@pytest.mark.parametrize('bug', [ValueError('a bug'), KeyError('iso2631'),
                                 OSError('no file involved')])
def test_a_bug_shows_its_traceback(monkeypatch, bug):
    with pytest.raises(type(bug)):
        _run_with_handler(monkeypatch, bug)
