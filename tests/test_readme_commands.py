"""Every command line of the README's command table runs (small sizes), as a user types it,
in its own process; human-facing output names modes and risk levels."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

from tests.processes import run_until_line

pytest.importorskip('rclpy')

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXE = [sys.executable, '-m', 'rocking_monitor.cli.main']


def _run(*args, cwd, timeout=240):
    proc = subprocess.run([*EXE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, f'{args}: {proc.stdout[-2000:]}{proc.stderr[-2000:]}'
    assert 'Traceback' not in proc.stdout + proc.stderr
    return proc.stdout


def test_the_table_lists_the_commands_tested_here():
    readme = (ROOT / 'README.md').read_text()
    table = readme[readme.index('## Commands'):readme.index('In a colcon workspace')]
    commands = {m.split()[0] for m in re.findall(r'`rocking-monitor (\w[\w-]*)', table)}
    assert commands == {'node', 'demo', 'replay', 'seastate', 'view', 'analyze', 'simulate',
                        'params', 'make-msgs-pkg', 'forecast'}


@pytest.fixture(scope='module')
def work(tmp_path_factory):
    return tmp_path_factory.mktemp('readme')


def test_seastate_replay_list_view_and_republish(work):
    sea = work / 'sea.mcap'
    _run('seastate', '--hs', '3', '--tp', '9', '--heading-deg', '60', '--duration', '20',
         '--out', str(sea), cwd=work)
    listing = _run('replay', str(sea), '--list', cwd=work)
    assert '/imu/data' in listing
    out = _run('replay', str(sea), '--params-file', str(ROOT / 'config' / 'deck_equipment.yaml'),
               '--out', str(work / 'o.mcap'), '--csv', str(work / 'o.csv'), '--rrd',
               str(work / 'o.rrd'), '--quiet', cwd=work)
    assert re.search(r'risk (REST|ROCKING|SLIDING|WARNING|CRITICAL|OVERTURNED)', out)
    _run('view', str(work / 'o.mcap'), '--deck', str(sea), '--out', str(work / 'v.rrd'),
         cwd=work)
    assert (work / 'v.rrd').stat().st_size > 0
    _run('replay', str(sea), '--republish', '--rate', '20', '--clock', '--quiet', cwd=work)


def test_forecast_from_a_bag_and_the_operability_chart(work):
    sea = work / 'rough.mcap'
    _run('seastate', '--hs', '5', '--tp', '9', '--heading-deg', '90', '--duration', '150',
         '--rate', '20', '--out', str(sea), cwd=work)
    out = _run('forecast', str(sea), '--every', '30', '--window', '60', '--horizon', '30',
               '--members', '16', '--out', str(work / 'fc'), '--quiet', cwd=work)
    assert re.search(r'P\(overturn within 30 s\) [01]\.\d{3} \[', out)
    import csv
    with open(work / 'fc' / 'forecast.csv', newline='') as f:
        header, *rows = list(csv.reader(f))
    # forecasts at 60, 90, 120 and 150 s of the bag (the window full at 60 s), two objects
    assert len(rows) == 4 * 2
    seen = header.index('overturned_within')
    assert all(r[seen] in ('0', '1') for r in rows[:6])
    for event in ('overturn', 'clearance', 'warning'):  # the sea interval holds Wilson's
        col = {k: header.index(f'p_{event}{k}') for k in ('_low', '_high', '_sea_low',
                                                           '_sea_high')}
        assert all(float(r[col['_sea_low']]) <= float(r[col['_low']]) <= float(r[col['_high']])
                   <= float(r[col['_sea_high']]) for r in rows)
    assert rows[-1][seen] == rows[-2][seen] == ''  # the horizon runs past the bag's end
    # times in seconds into the bag, as the plot has them (the epoch stamp beside them)
    t_s = sorted({round(float(r[header.index('t_s')])) for r in rows})
    assert t_s == [60, 90, 120, 150]
    assert float(rows[0][header.index('stamp_s')]) > 1e6
    assert re.search(r'  t 150\.\d\d s ', out)
    assert (work / 'fc' / 'forecast.png').stat().st_size > 10000
    one = _run('forecast', str(sea), '--at', '100', '--window', '60', '--horizon', '20',
               '--members', '8', '--out', str(work / 'fc1'), '--quiet', cwd=work)
    assert one.count('P(overturn within 20 s)') == 2
    short = subprocess.run([*EXE, 'forecast', str(sea), '--at', '30', '--window', '60',
                            '--quiet', '--out', str(work / 'fc2')], cwd=work,
                           capture_output=True, text=True, timeout=240)
    assert short.returncode == 2 and 'Traceback' not in short.stderr
    assert 'forecast_min_window = 60 s' in short.stderr and "bag's length (150.0 s)" in \
        short.stderr
    op = _run('analyze', 'operability', '--hs', '1,6', '--tp', '9', '--duration', '30',
              '--members', '3', '--workers', '1', '--quiet', '--out', str(work / 'op'),
              cwd=work)
    assert (work / 'op' / 'operability_overturn.png').stat().st_size > 10000
    # every heading by default (beam seas alone hid a fore-aft rocking object's risk)
    assert 'headings 0, 45, 90, 135, 180' in op
    import numpy as np
    with np.load(work / 'op' / 'operability.npz') as z:
        assert np.allclose(np.degrees(z['heading']), [0, 45, 90, 135, 180])


def test_forecast_says_an_object_already_overturned_and_titles_one_forecast(work):
    """A deck that throws the slender generator over within seconds: the forecast at 50 s
    says it is already overturned (it read "P(overturn) 1.000"), in the log and the CSV;
    a single forecast's plot is titled with its time, not "every 60 s"."""
    import numpy as np

    from rocking_monitor.analysis.seastate import DeckMotion
    from rocking_monitor.cli.forecast import plot_title
    from rocking_monitor.io.deck_bag import write_imu_bag
    t = np.arange(0.0, 70.0, 0.05)
    f = np.column_stack([4.0 * np.sin(2.0 * t), 0 * t, 9.80665 + 0 * t])
    bag = write_imu_bag(work / 'over.mcap', DeckMotion(
        t=t, f=f, omega=np.zeros((t.size, 3)), roll=0 * t, pitch=0 * t, heave=0 * t))
    out = _run('forecast', str(bag), '--at', '50', '--window', '40', '--horizon', '10',
               '--members', '8', '--out', str(work / 'fco'), '--quiet', cwd=work)
    assert re.search(r'generator: already overturned at the forecast start', out), out
    import csv
    with open(work / 'fco' / 'forecast.csv', newline='') as f:
        header, *rows = list(csv.reader(f))
    gen = next(r for r in rows if r[header.index('object')] == 'generator')
    assert gen[header.index('overturned_at_start')] == '1'
    # a slow deck: the coarsest bins hold it (csv and npz say which width was taken)
    assert float(gen[header.index('bin_width_s')]) == 0.25
    with np.load(work / 'fco' / 'forecast.npz') as z:
        assert z['bin_width'].tolist() == [0.25]
    assert plot_title('b.mcap', 30.0, 60.0, 10.0) == 'b.mcap: forecast at 30 s, horizon 10 s'
    assert 'every 60 s' in plot_title('b.mcap', None, 60.0, 10.0)


