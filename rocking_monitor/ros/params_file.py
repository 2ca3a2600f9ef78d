"""Parameters files read exactly as the node reads them: rclpy's parser, then the node's
checks (:func:`rocking_monitor.io.params.check_names`, ``monitor_config``). The ``params``
command and replay's ``--params-file`` use this, so they accept what the node accepts and
refuse what it refuses."""

from __future__ import annotations

import pathlib

import rclpy
import yaml

from rocking_monitor.core.monitor import MonitoredObject, MonitorSettings
from rocking_monitor.io.params import NODE_NAME, ConfigError, check_names, monitor_config


def parse_params_file(path: pathlib.Path | str, node_name: str = NODE_NAME) -> dict:
    """The parameters a node named ``node_name`` gets from ``path``, parsed the way rclpy
    parses ``--params-file`` for that node (rcl's parser: ``/**`` first, then the node's
    section), as dotted names and Python values. Raises ConfigError naming what is wrong."""
    path = pathlib.Path(path)
    _precheck(path, node_name)
    name = node_name.rstrip('/').rsplit('/', 1)[-1]
    accepted = f'expected "/**:" or "{node_name}:" with "ros__parameters:" under it'
    # the node's own parser (rcl's), on a private context: exactly what the node would get
    context = rclpy.Context()
    try:
        rclpy.init(args=['--ros-args', '--params-file', str(path)], context=context)
    except Exception as err:  # rcl raises its own error types for a file it cannot use
        raise ConfigError(f'parameters file {path}: not a valid ROS 2 parameters file '
                          f'({str(err).splitlines()[0]}); {accepted}') from None
    try:
        node = rclpy.create_node(name, context=context, start_parameter_services=False,
                                 enable_rosout=False)
        try:
            return {key: p.value for key, p in node._parameter_overrides.items()}
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def _targets(key: object, node_name: str) -> bool:
    """Whether a parameters file's top-level ``key`` applies to ``node_name`` (a name, or
    ``/namespace/name``): ``/**``, wildcards, the bare or the fully qualified name."""
    if not isinstance(key, str):
        return False
    if '*' in key:
        return True
    fq = node_name if node_name.startswith('/') else '/' + node_name
    base = fq.rsplit('/', 1)[-1]
    return key in (base, '/' + base, fq, fq.lstrip('/'))


def check_ros_args(args: list[str]) -> None:
    """Check every ``--params-file`` of a node's command line before ROS reads it (rcl would
    raise an unreadable error, or start the node on defaults for a file that holds no section
    for it): the file exists, is YAML, has the ROS shape and a section that applies to the
    node under the name and namespace its remaps give. Raises ConfigError."""
    name, namespace, files = NODE_NAME, '', []
    ros = False
    for i, arg in enumerate(args):
        if arg == '--ros-args':
            ros = True
        elif arg == '--':
            ros = False
        elif ros and arg == '--params-file':
            if i + 1 >= len(args):
                raise ConfigError('--params-file needs a file name')
            files.append(args[i + 1])
        elif ros and arg in ('-r', '--remap') and i + 1 < len(args):
            rule = args[i + 1]
            if rule.startswith(('__node:=', '__name:=')):
                name = rule.split(':=', 1)[1]
            elif rule.startswith('__ns:='):
                namespace = rule.split(':=', 1)[1].rstrip('/')
    for path in files:
        _precheck(pathlib.Path(path), f'{namespace}/{name}' if namespace else name)


def _precheck(path: pathlib.Path, node_name: str) -> None:
    if not path.exists():
        raise ConfigError(f'parameters file {path} does not exist')
    if path.is_dir():
        raise ConfigError(f'parameters file {path} is a folder, not a file')
    accepted = f'expected "/**:" or "{node_name}:" with "ros__parameters:" under it'
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f'parameters file {path} cannot be read: {err}') from None
    except yaml.YAMLError as err:
        raise ConfigError(f'parameters file {path} is not valid YAML: '
                          f'{str(err).splitlines()[0]}; {accepted}') from None
    if data is None:
        raise ConfigError(f'parameters file {path} is empty; {accepted}')
    if not isinstance(data, dict):
        raise ConfigError(f'parameters file {path} holds a {type(data).__name__} at the top; '
                          f'{accepted}')
    sections = [k for k in data if _targets(k, node_name)]
    if not sections:
        raise ConfigError(f'parameters file {path} holds no section for node {node_name!r} '
                          f'(found {", ".join(map(str, data))}); {accepted}')
    for key in sections:
        section = data[key]
        if not (isinstance(section, dict) and isinstance(section.get('ros__parameters'),
                                                         dict)):
            raise ConfigError(f'parameters file {path}: section {key!r} has no '
                              f'"ros__parameters:" mapping; {accepted}')


def load_node_config(path: pathlib.Path | str, node_name: str = NODE_NAME
                     ) -> tuple[dict, dict, list[MonitoredObject], MonitorSettings]:
    """``(flat, node values, objects, settings)`` from a parameters file, checked exactly as
    the node checks it. Raises ConfigError."""
    flat = parse_params_file(path, node_name)
    check_names(flat)
    node, objects, settings = monitor_config(flat)
    return flat, node, objects, settings
