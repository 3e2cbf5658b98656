"""``ros2 param describe`` and ``ros2 param set`` as a ROS user meets them (issue 15, item 5).

Every node of the graph runs in its own process; a client node calls their parameter services
(``list_parameters``, ``describe_parameters``, ``set_parameters``, ``get_parameters``, what
``ros2 param`` calls). Every parameter a node declares (rclpy's own ``use_sim_time`` and
``start_type_description_service`` aside) has a description — its parameter class's docstring
entry — and, when that entry gives a unit, the unit in ``additional_constraints``; every numeric
one has its range there too (and as rclpy's ``floating_point_range`` / ``integer_range`` where
both ends are finite). A parameter read at start-up is read-only and a set is refused with the
reason; a live one (:data:`LIVE`) takes a value inside its range, which the node then uses
(its log says so), and refuses one outside with the range.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor

from puppet_graph.param_spec import field_docs, field_unit
from puppet_graph.processes import NodeProcess, child_env

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / 'bags/reference/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
RCLPY_OWN = {'use_sim_time', 'start_type_description_service'}

#: node → (package, parameters it needs to start and stay up, a float parameter read at start-up)
NODES: dict[str, tuple[str, dict[str, object], str]] = {
    'replay': ('mocap_bridge', {'serve': True}, 'rate_scale'),
    'record': ('puppet_graph', {}, 'flush_period_s'),
    'bag_replay': ('mocap_bridge', {'bag': str(BAG), 'start_delay': 120.0}, 'rate_scale'),
    'ik_mapper': ('retarget_core', {}, 'rate_hz'),
    'joint_limit_scaler': ('limit_filters', {}, 'recovery_s'),
    'velocity_limiter': ('limit_filters', {}, 'default_k_s'),
    'db_sim': ('db_sim_robot', {}, 'stale_timeout_s'),
    'learner': ('tracking_learner', {}, 'idle_timeout_s'),
}


#: node → (a live parameter, a value inside its range, values it refuses → the reason's
#: words: rclpy's check of the descriptor's closed range, then the class's own open one)
LIVE = {
    'learner': ('gain', 0.5, {2.5: 'gain out of range', 2.0: 'expected 0 < gain < 2'}),
    'joint_limit_scaler': ('margin', 0.3, {1.5: 'margin out of range'}),
}
#: every parameter that may change live, per node (all others are read at start-up)
LIVE_NAMES = {
    'learner': {'gain', 'lowpass_hz', 'actuator_lag_s'},
    'joint_limit_scaler': {'margin'},
}
NUMERIC = (ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_INTEGER)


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
def test_every_parameter_is_described_and_only_live_ones_can_be_set(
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
    live_set: dict[str, str] = {}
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
                live = d.name in LIVE_NAMES.get(name, set())
                fixed = d.read_only and 'start-up' in d.additional_constraints
                settable_live = not d.read_only and 'ros2 param set' in d.additional_constraints
                if not d.description or not (settable_live if live else fixed):
                    missing.append(d.name)
                unit = field_unit(d.description)
                if unit:
                    assert f'unit: {unit}' in d.additional_constraints, (name, d.name)
                if d.type in NUMERIC:
                    assert 'range: ' in d.additional_constraints, (name, d.name)
                ranges = [*d.floating_point_range, *d.integer_range]
                assert len(ranges) <= 1 and all(r.from_value <= r.to_value for r in ranges)
            assert not missing, f'{name}: parameters not described as they should be: {missing}'
            found[name] = names
            setter = node.create_client(SetParameters, f'/{name}/set_parameters')
            value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=1.0)
            result = _call(
                executor,
                setter,
                SetParameters.Request(parameters=[ParameterMsg(name=settable, value=value)]),
            )
            (outcome,) = result.results
            assert not outcome.successful and outcome.reason, (name, outcome)
            if name in LIVE:
                live_name, good, refused = LIVE[name]
                for wanted, ok in (*((bad, False) for bad in refused), (good, True)):
                    value = ParameterValue(
                        type=ParameterType.PARAMETER_DOUBLE, double_value=wanted
                    )
                    request = SetParameters.Request(
                        parameters=[ParameterMsg(name=live_name, value=value)]
                    )
                    (outcome,) = _call(executor, setter, request).results
                    assert outcome.successful == ok, (name, wanted, outcome)
                    assert ok or refused[wanted] in outcome.reason, outcome.reason
                got = _call(
                    executor,
                    node.create_client(GetParameters, f'/{name}/get_parameters'),
                    GetParameters.Request(names=[live_name]),
                )
                assert got.values[0].double_value == good, got
                live_set[name] = f'set {live_name} = {good}'
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
        for process in processes:
            process.stop()
    assert set(found) == set(NODES) and set(live_set) == set(LIVE)
    for name, line in live_set.items():  # the node took the new value
        logs = ''.join(p.read_text(errors='replace') for p in tmp_path.rglob(f'{name}*.log'))
        assert line in logs, (name, line)
    print({name: len(names) for name, names in found.items()})
