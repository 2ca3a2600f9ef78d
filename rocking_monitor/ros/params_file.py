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
    if not path.is_file():
        raise ConfigError(f'parameters file {path} does not exist or is not a file')
    try:
        text = path.read_text()
        data = yaml.safe_load(text)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise ConfigError(f'parameters file {path} is not readable YAML: {err}') from None
    accepted = f'expected "/**:" or "{node_name}:" with "ros__parameters:" under it'
    if not isinstance(data, dict):
        raise ConfigError(f'parameters file {path}: {accepted} (got '
                          f'{type(data).__name__ if data is not None else "an empty file"})')
    name = node_name.lstrip('/')
    if not any(k in data for k in ('/**', name, '/' + name)):
        raise ConfigError(f'parameters file {path}: no section for node {node_name!r}; '
                          f'{accepted} (found {", ".join(map(str, data))})')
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


def load_node_config(path: pathlib.Path | str, node_name: str = NODE_NAME
                     ) -> tuple[dict, dict, list[MonitoredObject], MonitorSettings]:
    """``(flat, node values, objects, settings)`` from a parameters file, checked exactly as
    the node checks it. Raises ConfigError."""
    flat = parse_params_file(path, node_name)
    check_names(flat)
    node, objects, settings = monitor_config(flat)
    return flat, node, objects, settings
