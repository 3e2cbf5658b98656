"""``ros2 param describe`` and ``ros2 param set`` as a ROS user meets them (issue 15, item 5:
the first step).

Every node of the graph runs in its own process; a client node calls their parameter services
(``list_parameters``, ``describe_parameters``, ``set_parameters``, what ``ros2 param`` calls).
Every parameter a node declares (rclpy's own ``use_sim_time`` and
``start_type_description_service`` aside) has a description — its parameter class's docstring
entry — and, when that entry gives a unit, the unit in ``additional_constraints``; each is
read-only, and setting one at run time is refused with a reason. No parameter can be set live
yet (that is the next step of item 5).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, ListParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor

from puppet_graph.param_docs import field_docs, field_unit
from puppet_graph.processes import NodeProcess, child_env

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / 'bags/reference/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
RCLPY_OWN = {'use_sim_time', 'start_type_description_service'}

#: node → (package, parameters it needs to start and stay up, a float parameter to set)
NODES: dict[str, tuple[str, dict[str, object], str]] = {
    'replay': ('mocap_bridge', {'serve': True}, 'rate_scale'),
    'record': ('puppet_graph', {}, 'flush_period_s'),
    'bag_replay': ('mocap_bridge', {'bag': str(BAG), 'start_delay': 120.0}, 'rate_scale'),
    'ik_mapper': ('retarget_core', {}, 'rate_hz'),
    'joint_limit_scaler': ('limit_filters', {}, 'margin'),
    'velocity_limiter': ('limit_filters', {}, 'default_k_s'),
    'db_sim': ('db_sim_robot', {}, 'stale_timeout_s'),
    'learner': ('tracking_learner', {}, 'gain'),
}


def test_field_docs_read_the_attributes_section() -> None:
    class Example:
        """An example.

        Attributes:
            rate_hz: frames per second [Hz], at most
                10 000.
            name: a name.

        Raises:
            ValueError: never.
        """

    docs = field_docs(Example)
    assert docs == {'rate_hz': 'frames per second [Hz], at most 10 000.', 'name': 'a name.'}
    assert field_unit(docs['rate_hz']) == 'Hz' and field_unit(docs['name']) == ''


def _call(executor: Any, client: Any, request: Any, timeout: float = 30.0) -> Any:
    """The service's answer, asking again every 5 s until ``timeout``: a response sent before
    the server has matched this client's reply reader is dropped (rmw_fastrtps logs "failed
    to send response (timeout)"), as ``ros2 param`` would have to retry too."""
    deadline = time.monotonic() + timeout
    assert client.wait_for_service(timeout_sec=timeout), client.srv_name
    while time.monotonic() < deadline:
        future = client.call_async(request)
        executor.spin_until_future_complete(future, timeout_sec=5.0)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    raise AssertionError(f'{client.srv_name}: no answer in {timeout:g} s')


@pytest.mark.timeout(480)
def test_every_parameter_is_described_and_refuses_a_live_set(
    tmp_path: Path, ros_domain: int
) -> None:
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    overrides = {'record': {'output_dir': str(tmp_path / 'bags')}}
    processes = [
        NodeProcess(
            package,
            name,
            log_dir=tmp_path,
            env=env,
            params={**params, **overrides.get(name, {})},
        ).start()
        for name, (package, params, _) in NODES.items()
    ]
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = rclpy.create_node('param_client', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    found: dict[str, list[str]] = {}
    try:
        for name, (_, _, settable) in NODES.items():
            listed = _call(  # a node answers once it spins: after its start-up (numba
                executor,  # compiles the filters on a fresh clone: a minute or more)
                node.create_client(ListParameters, f'/{name}/list_parameters'),
                ListParameters.Request(),
                timeout=180.0,
            )
            names = [n for n in listed.result.names if n not in RCLPY_OWN]
            assert settable in names, (name, names)
            described = _call(
                executor,
                node.create_client(DescribeParameters, f'/{name}/describe_parameters'),
                DescribeParameters.Request(names=names),
            )
            missing = []
            for d in described.descriptors:
                if (
                    not d.description
                    or not d.read_only
                    or 'start-up' not in (d.additional_constraints)
                ):
                    missing.append(d.name)
                unit = field_unit(d.description)
                if unit:
                    assert f'unit: {unit}' in d.additional_constraints, (name, d.name)
            assert not missing, f'{name}: parameters without a description: {missing}'
            found[name] = names
            value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=1.0)
            result = _call(
                executor,
                node.create_client(SetParameters, f'/{name}/set_parameters'),
                SetParameters.Request(parameters=[ParameterMsg(name=settable, value=value)]),
            )
            (outcome,) = result.results
            assert not outcome.successful and outcome.reason, (name, outcome)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
        for process in processes:
            process.stop()
    assert set(found) == set(NODES)
    print({name: len(names) for name, names in found.items()})
