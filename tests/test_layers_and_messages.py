"""Layering (imports point down only), one kernel contract (array layouts, kernel signatures)
and one source of truth for enum values."""

import ast
import pathlib
import re
import subprocess
import sys

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout
from rocking_monitor.core.monitor import REASON_TEXT, Risk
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
    assert _constants(state, 'MODE_') == {**{m.name: m.value for m in c.Mode},
                                          'NOT_MODELLED': c.ACROSS_NOT_MODELLED}
    assert _constants(state, 'PLANE_') == {'ALONG': c.PLANE_ALONG, 'ACROSS': c.PLANE_ACROSS}
    assert _constants(state, 'RISK_') == {r.name: r.value for r in Risk}
    assert _constants(state, 'FLAG_') == {f.name: f.value for f in c.Flag if f.value}
    assert _constants(texts['RiskAlert'], 'LEVEL_') == {r.name: r.value for r in Risk}


# each layout prefix and the name of its length
LAYOUT_GROUPS = {'S_': 'N_STATE', 'P_': 'N_PARAM', 'EV_': 'N_EVENTS', 'SERIES_': 'SERIES_COLS',
                 'EV_LOG_': 'EVENT_COLS', 'BUF_': 'N_BUF', 'STROBE_': 'STROBE_COLS',
                 'OBJ_': 'OBJ_COLS', 'SAMPLE_': 'SAMPLE_COLS', 'SET_': 'SET_COLS',
                 'LAST_': 'LAST_COLS', 'DECK_': 'DECK_COLS', 'CNT_': 'N_COUNTERS',
                 'STATUS_': 'STATUS_COLS',
                 'ALARM_': 'ALARM_COLS', 'RES_': 'RES_COLS'}


def test_every_layout_names_each_slot_once():
    """Each prefix of ``core/layout.py`` has one meaning: its slots are 0..N-1, each named
    once, and no name of one group starts with another group's prefix by accident."""
    names = {n: v for n, v in vars(layout).items() if n.isupper()}
    for prefix, length in LAYOUT_GROUPS.items():
        others = [q for q in LAYOUT_GROUPS if q != prefix and q.startswith(prefix)]
        slots = {n: v for n, v in names.items() if n.startswith(prefix) and n != length
                 and not any(n.startswith(q) for q in others)}
        assert sorted(slots.values()) == list(range(names[length])), prefix
    # the excitation vector: both kinds fit in EXC_LEN, after the kind slot
    harmonic = [names[f'EXC_{a}_{ch}'] for ch in 'HVR' for a in ('A', 'W', 'PHI')]
    segment = [names[f'EXC_{n}'] for n in ('T0', 'AH0', 'AV0', 'T1', 'AH1', 'AV1', 'R0', 'R1')]
    for kind in (harmonic, segment):
        assert len(set(kind)) == len(kind) and min(kind) > layout.EXC_KIND
        assert max(kind) < layout.EXC_LEN
    # the cdr decoder's columns do not reuse the state's prefix
    cdr = (PKG / 'io' / 'cdr.py').read_text()
    assert not re.search(r'^S_\w+', cdr, re.MULTILINE)


def test_no_kernel_takes_more_than_twelve_parameters():
    """Long lists of positional scalars are bundled into named records
    (``kernels/records.py``) or tuples named in the docstring."""
    long = []
    for path in sorted((PKG / 'core' / 'kernels').glob('*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and len(node.args.args) > 12:
                long.append(f'{path.name}:{node.name} ({len(node.args.args)})')
    assert long == []


def test_plain_int_copies_follow_their_enums():
    assert {n: getattr(c, n) for n in ('REST', 'SLIDE', 'ROCK', 'ROCK_SLIDE', 'OVERTURNED',
                                       'LIFTOFF', 'STALLED')} == {m.name: m.value for m in c.Mode}
    assert {f'F_{f.name}': f.value for f in c.Flag if f.value} == {
        n: v for n, v in vars(c).items() if n.startswith('F_')}
    assert {f'RISK_{r.name}': r.value for r in Risk} == {
        n: v for n, v in vars(c).items() if n.startswith('RISK_')}
    assert {f'WHY_{w.name}': w.value for w in c.Why} == {
        n: v for n, v in vars(c).items() if n.startswith('WHY_')}
    assert sorted(REASON_TEXT) == [w.value for w in c.Why]
    assert {f'STALL_{r.name}': r.value for r in c.StallReason if r.value} == {
        n: v for n, v in vars(c).items() if n.startswith('STALL_')}
