"""The parameter table: one declarative list that the ROS node, the YAML files and the
ROS-free tools (replay) all use.

A parameters file is an ordinary ROS 2 parameters YAML file; the shipped one is keyed ``/**`` so
a node of any name or namespace (``-r __node:=...``, ``-r __ns:=...``) applies it::

    /**:
      ros__parameters:
        input_topic: imu/data
        objects: [generator, container]
        generator: {width: 1.0, height: 4.0, mu_s: 0.35, mu_k: 0.3}

Per-object parameters live under the object's name. Floats must be written with a decimal
point (``1.0``, not ``1``): ROS's parser is strict about types.
"""

from __future__ import annotations

import difflib
import math
import pathlib

import yaml

from rocking_monitor.core import schema
from rocking_monitor.core.block import Block, ModelOptions
from rocking_monitor.core.forecast import ForecastAlertSettings, ForecastSettings
from rocking_monitor.core.monitor import (
    MonitoredObject,
    MonitorSettings,
    RiskThresholds,
    lever_arm_problem,
)
from rocking_monitor.core.output_rules import MAX_DEADBAND, AlertSettings
from rocking_monitor.core.schema import Param

NODE_NAME = 'rocking_monitor'


NODE_PARAMS = (
    Param('input_type', 'imu', '', 'deck input message: imu (sensor_msgs/Imu) or accel '
          '(geometry_msgs/AccelStamped)', choices=('imu', 'accel')),
    Param('input_topic', 'imu/data', '', 'deck acceleration topic (relative names follow '
          'the node namespace)'),
    Param('gravity_included', True, '', 'input is specific force including gravity (raw '
          'accelerometer: +9.81 on z at rest); false for acceleration without gravity'),
    Param('deck_rotation', 'off', '', "the deck's angular acceleration in the rocking "
          "equations (spec §9 Euler moment): off, gyro (Imu angular_velocity, differentiated "
          "between samples) or angular_accel (AccelStamped accel.angular)",
          choices=('off', 'gyro', 'angular_accel')),
    Param('rotation_filter', 0.05, 's', "time constant of the low-pass filter on the deck's "
          'angular acceleration (0: none)', low=0.0, high=10.0),
    Param('imu_x', 0.0, 'm', "the IMU's position along the deck's x axis (forward; deck frame "
          'frame_id, REP-103); objects away from it are excited where they stand',
          low=-schema.POSITION_LIMIT, high=schema.POSITION_LIMIT),
    Param('imu_y', 0.0, 'm', "the IMU's position along the deck's y axis (to port)",
          low=-schema.POSITION_LIMIT, high=schema.POSITION_LIMIT),
    Param('imu_z', 0.0, 'm', "the IMU's height along the deck's z axis (up)",
          low=-schema.POSITION_LIMIT, high=schema.POSITION_LIMIT),
    Param('imu_roll', 0.0, 'rad', "the IMU's mounting: roll of its axes against the deck's "
          '(fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll), v_deck = R v_imu)',
          low=-math.pi, high=math.pi),
    Param('imu_pitch', 0.0, 'rad', "the IMU's mounting: pitch of its axes against the deck's",
          low=-math.pi / 2.0, high=math.pi / 2.0),
    Param('imu_yaw', 0.0, 'rad', "the IMU's mounting: yaw of its axes against the deck's",
          low=-math.pi, high=math.pi),
    Param('input_queue_depth', 50, 'samples', 'subscription queue depth (sensor-data QoS)',
          low=1, high=10000),
    Param('max_gap', 0.5, 's', 'a longer gap between stamps restarts the objects from rest',
          low=1e-3, high=3600.0, read_only=False),
    Param('max_accel', 49.03325, 'm/s^2', 'samples beyond this (any axis, gravity removed) '
          'are rejected as implausible', low=0.1, high=1e4, read_only=False),
    Param('publish_every', 1, 'samples', 'publish states every n-th accepted sample',
          low=1, high=100000, read_only=False),
    Param('alert_period', 1.0, 's', 'steady re-publication period of risk alerts',
          low=0.01, high=3600.0, read_only=False),
    Param('alert_deadband', 0.1, '1', 'an alert level clears only below its thresholds '
          'lowered by this fraction (energy, theta/psi, clearance)', low=0.0,
          high=MAX_DEADBAND,
          read_only=False),
    Param('alert_on_delay', 0.0, 's', 'a rise of the alert level (below CRITICAL) must hold '
          'this long; CRITICAL and OVERTURNED are never delayed', low=0.0, high=600.0,
          read_only=False),
    Param('alert_off_delay', 5.0, 's', 'a fall of the alert level must hold this long',
          low=0.0, high=3600.0, read_only=False),
    Param('publish_array', True, '', 'publish ~/state_array (every object in one message) '
          'at every accepted sample, whatever publish_every says'),
    Param('diagnostics_period', 1.0, 's', 'period of /diagnostics', low=0.01, high=3600.0),
    Param('silence_warn', 1.0, 's', '/diagnostics goes WARN when no deck sample has arrived '
          'for this long (also before the first)', low=0.01, high=3600.0, read_only=False),
    Param('silence_error', 5.0, 's', '/diagnostics goes ERROR when no deck sample has '
          'arrived for this long', low=0.01, high=3600.0, read_only=False),
    Param('max_stamp_lag', 1.0, 's', '/diagnostics goes ERROR when a sample arrives this '
          'much later than its header stamp (0: no limit; for sensors whose clock is not '
          'synchronized)', low=0.0, high=3600.0, read_only=False),
    Param('frame_id', 'deck_link', '', 'the deck frame: frame_id of the published states; '
          'an input whose non-empty frame_id differs is reported (log, /diagnostics WARN)'),
    Param('record_path', '', '', 'where to record inputs and outputs: a path ending in .mcap '
          'is one MCAP file, any other a rosbag2 bag folder (empty: off)'),
    Param('record_split_seconds', 0.0, 's', 'start a new numbered file after this much '
          'recording time (0: never)', low=0.0, high=1e7),
    Param('record_split_megabytes', 0.0, 'MB', 'start a new numbered file after this size '
          '(0: never)', low=0.0, high=1e6),
    Param('rerun_mode', 'off', '', 'live Rerun views: off, save (to rerun_path), spawn (a '
          'viewer) or serve (gRPC, for a viewer that connects)',
          choices=('off', 'save', 'spawn', 'serve')),
    Param('rerun_path', 'rocking_monitor.rrd', '', '.rrd file for rerun_mode save'),
    Param('rerun_draw_rate', 20.0, 'Hz', 'how often the block and phase trail are drawn',
          low=0.1, high=1000.0),
    Param('forecast_enabled', True, '', 'publish ~/forecast: the ensemble forecast of '
          'overturning and sliding (docs/model.md)'),
    Param('forecast_window', 600.0, 's', 'deck input the forecast\'s deck model is fitted to',
          low=10.0, high=86400.0),
    Param('forecast_min_window', 120.0, 's', 'no forecast from less input (flagged '
          'WINDOW_SHORT until forecast_window is full)', low=10.0, high=86400.0),
    Param('forecast_horizon', 600.0, 's', 'how far ahead the forecast looks', low=1.0,
          high=86400.0),
    Param('forecast_members', 200, 'members', 'deck futures drawn per forecast', low=1,
          high=100000),
    Param('forecast_period', 60.0, 's', 'a forecast at the first accepted sample of each '
          'period of stamps', low=1.0, high=86400.0),
    Param('forecast_dt', 0.25, 's', 'coarsest bin width of the deck model (the input is '
          'averaged over bins; each forecast takes the coarsest width that holds the '
          "input's motion)", low=0.01, high=10.0),
    Param('forecast_dt_min', 0.05, 's', 'finest bin width of the deck model (forecast_dt '
          'must be a whole multiple; forecast_dt if finer)', low=0.01, high=10.0),
    Param('forecast_max_order', 40, '', 'highest order of the deck model tried (BIC picks)',
          low=1, high=200),
    Param('forecast_step_tau', 0.05, '1', "the members' RK4 step (normalized; an object's "
          'own step if coarser)', low=1e-4, high=0.05),
    Param('forecast_seed', 0, '', 'seed of the members (with the forecast\'s own input)',
          low=0, high=2 ** 31 - 1),
    Param('forecast_threads', 0, 'threads', 'threads of the forecast process (0: every core '
          'but one)', low=0, high=1024),
    Param('forecast_alert_probability', 0.1, '1', 'P(overturn) or P(clearance) that raises a '
          'WARNING on ~/forecast_alerts', low=1e-6, high=1.0),
    Param('forecast_critical_probability', 0.5, '1', 'P(overturn) that raises a CRITICAL on '
          '~/forecast_alerts', low=1e-6, high=1.0),
    Param('objects', ['object'], '', 'names of the monitored objects; each has its own '
          'parameters under its name'),
)

