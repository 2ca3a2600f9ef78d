"""Parameters: the shipped file applies under any node name or namespace, typos stop the node
with a did-you-mean, ``rocking-monitor params`` agrees with the node both ways, and the shipped
file and the README's table are what the one parameter table generates."""

import pathlib
import subprocess
import sys

import pytest

rclpy = pytest.importorskip('rclpy')

from rocking_monitor.io import params as table  # noqa: E402
from rocking_monitor.ros.node import RockingMonitorNode  # noqa: E402
from tests.ros.helpers import PARAMS  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_shipped_file_and_readme_table_are_generated_from_the_table():
    assert PARAMS.read_text() == table.params_yaml()
    readme = (ROOT / 'README.md').read_text()
    start = readme.index('<!-- parameter table: generated -->\n') + 36
    assert readme[start:readme.index('<!-- end of parameter table -->')] == \
        table.markdown_table()
    # every parameter of the table is in the file, for the node and for each object
    flat = table.flatten(table.load_yaml(PARAMS))
    assert set(p.name for p in table.NODE_PARAMS) <= set(flat)
    for name in flat['objects']:
        assert {f'{name}.{p.name}' for p in table.OBJECT_PARAMS} <= set(flat)


@pytest.mark.parametrize('kwargs', [
    {'cli_args': ['--ros-args', '-r', '__node:=deck_monitor']},
    {'namespace': '/vessel'},
], ids=['renamed', 'namespaced'])
def test_a_renamed_or_namespaced_node_applies_the_shipped_file(ros, kwargs):
    node = RockingMonitorNode(**kwargs)
    try:
        assert [o.name for o in node.monitor.objects] == ['generator', 'container']
        assert node.monitor.objects[0].block.mu_s == 0.35
        if 'namespace' in kwargs:
            assert node.resolved_input == '/vessel/imu/data'
        else:
            assert node.get_name() == 'deck_monitor'
    finally:
        node.destroy_node()


TYPOS = {
    'object key': ('    generator:\n      width: 1.0\n      mus: 0.35\n',
                   "unknown parameter 'generator.mus'; did you mean 'mu_s'?"),
    'node parameter': ('    max_gapp: 0.5\n', "unknown parameter 'max_gapp'; did you mean "
                       "'max_gap'?"),
    'integer for a float': ('    generator:\n      width: 1\n',
                            'generator.width: expected a float, got the integer 1; write 1.0'),
    'object not listed': ('    generatr:\n      width: 1.0\n',
                          "'generatr' is not in objects ['generator']; did you mean "
                          "'generator'?"),
}


def _file(tmp_path, body):
    path = tmp_path / 'p.yaml'
    path.write_text('/**:\n  ros__parameters:\n    objects: [generator]\n' + body)
    return path


@pytest.mark.parametrize('case', list(TYPOS))
def test_a_typo_stops_the_node_and_params_says_the_same(tmp_path, case):
    body, message = TYPOS[case]
    path = _file(tmp_path, body)
    node = subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'node',
                           '--params-file', str(path)], capture_output=True, text=True,
                          timeout=120)
    check = subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'params',
                            str(path)], capture_output=True, text=True, timeout=120)
    for proc in (node, check):
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert message in proc.stderr
        assert 'Traceback' not in proc.stderr + proc.stdout


def test_params_accepts_what_the_node_accepts(tmp_path):
    check = subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'params',
                            str(PARAMS)], capture_output=True, text=True, timeout=120)
    assert check.returncode == 0 and '2 object(s)' in check.stdout
    ok = _file(tmp_path, '    generator:\n      width: 1.0\n      mu_s: .inf\n')
    assert subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'params',
                           str(ok)], capture_output=True, timeout=120).returncode == 0
