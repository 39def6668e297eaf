"""Node parameters from the command line and parameter files: integers for floats, typos."""

import pytest
import rclpy
from rclpy.context import Context

from ride_comfort_ros.nodes.comfort_evaluator import PARAMETERS, ComfortEvaluator
from ride_comfort_ros.nodes.parameters import unknown_overrides

pytestmark = pytest.mark.ros


@pytest.fixture
def context_with_arguments():
    """``make(*ros_arguments)``: a context initialised with them, shut down afterwards."""
    contexts = []

    def make(*ros_arguments):
        context = Context()
        rclpy.init(context=context, args=['--ros-args', *ros_arguments])
        contexts.append(context)
        return context

    yield make
    for context in contexts:
        rclpy.try_shutdown(context=context)


def test_an_integer_for_a_float_parameter_is_that_number(context_with_arguments):
    # '-p window_s:=20' is an integer literal, which rclpy refuses for a double parameter.
    context = context_with_arguments('-p', 'window_s:=20', '-p', 'hop_s:=2')
    evaluator = ComfortEvaluator(context=context)
    try:
        assert evaluator.values['window_s'] == 20.0
        assert isinstance(evaluator.values['window_s'], float)
        assert evaluator.get_parameter('hop_s').value == 2.0
    finally:
        evaluator.destroy_node()


def test_a_misspelt_parameter_in_a_file_is_warned_about(context_with_arguments, tmp_path,
                                                        capfd):
    params = tmp_path / 'evaluator.yaml'
    params.write_text('comfort_evaluator:\n  ros__parameters:\n    windw_s: 30.0\n')
    evaluator = ComfortEvaluator(context=context_with_arguments('--params-file', str(params)))
    try:
        logged = capfd.readouterr().err
        assert "'windw_s' is not a parameter of comfort_evaluator" in logged
        assert "did you mean 'window_s'?" in logged
        assert evaluator.values['window_s'] == 20.0  # the default: the typo changed nothing
    finally:
        evaluator.destroy_node()


def test_ros_own_parameters_are_not_called_unknown():
    names = ['use_sim_time', 'qos_overrides./imu.subscription.depth', 'window_s', 'windw_s']
    assert unknown_overrides(PARAMETERS, names) == ['windw_s']


def test_the_evaluator_says_what_it_evaluates_at_start_up(context_with_arguments, capfd):
    evaluator = ComfortEvaluator(context=context_with_arguments(
        '-p', 'window_s:=10.0', '-p', 'expected_frame_id:=imu_link', '-r', 'imu:=/car/imu'))
    try:
        logged = capfd.readouterr().err
        line = next(line for line in logged.splitlines() if 'evaluating' in line)
        assert '/car/imu' in line and "frame 'imu_link'" in line and 'window 10 s' in line
        assert 'rate estimated from the stamps' in line
    finally:
        evaluator.destroy_node()