OBJECT_PARAMS = schema.OBJECT_PARAMS

NODE_TABLE = {p.name: p for p in NODE_PARAMS}
OBJECT_TABLE = {p.name: p for p in OBJECT_PARAMS}


class ConfigError(ValueError):
    """A parameters file or value that cannot be used; the message says what and why."""


# Parameters every rclpy node has, or that ROS itself reads: never ours to refuse.
ROS_OWN = ('use_sim_time', 'start_type_description_service')


def _did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f'; did you mean {close[0]!r}?' if close else ''


def check_names(flat: dict) -> None:
    """Refuse what ROS would silently ignore or refuse with a traceback: unknown node
    parameters, unknown per-object keys, keys under an object not in ``objects`` (each with a
    did-you-mean), and a whole number where a float is declared (ROS's parser is strict:
    write ``1.0``). ``flat`` holds the dotted names and values as given (a params file or
    the node's overrides). Raises ConfigError."""
    objects = flat.get('objects', NODE_TABLE['objects'].default)
    if objects is None or objects == []:
        # a params file's `objects: []` reaches here as None: ROS cannot type an empty list
        raise ConfigError('parameter objects is empty: give the names of the objects to '
                          'monitor, e.g. objects: [generator]')
    if not (isinstance(objects, list) and all(isinstance(o, str) for o in objects)):
        raise ConfigError(f'parameter objects: expected a list of names (got {objects!r})')
    for name, value in flat.items():
        if name in ROS_OWN or name.startswith('qos_overrides.'):
            continue
        obj, dot, key = name.partition('.')
        if not dot:
            if name not in NODE_TABLE:
                hint = _did_you_mean(name, NODE_TABLE)
                if not hint and name in OBJECT_TABLE:
                    hint = '; per-object parameters go under the object\'s name'
                raise ConfigError(f'unknown parameter {name!r}{hint} (accepted: '
                                  f'{", ".join(sorted(NODE_TABLE))})')
            param = NODE_TABLE[name]
        else:
            if obj not in objects:
                raise ConfigError(f'parameter {name}: {obj!r} is not in objects {objects}'
                                  f'{_did_you_mean(obj, objects)}')
            if key not in OBJECT_TABLE:
                raise ConfigError(f'unknown parameter {name!r}{_did_you_mean(key, OBJECT_TABLE)}'
                                  f' (accepted for an object: {", ".join(sorted(OBJECT_TABLE))})')
            param = OBJECT_TABLE[key]
        if (isinstance(param.default, float) and isinstance(value, int)
                and not isinstance(value, bool)):
            raise ConfigError(f'parameter {name}: expected a float, got the integer {value!r}; '
                              f'write {value}.0')


