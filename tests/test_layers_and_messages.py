"""Layering (imports point down only) and one source of truth for enum values."""

import ast
import pathlib
import re
import subprocess
import sys

from rocking_monitor.core import codes as c
from rocking_monitor.core.monitor import Risk
from rocking_monitor.io.msgs_pkg import message_texts

PKG = pathlib.Path(__file__).resolve().parents[1] / 'rocking_monitor'
ORDER = ['core', 'analysis', 'io', 'viz', 'ros', 'cli']
ALLOWED_CORE = {'numpy', 'numba', 'rocking_monitor', '__future__'}


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


def test_layers_import_only_downwards():
    for layer in ORDER:
        for path in (PKG / layer).rglob('*.py') if (PKG / layer).is_dir() else []:
            for name in _imports(path):
                top = name.split('.')[0]
                if layer == 'core':
                    assert top in ALLOWED_CORE or top in sys.stdlib_module_names, (path, name)
                if name.startswith('rocking_monitor.'):
                    other = name.split('.')[1]
                    if other in ORDER:
                        rank = ORDER.index(other)
                        own = ORDER.index(layer)
                        assert rank <= own or (layer in ('io', 'viz') and other in
                                               ('io', 'viz')), (path, name)


def test_importing_the_package_pulls_in_no_ros_mcap_or_rerun():
    code = ('import sys, rocking_monitor, rocking_monitor.core, rocking_monitor.core.monitor; '
            'bad = [m for m in ("rclpy", "mcap", "rerun") if m in sys.modules]; '
            'print(bad); sys.exit(1 if bad else 0)')
    res = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def _constants(text, prefix):
    return {m.group(1): int(m.group(2)) for m in
            re.finditer(rf'^\w+ {prefix}(\w+)=(\d+)', text, re.MULTILINE)}


def test_message_constants_match_code_enums():
    texts = message_texts()
    state = texts['RockingState']
    assert _constants(state, 'MODE_') == {m.name: m.value for m in c.Mode}
    assert _constants(state, 'RISK_') == {r.name: r.value for r in Risk}
    assert _constants(state, 'FLAG_') == {f.name: f.value for f in c.Flag if f.value}
    assert _constants(texts['RiskAlert'], 'LEVEL_') == {r.name: r.value for r in Risk}
