"""One definition and one default per parameter (core/schema.py): the ROS parameter table,
the offline Case, the command-line flags and the Python API (Block, ModelOptions,
MonitoredObject, RiskThresholds) take it from there and agree wherever they share one."""

import dataclasses
import inspect

from rocking_monitor.analysis.case import Case
from rocking_monitor.cli import analyze
from rocking_monitor.cli.main import parser
from rocking_monitor.core import Block, ModelOptions
from rocking_monitor.core.monitor import MonitoredObject, RiskThresholds
from rocking_monitor.core.schema import DEFAULT, OBJECT_PARAMS
from rocking_monitor.io import params as table

# "same as mu_s / mu_k": None in Python, -1 in ROS (a ROS parameter cannot be None)
SAME_AS = {None: -1.0}


def _python_defaults():
    out = {}
    for cls in (Block, ModelOptions, MonitoredObject, RiskThresholds):
        for name, p in inspect.signature(cls).parameters.items():
            if p.default is not inspect.Parameter.empty:
                out[name] = p.default
    return out


def test_ros_table_case_and_api_share_their_defaults():
    case = {f.name: f.default for f in dataclasses.fields(Case)}
    api = _python_defaults()
    ros = {p.name: p.default for p in table.OBJECT_PARAMS}
    shared = 0
    for name, value in ros.items():
        for other in (case, api):
            if name in other:
                assert SAME_AS.get(other[name], other[name]) == value, name
                shared += 1
    assert shared >= 20
    assert table.OBJECT_PARAMS is OBJECT_PARAMS  # the node declares the schema's parameters
    for name, value in DEFAULT.items():
        for other in (case, api):
            if name in other:
                assert other[name] == value, name
    assert case['width'] == ros['width'] and case['height'] == ros['height']


def test_command_line_flags_take_the_case_defaults():
    case = {f.name: f.default for f in dataclasses.fields(Case)}
    for name, _, default, _ in analyze.CASE_FIELDS:
        assert default == case[name], name
    sub = parser()._subparsers._group_actions[0].choices
    simulate = {a.dest: a.default for a in sub['simulate']._actions}
    for name in ('width', 'height', 'mu_s', 'mu_k', 'A_h', 'A_v', 'Omega'):
        assert simulate[name] == case[name], name


def test_node_settings_and_the_core_s_settings_share_their_defaults():
    """Every node-level parameter that sets a core setting (the monitor's, the forecast's,
    the alerts') has that setting's default: a node started without a parameters file and
    the Python API behave alike."""
    from rocking_monitor.core.forecast import ForecastAlertSettings, ForecastSettings
    from rocking_monitor.core.monitor import MonitorSettings
    from rocking_monitor.core.output_rules import AlertSettings
    node = {p.name: p.default for p in table.NODE_PARAMS}
    pairs = {MonitorSettings: {'gravity_included': 'gravity_included', 'max_gap': 'max_gap',
                               'max_accel': 'max_accel', 'deck_rotation': 'deck_rotation',
                               'rotation_filter': 'rotation_filter'},
             ForecastSettings: {f: f'forecast_{f}' for f in (
                 'window', 'min_window', 'horizon', 'members', 'period', 'dt', 'max_order',
                 'step_tau', 'seed')},
             ForecastAlertSettings: {'alert_probability': 'forecast_alert_probability',
                                     'critical_probability': 'forecast_critical_probability'},
             AlertSettings: {'deadband': 'alert_deadband', 'on_delay': 'alert_on_delay',
                             'off_delay': 'alert_off_delay'}}
    checked = 0
    for cls, names in pairs.items():
        defaults = {f.name: f.default for f in dataclasses.fields(cls)}
        for field, param in names.items():
            assert node[param] == defaults[field], (cls.__name__, field, param)
            checked += 1
    settings = MonitorSettings()
    assert (node['imu_x'], node['imu_y'], node['imu_z']) == settings.imu_position
    assert (node['imu_roll'], node['imu_pitch'], node['imu_yaw']) == settings.imu_mounting
    assert checked == 19