def load_yaml(path: pathlib.Path | str, node_name: str = NODE_NAME) -> dict:
    """The ``ros__parameters`` of ``node_name`` (or of ``/**``) from a ROS 2 params file."""
    path = pathlib.Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f'parameters file {path} does not exist') from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise ConfigError(f'parameters file {path} is not readable YAML: {err}') from None
    if not isinstance(data, dict):
        raise ConfigError(f'parameters file {path}: expected "{node_name}: ros__parameters: '
                          '..." at the top level')
    params: dict = {}
    for key in ('/**', node_name, '/' + node_name):
        section = data.get(key)
        if isinstance(section, dict) and isinstance(section.get('ros__parameters'), dict):
            params.update(section['ros__parameters'])
    if not params:
        raise ConfigError(f'parameters file {path}: no "{node_name}: ros__parameters:" '
                          f'section (found {", ".join(map(str, data)) or "nothing"})')
    return params


def flatten(params: dict, prefix: str = '') -> dict:
    """Nested dicts to ROS's dotted names: ``{'a': {'b': 1}} -> {'a.b': 1}``."""
    flat = {}
    for key, value in params.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            flat.update(flatten(value, name + '.'))
        else:
            flat[name] = value
    return flat


def node_values(flat: dict) -> dict:
    """Validated node-level values, defaults filled in."""
    values = {}
    for p in NODE_PARAMS:
        values[p.name] = p.check(flat.get(p.name, p.default))
    names = values['objects']
    if not names or len(set(names)) != len(names):
        raise ConfigError(f'parameter objects: must list unique names (got {names!r})')
    return values


