"""User errors at the command line end in exit 2 and one clear line, never a traceback;
a reader that closes the pipe early ends the command quietly."""

import pathlib
import shutil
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


@pytest.mark.timeout(120)
@pytest.mark.parametrize('args,says', [
    (['replay', 'replay.mcap'], '--out replay.mcap would write over the input bag'),
    (['replay', 'deck.mcap', '--csv', 'deck.mcap'], '--csv deck.mcap would write over'),
    (['replay', 'deck.mcap', '--out', 'hard_link.mcap'], 'would write over the input bag'),
    (['replay', 'folder', '--out', 'folder/talker.mcap'], 'would write over the input bag'),
    (['replay', 'deck.mcap', '--out', 'o.mcap', '--rrd', './o.mcap'], 'both name'),
    (['view', 'deck.mcap', '--out', 'deck.mcap'], 'would write over the input bag'),
    (['forecast', 'forecast.csv', '--out', '.'], 'would write over the input bag'),
])
def test_an_output_over_an_input_is_refused_and_the_input_kept(args, says, tmp_path):
    """`replay replay.mcap` (its default --out) wrote the states over the recorded deck."""
    source = pathlib.Path(__file__).parent / 'data' / 'rosbag2'
    shutil.copytree(source, tmp_path / 'folder')
    for name in ('replay.mcap', 'deck.mcap', 'forecast.csv'):
        shutil.copy(source / 'talker.mcap', tmp_path / name)
    (tmp_path / 'hard_link.mcap').hardlink_to(tmp_path / 'deck.mcap')
    before = {p: p.read_bytes() for p in tmp_path.rglob('*') if p.is_file()}
    proc = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=110,
                          cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert says in proc.stderr and 'Traceback' not in proc.stderr
    after = {p: p.read_bytes() for p in tmp_path.rglob('*') if p.is_file()}
    assert after == before  # nothing written, nothing lost


@pytest.mark.timeout(120)
def test_forecast_names_the_file_or_the_option_that_is_wrong(tmp_path):
    """A bad value in the parameters file is the file's, not that of the option given
    beside it; a --window too short for the deck model's order is named as --window."""
    (tmp_path / 'bad.yaml').write_text('/**:\n  ros__parameters:\n    forecast_horizon: .inf\n')
    subprocess.run([*CLI, 'seastate', '--duration', '120', '--rate', '20', '--out',
                    'deck.mcap'], capture_output=True, timeout=110, cwd=tmp_path, check=True)
    proc = subprocess.run([*CLI, 'forecast', 'deck.mcap', '--params-file', 'bad.yaml',
                           '--horizon', '30'], capture_output=True, text=True, timeout=110,
                          cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert 'bad.yaml: parameter forecast_horizon' in proc.stderr
    assert '--horizon' not in proc.stderr and 'Traceback' not in proc.stderr
    proc = subprocess.run([*CLI, 'forecast', 'deck.mcap', '--window', '39', '--at', '100'],
                          capture_output=True, text=True, timeout=110, cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert '--window' in proc.stderr and '4 x max_order' in proc.stderr


@pytest.fixture(scope='module')
def deck_bag(tmp_path_factory):
    work = tmp_path_factory.mktemp('republish')
    subprocess.run([*CLI, 'seastate', '--duration', '60', '--rate', '50', '--out',
                    'deck.mcap'], capture_output=True, timeout=110, cwd=work, check=True)
    return work / 'deck.mcap'


@pytest.mark.timeout(120)
@pytest.mark.parametrize('args,says', [
    (['--clock', '0'], '--clock must be a rate > 0 Hz'),
    (['--clock', 'nan'], '--clock must be a rate > 0 Hz'),
    (['--start-offset', '1e6'], "past the bag's last message"),
])
def test_republish_refuses_what_it_cannot_do(deck_bag, args, says):
    proc = subprocess.run([*CLI, 'replay', str(deck_bag), '--republish', '--quiet', *args],
                          capture_output=True, text=True, timeout=110)
    assert proc.returncode == 2 and says in proc.stderr, proc.stdout + proc.stderr
    assert 'Traceback' not in proc.stderr


@pytest.mark.timeout(120)
@pytest.mark.parametrize('sig,loop', [('SIGINT', True), ('SIGTERM', False)])
def test_a_stopped_republish_counts_what_it_sent_and_ends_cleanly(deck_bag, sig, loop):
    """Stopped halfway, it said `republished 0` (a pass counted only when complete), and
    SIGTERM ended in rclpy's traceback (the publisher's context shut down under it)."""
    import signal
    import time
    proc = subprocess.Popen([*CLI, 'replay', str(deck_bag), '--republish', '--quiet',
                             *(['--loop'] if loop else [])],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(8.0)  # the player waits up to 5 s for a subscriber, then publishes at 50 Hz
    proc.send_signal(getattr(signal, sig))
    out, err = proc.communicate(timeout=60)
    assert 'Traceback' not in err, err
    sent = int(out.split('republished ')[1].split(' of ')[0])
    assert 0 < sent < 3000, out  # at 50 Hz for a few seconds of the 60 s bag


@pytest.mark.timeout(120)
def test_replay_into_a_folder_that_holds_a_bag_names_its_option(deck_bag, tmp_path):
    shutil.copytree(pathlib.Path(__file__).parent / 'data' / 'rosbag2', tmp_path / 'folder')
    proc = subprocess.run([*CLI, 'replay', str(deck_bag), '--params-file',
                           str(pathlib.Path(__file__).parents[1] / 'config' /
                               'deck_equipment.yaml'), '--out', 'folder', '--quiet'],
                          capture_output=True, text=True, timeout=110, cwd=tmp_path)
    assert proc.returncode == 2 and 'choose another --out' in proc.stderr, proc.stderr
