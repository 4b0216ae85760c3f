"""launch_testing test of ``launch/simulator.launch.py``, the way ROS packages test their launch files.

    launch_test tests/launch/test_simulator_launch.py      # in a sourced Jazzy env, package built

``.ci/run`` runs it after ``colcon build``; under plain pytest without launch_testing it skips.
The launch file starts the installed ``simulator`` under a namespace with the shipped params file;
the test sees its ``/diagnostics`` and its namespaced parameters through rclpy, then launch stops it
(SIGINT, as at Ctrl-C) and the node must exit 0.
"""

import os
import time
import unittest

import pytest

pytest.importorskip('launch_testing', reason='launch_testing is not importable: source a '
                                               'ROS 2 Jazzy environment (.ci/run does)')
import launch_testing.actions  # noqa: E402
import launch_testing.asserts  # noqa: E402
import rclpy  # noqa: E402
from ament_index_python.packages import get_package_share_directory  # noqa: E402
from launch.actions import IncludeLaunchDescription  # noqa: E402
from launch.launch_description_sources import PythonLaunchDescriptionSource  # noqa: E402

import launch  # noqa: E402

NAMESPACE = 'lt_davit'


@pytest.mark.launch_test
def generate_test_description():
    launch_file = os.path.join(get_package_share_directory('multistring_sim'), 'launch', 'simulator.launch.py')
    included = IncludeLaunchDescription(PythonLaunchDescriptionSource(launch_file),
                                        launch_arguments={'namespace': NAMESPACE, 'use_sim_time': 'false'}.items())
    return launch.LaunchDescription([included, launch_testing.actions.ReadyToTest()])


class TestSimulatorComesUp(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rclpy.init()
        cls.node = rclpy.create_node('launch_test_probe')

    @classmethod
    def tearDownClass(cls):
        cls.node.destroy_node()
        rclpy.shutdown()

    def test_node_logs_its_start(self, proc_output):
        proc_output.assertWaitFor('simulator: two_string', timeout=60)

    def test_node_publishes_diagnostics_under_its_name(self):
        from diagnostic_msgs.msg import DiagnosticArray
        got = []
        sub = self.node.create_subscription(DiagnosticArray, '/diagnostics', got.append, 10)
        try:
            end = time.monotonic() + 60
            while not got and time.monotonic() < end:
                rclpy.spin_once(self.node, timeout_sec=0.1)
        finally:
            self.node.destroy_subscription(sub)
        self.assertTrue(got, 'no /diagnostics within 60 s')
        self.assertEqual(got[0].status[0].hardware_id, f'/{NAMESPACE}/simulator')

    def test_parameters_come_from_the_shipped_params_file(self):
        from rcl_interfaces.srv import GetParameters
        client = self.node.create_client(GetParameters, f'/{NAMESPACE}/simulator/get_parameters')
        try:
            self.assertTrue(client.wait_for_service(timeout_sec=60))
            future = client.call_async(GetParameters.Request(names=['use_sim_time', 'geometry.preset']))
            rclpy.spin_until_future_complete(self.node, future, timeout_sec=30)
            values = future.result().values
        finally:
            self.node.destroy_client(client)
        self.assertEqual([values[0].bool_value, values[1].string_value], [False, 'two_string'])


@launch_testing.post_shutdown_test()
class TestSimulatorStopsCleanly(unittest.TestCase):

    def test_exit_code_is_0_after_launch_stops_it(self, proc_info):
        launch_testing.asserts.assertExitCodes(proc_info)