def object_values(flat: dict, name: str) -> dict:
    """Validated parameters of object ``name`` with defaults filled in."""
    known = {f'{name}.{p}' for p in OBJECT_TABLE}
    unknown = sorted(k for k in flat if k.startswith(name + '.') and k not in known)
    if unknown:
        raise ConfigError(f'unknown parameter {unknown[0]} (accepted: '
                          f'{", ".join(sorted(OBJECT_TABLE))})')
    return {p.name: p.check(flat.get(f'{name}.{p.name}', p.default), prefix=name + '.')
            for p in OBJECT_PARAMS}


def build_object(name: str, v: dict) -> MonitoredObject:
    """A :class:`MonitoredObject` from validated object values (ConfigError if inconsistent)."""
    mu_s = v['mu_s']
    mu_k = mu_s if v['mu_k'] < 0 else v['mu_k']
    restitution: float | str = v['restitution']
    if restitution != 'auto':
        try:
            restitution = float(restitution)
        except ValueError:
            raise ConfigError(f"parameter {name}.restitution: must be 'auto' or a number in "
                              f'[0, 1] (got {restitution!r})') from None
    try:
        block = Block(v['width'], v['height'], mu_s=mu_s, mu_k=mu_k,
                      mu_s_impact=None if v['mu_s_impact'] < 0 else v['mu_s_impact'],
                      mu_k_impact=None if v['mu_k_impact'] < 0 else v['mu_k_impact'],
                      restitution=restitution)
        options = ModelOptions(rocking_impact=v['rocking_impact'],
                               friction_impact=v['friction_impact'],
                               overturning=v['overturning'], step_tau=v['step_tau'])
        thresholds = RiskThresholds(v['warning_energy'], v['critical_energy'],
                                    v['warning_theta_norm'], v['critical_theta_norm'])
        return MonitoredObject(name, block, yaw=v['yaw'], clearance=v['clearance'],
                               options=options, thresholds=thresholds,
                               position=(v['x'], v['y'], v['z']), depth=v['depth'])
    except ValueError as err:
        raise ConfigError(f'object {name}: {err}') from None


def monitor_config(flat: dict) -> tuple[dict, list[MonitoredObject], MonitorSettings]:
    """Node values, objects and monitor settings from flat parameters (ConfigError if bad)."""
    try:
        node = node_values(flat)
        objects = [build_object(n, object_values(flat, n)) for n in node['objects']]
    except ConfigError:
        raise
    except ValueError as err:
        raise ConfigError(str(err)) from None
    forecast_settings(node)  # inconsistent forecast settings are refused up front
    if node['silence_warn'] > node['silence_error']:
        raise ConfigError(f'parameter silence_warn ({node["silence_warn"]} s) must be <= '
                          f'silence_error ({node["silence_error"]} s): WARN comes before '
                          'ERROR')
    settings = MonitorSettings(gravity_included=node['gravity_included'],
                               max_gap=node['max_gap'], max_accel=node['max_accel'],
                               deck_rotation=node['deck_rotation'],
                               rotation_filter=node['rotation_filter'],
                               imu_position=(node['imu_x'], node['imu_y'], node['imu_z']),
                               imu_mounting=(node['imu_roll'], node['imu_pitch'],
                                             node['imu_yaw']))
    problem = lever_arm_problem(objects, settings)
    if problem:
        raise ConfigError(f'parameters x, y, z and imu_x, imu_y, imu_z: {problem}')
    return node, objects, settings


