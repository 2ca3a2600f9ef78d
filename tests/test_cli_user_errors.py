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
    (['simulate', '--plane', 'across'], '--plane across needs the footprint depth'),
    (['analyze', 'history', '--plane', 'across', '--depth', '-1'],
     '--plane across needs the footprint depth'),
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


@pytest.mark.timeout(120)
def test_simulate_offers_every_impact_law_of_the_core():
    """`--impact-law ratio` (missing from the choices) runs with a restitution and is
    refused, with the reason, without one."""
    from rocking_monitor.core.block import ROCKING_IMPACT_LAWS
    ok = subprocess.run([*CLI, 'simulate', '--impact-law', 'ratio', '--restitution', '0.9',
                         '--tau-end', '20'], capture_output=True, text=True, timeout=110)
    assert ok.returncode == 0, ok.stderr
    assert 'impacts' in ok.stdout
    bad = subprocess.run([*CLI, 'simulate', '--impact-law', 'ratio', '--tau-end', '20'],
                         capture_output=True, text=True, timeout=110)
    assert bad.returncode == 2 and 'restitution' in bad.stderr
    assert 'Traceback' not in bad.stderr
    helptext = subprocess.run([*CLI, 'simulate', '--help'], capture_output=True, text=True,
                              timeout=110).stdout
    assert all(law in helptext for law in ROCKING_IMPACT_LAWS)


@pytest.mark.timeout(120)
def test_simulate_and_analyze_run_the_plane_across_as_the_block_of_the_depth(tmp_path, capsys):
    """``--plane across --depth D`` is the planar case of width D (the across plane's
    block), whatever the width; ``--plane along`` keeps the width. (The command line's own
    ``main``, in this process: four interpreters' start-up would be most of the time.)"""
    import json

    from rocking_monitor.cli.main import main

    def run(*args):
        assert main(['simulate', '--tau-end', '60', '--A-h', '2.5', '--json', *args]) == 0
        return json.loads(capsys.readouterr().out)['theta_norm']
    across = run('--width', '2.0', '--height', '4.0', '--depth', '0.8', '--plane', 'across')
    assert across == run('--width', '0.8', '--height', '4.0')
    assert across != run('--width', '2.0', '--height', '4.0', '--depth', '0.8')
    out = tmp_path / 'h'
    assert main(['analyze', 'history', '--width', '2', '--depth', '0.8', '--plane', 'across',
                 '--tau-end', '20', '--out', str(out)]) == 0
    assert (out / 'history.csv').stat().st_size > 100
