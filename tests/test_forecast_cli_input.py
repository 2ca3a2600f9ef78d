"""``rocking-monitor forecast`` on input a user really has: a gap, a corrupt chunk, options
out of range, members outside the model, an object that slid to its clearance before the
forecast. Each answer says what happened in the user's terms (found by a probe of the
command as a stranger uses it); the first in its own process, as a user types it, the rest
through the same entry point in this one (the same code, without the interpreter's start).
"""

import csv
import pathlib
import subprocess
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXE = [sys.executable, '-m', 'rocking_monitor.cli.main']
PARAMS = ROOT / 'config' / 'deck_equipment.yaml'
SMALL = ['--horizon', '30', '--members', '20', '--quiet']


def _run(*args, timeout=240):
    proc = subprocess.run([*EXE, *args], capture_output=True, text=True, timeout=timeout)
    assert 'Traceback' not in proc.stdout + proc.stderr, proc.stderr
    return proc


def _main(capsys, *args):
    """``rocking-monitor ARGS`` in this process: ``(exit code, stdout, stderr)``."""
    from rocking_monitor.cli.main import main
    try:
        code = main(list(args))
    except SystemExit as stop:  # argparse's refusals
        code = stop.code
    out, err = capsys.readouterr()
    assert 'Traceback' not in out + err, err
    return code, out, err


def _rows(folder):
    with open(folder / 'forecast.csv', newline='') as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    """A 300 s sea-state bag (50 Hz), the same with the input between 150 and 160 s lost,
    and the same with a corrupt chunk."""
    from rocking_monitor.analysis.seastate import DeckMotion
    from rocking_monitor.io.bag_read import read_deck
    from rocking_monitor.io.deck_bag import write_imu_bag
    work = tmp_path_factory.mktemp('forecast_input')
    sea = work / 'sea.mcap'
    proc = _run('seastate', '--hs', '2.5', '--tp', '9', '--heading-deg', '60', '--duration',
                '300', '--rate', '50', '--seed', '3', '--out', str(sea))
    assert proc.returncode == 0, proc.stderr
    d = read_deck(sea)
    t0 = d.t[0]
    keep = ~((d.t - t0 >= 150.0) & (d.t - t0 < 160.0))
    still = np.zeros(int(keep.sum()))
    gap = write_imu_bag(work / 'gap.mcap', DeckMotion(d.t[keep], d.f[keep], d.omega[keep],
                                                      still, still, still))
    data = bytearray(sea.read_bytes())
    at = int(0.8 * len(data))
    data[at:at + 8] = b'\xff' * 8
    corrupt = work / 'corrupt.mcap'
    corrupt.write_bytes(bytes(data))
    short = ~((d.t - t0 >= 100.0) & (d.t - t0 < 100.3))  # shorter than max_gap
    still = np.zeros(int(short.sum()))
    small_gap = write_imu_bag(work / 'small_gap.mcap', DeckMotion(
        d.t[short], d.f[short], d.omega[short], still, still, still))
    return {'work': work, 'sea': sea, 'gap': gap, 'corrupt': corrupt, 'small_gap': small_gap}


@pytest.mark.timeout(300)
def test_after_a_gap_it_says_which_instants_had_no_forecast_and_why(bags):
    out = bags['work'] / 'gap'
    proc = _run('forecast', str(bags['gap']), '--params-file', str(PARAMS), '--every', '30',
                '--window', '120', *SMALL, '--out', str(out))
    assert proc.returncode == 0, proc.stderr
    made = sorted({round(float(r['t_s'])) for r in _rows(out)})
    assert made == [120, 300]  # 120 s of input again only at 280 s
    assert '1 gap(s)' in proc.stdout
    # the 150 s instant falls on the first sample after the gap, at 160 s
    assert 'no forecast at 160.0, 180.0, 210.0, 240.0, 270.0 s' in proc.stdout
    assert 'since a gap' in proc.stdout
    one = _run('forecast', str(bags['gap']), '--params-file', str(PARAMS), '--at', '200',
               '--window', '120', *SMALL, '--out', str(bags['work'] / 'gap_at'))
    assert one.returncode == 2
    assert 'no forecast at --at 200 s' in one.stderr and 'gap' in one.stderr


@pytest.mark.timeout(300)
def test_a_corrupt_chunk_is_reported_and_the_rest_used(bags, capsys):
    out = bags['work'] / 'corrupt'
    code, stdout, _ = _main(capsys, 'forecast', str(bags['corrupt']), '--params-file',
                            str(PARAMS), '--every', '60', '--window', '120', *SMALL, '--out',
                            str(out))
    assert code == 3
    assert 'warning:' in stdout and 'corrupt' in stdout
    assert _rows(out)


@pytest.mark.timeout(300)
def test_options_out_of_range_are_refused_by_name(bags, capsys):
    sea = str(bags['sea'])
    out = str(bags['work'] / 'refused')
    for at in ('-5', 'nan', 'inf'):
        code, _, err = _main(capsys, 'forecast', sea, '--at', at, *SMALL, '--out', out)
        assert code == 2 and 'argument --at' in err, err
    code, _, err = _main(capsys, 'forecast', sea, '--at', '400', '--window', '120', *SMALL,
                         '--out', out)
    assert code == 2 and 'past the bag' in err, err
    code, _, err = _main(capsys, 'forecast', sea, '--at', '60', '--window', '120', *SMALL,
                         '--out', out)
    assert code == 2 and 'forecast_min_window = 120 s' in err, err
    code, _, err = _main(capsys, 'forecast', sea, '--at', '150', '--every', '3', *SMALL,
                         '--out', out)
    assert code == 2 and 'not allowed' in err
    code, _, err = _main(capsys, 'forecast', sea, '--at', '150', '--members', '0', '--out',
                         out)
    assert code == 2 and '--members (parameter forecast_members)' in err
    # a window shorter than the file's forecast_min_window (120 s) is what was asked for
    code, _, err = _main(capsys, 'forecast', sea, '--params-file', str(PARAMS), '--at', '100',
                         '--window', '60', *SMALL, '--out', out)
    assert code == 0, err
    assert len(_rows(pathlib.Path(out))) == 2


