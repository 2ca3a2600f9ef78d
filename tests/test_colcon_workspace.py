"""The two packages build as ordinary packages in a colcon workspace, and the installed node
starts from the install space with the installed parameters file."""

import os
import pathlib
import subprocess
import sys

import pytest

from tests.processes import run_until_line

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV = pathlib.Path(sys.prefix)
pytestmark = pytest.mark.skipif(not (VENV / 'bin' / 'colcon').exists(),
                                reason='colcon is not installed in this environment')


def test_colcon_build_and_run_from_the_install_space(tmp_path):
    ws = tmp_path / 'ws'
    res = subprocess.run(['bash', str(ROOT / 'tools' / 'colcon_check.sh'), str(ws), str(VENV)],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    site = [ws / 'install' / pkg / 'lib' / f'python{sys.version_info[0]}.{sys.version_info[1]}' /
            'site-packages' for pkg in ('rocking_monitor', 'rocking_monitor_msgs')]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(map(str, site)),
               AMENT_PREFIX_PATH=os.pathsep.join([str(ws / 'install' / 'rocking_monitor'),
                                                  str(ws / 'install' / 'rocking_monitor_msgs'),
                                                  str(VENV)]))
    code = ('import rocking_monitor, rocking_monitor_msgs; print(rocking_monitor.__file__); '
            'print(rocking_monitor_msgs.__file__)')
    where = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                           env=env, cwd=tmp_path, check=True)
    assert all(str(ws / 'install') in line for line in where.stdout.splitlines())
    launch = ws / 'install' / 'rocking_monitor' / 'share' / 'rocking_monitor' / 'launch' / \
        'rocking_monitor.launch.py'
    assert launch.is_file()  # ros2 launch rocking_monitor rocking_monitor.launch.py
    exe = ws / 'install' / 'rocking_monitor' / 'lib' / 'rocking_monitor' / 'rocking_monitor_node'
    params = ws / 'install' / 'rocking_monitor' / 'share' / 'rocking_monitor' / 'config' / \
        'deck_equipment.yaml'
    lines, out, code = run_until_line([str(exe), '--ros-args', '--params-file', str(params)],
                                      'monitoring 2 object(s)', env=env, cwd=tmp_path)
    assert any('monitoring 2 object(s)' in x for x in lines), ''.join(lines) + out
    assert code == 0 and 'Traceback' not in out