@pytest.mark.parametrize('args', [
    ['history', '--tau-end', '50'],
    ['psd', '--tau-start', '50', '--tau-stop', '250'],
    ['poincare', '--transient', '20', '--sampled', '20', '--lyapunov', '0'],
    ['lyapunov', '--periods', '60', '--transient', '10'],
    ['bifurcation', '--values', '2.0:2.2:0.1', '--transient', '10', '--sampled', '10',
     '--workers', '1', '--quiet'],
    ['map', '--values', '2.0:2.2:0.1', '--values2', '5:6:1', '--transient', '10',
     '--sampled', '10', '--lyapunov', '0', '--workers', '1', '--quiet'],
], ids=lambda a: a[0])
def test_analyze(work, args):
    _run('analyze', *args, '--out', str(work / args[0]), cwd=work)
    assert any((work / args[0]).iterdir())


def test_simulate_params_and_make_msgs_pkg(work):
    out = _run('simulate', '--A-h', '3', '--A-v', '2.5', '--Omega', '10', cwd=work)
    assert 'impacts' in out
    assert '2 object(s)' in _run('params', str(ROOT / 'config' / 'deck_equipment.yaml'),
                                 cwd=work)
    _run('make-msgs-pkg', str(work / 'ws' / 'src'), cwd=work)
    assert (work / 'ws' / 'src' / 'rocking_monitor_msgs' / 'package.xml').is_file()


