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


def _module_graph():
    """Every module of the package and the package modules it imports, at any depth of the
    file (an import inside a function counts: it is a circle all the same, only hidden).
    ``from pkg import sub`` is an edge to the module ``pkg.sub`` (the package's __init__ runs
    as its parent, never as a dependency)."""
    modules = {}
    for path in PKG.rglob('*.py'):
        parts = path.relative_to(PKG.parent).with_suffix('').parts
        modules['.'.join(parts[:-1] if parts[-1] == '__init__' else parts)] = path
    graph = {}
    for name, path in modules.items():
        package = name if path.name == '__init__.py' else name.rpartition('.')[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name in modules)
            elif isinstance(node, ast.ImportFrom):
                base = package.split('.')[:len(package.split('.')) - node.level + 1] \
                    if node.level else []
                mod = '.'.join(base + [node.module]) if node.module else '.'.join(base)
                subs = {f'{mod}.{a.name}' for a in node.names} & set(modules)
                deps |= subs
                if mod in modules and len(subs) < len(node.names):
                    deps.add(mod)
        graph[name] = deps - {name}
    return graph


def _circles(graph):
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_circle_anywhere():
    """No module imports, directly or through others, one that imports it back (paper <->
    horizon <-> sliding_chaos and cli.analyze <-> cli.forecast were such circles, hidden
    by imports inside functions)."""
    graph = _module_graph()
    assert len(graph) > 50
    assert _circles(graph) == []
    assert _circles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': set()}) == [['a', 'b', 'c']]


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