@pytest.mark.timeout(300)
def test_members_outside_the_model_and_a_clearance_reached_before_are_said(bags, capsys):
    """The example container has slid past its clearance by 120 s in this sea (the replay
    says so) and some of its members lift off: the printed line says 'reached before the
    start' and 'no alert: lift-off', and the CSV's alertable and at_clearance_at_start
    columns agree with the printed lines."""
    work = bags['work']
    code, stdout, err = _main(capsys, 'forecast', str(bags['sea']), '--params-file',
                              str(PARAMS), '--at', '120', '--window', '120', '--horizon', '60',
                              '--members', '40', '--quiet', '--out', str(work / 'flags'))
    assert code == 0, err
    rows = _rows(work / 'flags')
    lines = {r['object']: next(line for line in stdout.splitlines()
                               if f' {r["object"]}: ' in line) for r in rows}
    for r in rows:
        line = lines[r['object']]
        if r['overturned_at_start'] == '1':
            assert 'already overturned' in line
            continue
        assert ('no alert:' in line) == (r['alertable'] == '0'), line
        assert ('reached before the start' in line) == (r['at_clearance_at_start'] == '1')
    container = next(r for r in rows if r['object'] == 'container')
    assert container['at_clearance_at_start'] == '1' and container['alertable'] == '0'
    # what the monitor says of the container at the forecast's start: its slide vector
    code, _, err = _main(capsys, 'replay', str(bags['sea']), '--params-file', str(PARAMS),
                         '--quiet', '--out', str(work / 'r.mcap'), '--csv', str(work / 'r.csv'))
    assert code == 0, err
    with open(work / 'r.csv', newline='') as f:
        states = [s for s in csv.DictReader(f) if s['object'] == 'container']
    t0 = float(states[0]['t_s'])
    at = next(s for s in states if float(s['t_s']) - t0 >= 120.0 - 1e-6)
    slid = np.hypot(float(at['net_slide']), float(at['net_slide_across']))
    assert slid >= 1.0  # the example container's clearance [m]


@pytest.mark.timeout(300)
def test_why_no_forecast_is_said_in_the_users_terms(bags, capsys, tmp_path):
    """Found by a probe: a --every longer than the bag, a dropout shorter than max_gap (no
    monitor gap, no input line) and a bag whose every sample is 'not reported' were each
    blamed on a gap 'in the input line above' that was not there."""
    import struct

    from rocking_monitor.io import cdr
    from rocking_monitor.io.mcap_record import SENSOR_QOS, Recorder
    out = str(tmp_path / 'out')
    code, _, err = _main(capsys, 'forecast', str(bags['sea']), '--every', '5000', *SMALL,
                         '--out', out)
    assert code == 2 and '--every 5000 s is longer than the bag (300.0 s)' in err, err
    code, _, err = _main(capsys, 'forecast', str(bags['small_gap']), '--at', '150',
                         '--window', '120', *SMALL, '--out', out)
    assert code == 2 and 'the window held only 50 s' in err, err
    assert 'a gap in the input: 0.3' in err and 'from 99.9' in err, err
    rec = Recorder(tmp_path / 'not_reported.mcap')
    for k in range(2000):
        data = bytearray(cdr.encode_imu(100 + k // 10, (k % 10) * 100_000_000, 'deck_link',
                                        (0.1, 0.0, 9.81)))
        data[-72:-64] = struct.pack('<d', -1.0)  # linear_acceleration_covariance[0]
        assert rec.write('/imu/data', 'sensor_msgs/msg/Imu', bytes(data),
                         (100 + k // 10) * 10 ** 9 + (k % 10) * 100_000_000, qos=SENSOR_QOS)
    rec.close()
    code, stdout, err = _main(capsys, 'forecast', str(tmp_path / 'not_reported.mcap'),
                              '--at', '150', '--window', '120', *SMALL, '--out', out)
    assert code == 2 and '2000 of 2000 samples not reported' in stdout, stdout
    assert "none of the bag's 2000 deck samples was taken" in err, err


@pytest.mark.timeout(300)
def test_the_csv_stamps_are_the_bags_header_stamps_exactly(bags, capsys, tmp_path):
    """A probe found `1800000000.019999981` in the CSVs where the bag holds the stamp
    1800000000 s + 20000000 ns: they are written from the integers now."""
    from rocking_monitor.io.bag_read import read_deck
    d = read_deck(bags['sea'])
    stamps = {f'{s}.{n:09d}' for s, n in zip(d.stamp_sec, d.stamp_nanosec)}
    code, _, err = _main(capsys, 'replay', str(bags['sea']), '--params-file', str(PARAMS),
                         '--out', str(tmp_path / 'r.mcap'),
                         '--csv', str(tmp_path / 'r.csv'), '--quiet')
    assert code == 0, err
    with open(tmp_path / 'r.csv', newline='') as f:
        written = [row['t_s'] for row in csv.DictReader(f)]
    assert len(written) > 1000 and set(written) <= stamps
    code, _, err = _main(capsys, 'forecast', str(bags['sea']), '--at', '150', '--window', '120',
                         *SMALL, '--out', str(tmp_path / 'f'))
    assert code == 0, err
    assert {row['stamp_s'] for row in _rows(tmp_path / 'f')} <= stamps