def test_node_starts_and_stops_cleanly(work):
    lines, out, code = run_until_line(
        [*EXE, 'node', '--params-file', str(ROOT / 'config' / 'deck_equipment.yaml')],
        'monitoring 2 object(s)', cwd=work, env=dict(os.environ))
    assert any('monitoring 2 object(s)' in x for x in lines), ''.join(lines) + out
    assert code == 0 and 'Traceback' not in out


@pytest.mark.timeout(600)
def test_reproduce_one_figure(work):
    _run('analyze', 'reproduce', '--only', '8b', '--members', '2', '--member-start', '1',
         '--out', str(work / 'rep'), '--quiet', cwd=work, timeout=500)
    report = (work / 'rep' / 'report.md').read_text()
    assert 'A_h + k x 1e-06, 1 <= k < 3' in report and 'transient doubles' in report
    same = _run('analyze', 'compare', str(work / 'rep'), str(work / 'rep' / 'verdicts.json'),
                cwd=work)
    agree = re.search(r'(\d+) of (\d+) shared verdicts agree', same)
    assert agree and agree[1] == agree[2] and int(agree[1]) >= 4, same  # 2 laws x 2, x2


@pytest.mark.timeout(300)
def test_the_demo_forecasts_the_same_in_every_run_and_raises_no_forecast_alert(tmp_path):
    """Two runs of `make demo`'s command (node, deck IMU and listener over DDS, stamped by
    the clock): the same forecasts, line for line, and none at WARNING or above (its first
    forecast said CRITICAL for a block that never overturns under that deck, and two runs
    gave CRITICAL and WARNING); its lines name the modes, risks and positions' effects."""
    runs = []
    for k in range(2):
        out = _run('demo', '--out', str(tmp_path / f'demo{k}'), cwd=tmp_path, timeout=280)
        runs.append([line for line in out.splitlines() if line.startswith('forecast from')])
        if k == 0:
            _names_modes_risks_and_positions(out)
            assert (tmp_path / 'demo0' / 'demo.mcap').is_file()
    assert len(runs[0]) >= 4
    assert runs[0] == runs[1]
    assert all('level REST' in line or 'level OVERTURNED' in line for line in runs[0])


def _names_modes_risks_and_positions(out: str) -> None:
    """The demo's lines name each object's mode and risk in words, and its position's
    effect on its excitation."""
    assert re.search(r'generator: (REST|ROCK|SLIDE|ROCK_SLIDE) risk [A-Z]+', out)
    assert 'mode=' not in out and 'risk=' not in out
    # the container stands 10 m forward of the IMU on a pitching deck: its vertical
    # excitation changed by the pitch's Euler term; the generator at the IMU's is unchanged
    moved = {m.group(1): (float(m.group(2)), float(m.group(3))) for m in re.finditer(
        r'(\w+) at \([-\d., ]+\) m: RMS a_h [\d.]+, a_v [\d.]+ m/s\^2; its position '
        r'changed them by RMS ([\d.]+), ([\d.]+) m/s\^2', out)}
    assert moved['generator'] == (0.0, 0.0)
    assert moved['container'][1] > 0.2


def test_forecast_fans_of_different_widths_share_one_array():
    """Each forecast's bin width sets its fan's points; the npz holds them in one array,
    NaN past a shorter fan's end (np.stack failed when two forecasts took other widths)."""
    import numpy as np

    from rocking_monitor.cli.forecast import _fans
    a, b = np.ones((2, 3, 601)), np.full((2, 3, 600), 2.0)
    out = _fans([a, b])
    assert out.shape == (2, 2, 3, 601)
    assert np.all(out[0] == 1.0) and np.all(out[1, :, :, :600] == 2.0)
    assert np.all(np.isnan(out[1, :, :, 600]))
