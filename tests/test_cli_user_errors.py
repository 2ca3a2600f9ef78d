"""User errors at the command line end in exit 2 and one clear line, never a traceback;
a reader that closes the pipe early ends the command quietly."""

import subprocess
import sys

import pytest

CLI = [sys.executable, '-m', 'rocking_monitor.cli.main']


@pytest.mark.timeout(120)
@pytest.mark.parametrize('args,says', [
    (['demo', '--duration', '-1'], '--duration must be'),
    (['demo', '--duration', 'nan'], '--duration must be'),
    (['demo', '--rate', '0'], '--rate must be between'),
    (['demo', '--rate', '0.5'], '--rate must be between'),
    (['make-msgs-pkg', '/proc/nope'], 'cannot write the package under /proc/nope'),
])
def test_a_user_error_exits_2_with_what_is_wrong(args, says, tmp_path):
    proc = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=110,
                          cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert says in proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr


@pytest.mark.timeout(120)
def test_simulate_json_into_a_pipe_closed_early_ends_quietly():
    """`simulate --json | head -c 100`: the reader takes what it wants and goes."""
    proc = subprocess.Popen([*CLI, 'simulate', '--json', '--tau-end', '400'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    head = proc.stdout.read(100)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=100)
    assert head.startswith(b'{"summary"')
    assert 'Traceback' not in err and 'BrokenPipe' not in err, err
    assert proc.returncode == 0