def forecast_settings(node: dict) -> tuple[ForecastSettings, ForecastAlertSettings]:
    """The forecast's settings of validated node values (ConfigError if inconsistent)."""
    try:
        return (ForecastSettings(
            window=node['forecast_window'], min_window=node['forecast_min_window'],
            horizon=node['forecast_horizon'], members=node['forecast_members'],
            period=node['forecast_period'], dt=node['forecast_dt'],
            dt_min=node['forecast_dt_min'],
            max_order=node['forecast_max_order'], step_tau=node['forecast_step_tau'],
            seed=node['forecast_seed']),
            ForecastAlertSettings(node['forecast_alert_probability'],
                                  node['forecast_critical_probability']))
    except ValueError as err:
        raise ConfigError(str(err).replace('forecast ', 'parameter forecast_', 1)
                          .replace(' dt_min ', ' forecast_dt_min ')
                          .replace(' critical_probability (', ' forecast_critical_probability ('
                                   )) from None


def alert_settings(node: dict) -> AlertSettings:
    """The alert annunciation settings of validated node values."""
    return AlertSettings(deadband=node['alert_deadband'], on_delay=node['alert_on_delay'],
                         off_delay=node['alert_off_delay'])


# Example objects of the shipped parameters file (config/deck_equipment.yaml).
EXAMPLE_OBJECTS = {
    'generator': ('the paper\'s slender block with sliding (B/H = 1/4)',
                  {'width': 1.0, 'height': 4.0, 'mu_s': 0.35, 'mu_k': 0.3, 'clearance': 0.5}),
    'container': ('a stockier object, turned 0.5 rad on the deck, with its footprint\'s depth '
                  '(it rocks and slides across its axis too)',
                  {'width': 1.5, 'height': 2.0, 'depth': 2.4, 'mu_s': 0.5, 'mu_k': 0.4,
                   'yaw': 0.5, 'clearance': 1.0}),
}


def _yaml_value(value: object) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return '.inf' if value == math.inf else repr(value)
    if isinstance(value, list):
        return '[' + ', '.join(value) + ']'
    if isinstance(value, str):
        return f"'{value}'" if value in ('', 'off', 'on', 'yes', 'no') else value
    return str(value)


def _comment(p: Param) -> str:
    unit = f'[{p.unit}] ' if p.unit and p.unit != '1' else ''
    live = '' if p.read_only else ' (settable at run time)'
    return f'{unit}{p.description}{live}'


def params_yaml() -> str:
    """The shipped parameters file, generated from the tables: every parameter with its
    default (the example objects' own values where they set one), unit and meaning, under
    ``/**`` so any node name or namespace applies it."""
    lines = ['# Equipment on the deck, for rocking_monitor (ROS 2 parameters file).',
             '# Generated from rocking_monitor/io/params.py (python -m '
             'rocking_monitor.io.params);',
             '# every parameter, with its default, unit and meaning. Floats need a decimal '
             'point.',
             '/**:', '  ros__parameters:']
    for p in NODE_PARAMS:
        value = list(EXAMPLE_OBJECTS) if p.name == 'objects' else p.default
        lines.append(f'    {p.name}: {_yaml_value(value)}  # {_comment(p)}')
    for name, (text, values) in EXAMPLE_OBJECTS.items():
        lines.append(f'    {name}:  # {text}')
        for p in OBJECT_PARAMS:
            value = values.get(p.name, p.default)
            lines.append(f'      {p.name}: {_yaml_value(value)}  # {_comment(p)}')
    return '\n'.join(lines) + '\n'


def markdown_table() -> str:
    """The README's parameter table, generated from the tables."""
    rows = ['| parameter | default | unit | accepted | run time | meaning |',
            '|---|---|---|---|---|---|']
    for prefix, table in (('', NODE_PARAMS), ('<object>.', OBJECT_PARAMS)):
        for p in table:
            if p.choices:
                accepted = ' \\| '.join(p.choices)
            elif p.low is not None or p.high is not None:
                low = '' if p.low is None else p.low
                accepted = f'{low} .. {"" if p.high is None else p.high}'
            else:
                accepted = type(p.default).__name__
            rows.append(f'| `{prefix}{p.name}` | `{_yaml_value(p.default)}` | {p.unit} | '
                        f'{accepted} | {"" if p.read_only else "yes"} | '
                        f'{p.description.replace("|", "/")} |')
    return '\n'.join(rows) + '\n'


if __name__ == '__main__':
    pathlib.Path('config/deck_equipment.yaml').write_text(params_yaml())
    print(markdown_table())
