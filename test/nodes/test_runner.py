"""Every node's console script refuses arguments rcl cannot parse with one line and exit
status 2, run as a user runs it (issue 14, item 8: these were RCLError tracebacks, rc 1)."""

from pathlib import Path
import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros

BIN = Path(sys.executable).parent


@pytest.mark.parametrize(('node', 'ros_arguments', 'named'), [
    ('comfort_evaluator', ['-p', 'window_s:=[1,2'], "'-p window_s:=[1,2'"),
    ('comfort_evaluator', ['-p', 'window_s:='], "'-p window_s:='"),
    ('bag_replay', ['-p', 'bag:='], "'-p bag:='"),
    ('vehicle_dynamics', ['--params-file', '/nonexistent.yaml'], '/nonexistent.yaml'),
    ('roughness_publisher', ['-r', 'roughness:='], "'-r roughness:='"),
    ('comfort_evaluator', ['--no-such-option'], '--no-such-option'),
])
def test_malformed_ros_arguments_are_one_line_and_exit_status_2(node, ros_arguments, named,
                                                                 ros_environment):
    executable = BIN / node
    if not executable.exists():
        pytest.skip(f'{executable} is not installed (pip install -e .)')
    done = subprocess.run([str(executable), '--ros-args', *ros_arguments],
                          env=ros_environment, capture_output=True, text=True, timeout=30)
    assert done.returncode == 2, done.stderr
    output = (done.stdout + done.stderr).strip().splitlines()
    assert len(output) == 1, output   # rcl's own "Failed to parse" log line is held back
    assert 'cannot start' in output[0] and named in output[0]
