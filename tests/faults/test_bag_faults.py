"""Damaged bags: a corrupt chunk is found by its CRC and reported with where it is, its
records never reach the model, the rest is salvaged (exit 3); truncation at any offset, a
damaged record header, an empty file, a folder without data and a non-MCAP file each end
with a clear message and the documented exit code; an unfinished recording still gives its
configuration."""

import pathlib
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from rocking_monitor.io import cdr
from rocking_monitor.io.bag_read import read_deck
from rocking_monitor.io.mcap_record import SENSOR_QOS, Recorder
from rocking_monitor.io.replay import recorded_config, run_replay

ROOT = pathlib.Path(__file__).resolve().parents[2]
PARAMS = ROOT / 'config' / 'deck_equipment.yaml'
G = 9.80665
N = 600


def _bag(path, chunk_size=3000, finish=True):
    rec = Recorder(path, metadata={'objects': "['generator']", 'generator.width': '1.0',
                                   'generator.height': '4.0'}, chunk_size=chunk_size)
    t = 1000.0 + np.arange(N) / 100.0
    a_h = 2.0 * np.sin(6.0 * (t - t[0]))
    for k in range(N):
        ns = int(round(t[k] * 1e9))
        data = cdr.encode_imu(ns // 10 ** 9, ns % 10 ** 9, 'deck_link', (a_h[k], 0.0, G))
        assert rec.write('/imu/data', 'sensor_msgs/msg/Imu', data, ns, qos=SENSOR_QOS)
    if finish:
        rec.close()
    else:
        rec.flush()
    return rec, t, a_h


def _chunks(path):
    """(start, end) byte ranges of the chunk records, from the file's own record framing."""
    data = path.read_bytes()
    pos, out = 8, []
    while pos + 9 <= len(data):
        op, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], 'little')
        if op == 0x06:
            out.append((pos, pos + 9 + length))
        if op in (0x0F, 0x02):
            break
        pos += 9 + length
    return out


def _cli(*args, cwd):
    return subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_a_flipped_chunk_is_caught_by_its_crc_and_the_rest_is_salvaged(tmp_path):
    bag = tmp_path / 'deck.mcap'
    _, t, a_h = _bag(bag)
    chunks = _chunks(bag)
    assert len(chunks) >= 5
    start, end = chunks[2]
    data = bytearray(bag.read_bytes())
    middle = (start + end) // 2
    data[middle:middle + 64] = bytes(b ^ 0xFF for b in data[middle:middle + 64])
    bag.write_bytes(bytes(data))
    deck = read_deck(bag)
    assert len(deck.problems) == 1
    assert re.search(rf'chunk at bytes {start}-{end} \(messages logged [\d.]+ s to [\d.]+ s\) '
                     r'is corrupt \(CRC mismatch\)', deck.problems[0])
    # every sample read is one that was written, untouched: nothing corrupt reaches the model
    assert 0 < len(deck) < N
    idx = np.searchsorted(t, deck.t)
    np.testing.assert_allclose(deck.t, t[idx], atol=1e-9)
    np.testing.assert_array_equal(deck.f[:, 0], a_h[idx])
    assert np.all(np.isfinite(deck.f)) and np.all(np.abs(deck.f) < 50.0)
    proc = _cli('replay', str(bag), '--params-file', str(PARAMS), '--out',
                str(tmp_path / 'o.mcap'), '--quiet', cwd=tmp_path)
    assert proc.returncode == 3 and 'CRC mismatch' in proc.stdout + proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr
    listing = _cli('replay', str(bag), '--list', cwd=tmp_path)
    assert listing.returncode == 3 and 'CRC mismatch' in listing.stdout
    forensic = read_deck(bag, check_crc=False)
    assert len(forensic) > len(deck) and 'used anyway' in forensic.problems[0]


@pytest.mark.parametrize('where', ['record length', 'record opcode'])
def test_a_damaged_record_header_stops_there_and_says_so(tmp_path, where):
    bag = tmp_path / 'deck.mcap'
    _bag(bag)
    start, _ = _chunks(bag)[3]
    data = bytearray(bag.read_bytes())
    if where == 'record length':
        data[start + 1:start + 9] = (10 ** 12).to_bytes(8, 'little')
    else:
        data[start] = 0x55
    bag.write_bytes(bytes(data))
    proc = _cli('replay', str(bag), '--params-file', str(PARAMS), '--out',
                str(tmp_path / 'o.mcap'), '--quiet', cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr
    deck = read_deck(bag)
    assert 0 < len(deck) < N and deck.problems


def test_truncation_at_many_offsets_salvages_what_is_complete(tmp_path):
    bag = tmp_path / 'deck.mcap'
    _bag(bag)
    data = bag.read_bytes()
    chunk_ends = [e for _, e in _chunks(bag)]
    for cut in np.linspace(200, len(data) - 1, 15).astype(int):
        part = tmp_path / f'cut_{cut}.mcap'
        part.write_bytes(data[:cut])
        complete = sum(1 for e in chunk_ends if e <= cut)
        try:
            deck = read_deck(part)
        except Exception as err:  # a cut before the first chunk: nothing to read, said so
            assert complete == 0 and re.search('no readable|no deck topic', str(err))
            # ... and that the file is cut short (a probe read only "topics present: none")
            assert 'truncated' in str(err), err
            continue
        assert deck.problems or cut >= chunk_ends[-1]
        assert len(deck) >= complete * 1 and len(deck) <= N


@pytest.mark.parametrize('case', ['empty file', 'not mcap', 'folder without data'])
def test_unreadable_bags_exit_2_with_a_clear_message(tmp_path, case):
    if case == 'empty file':
        bag = tmp_path / 'empty.mcap'
        bag.write_bytes(b'')
        expected = 'not an MCAP file'
    elif case == 'not mcap':
        bag = tmp_path / 'notes.mcap'
        bag.write_text('hello')
        expected = 'not an MCAP file'
    else:
        bag = tmp_path / 'bagdir'
        bag.mkdir()
        shutil.copy(ROOT / 'tests' / 'data' / 'rosbag2' / 'talker.metadata.yaml',
                    bag / 'metadata.yaml')
        expected = 'listed in the bag but missing'
    proc = _cli('replay', str(bag), '--out', str(tmp_path / 'o.mcap'), '--quiet', cwd=tmp_path)
    assert proc.returncode == 2 and expected in proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr


def test_an_unfinished_recording_gives_its_configuration(tmp_path):
    bag = tmp_path / 'killed.mcap'
    rec, _, _ = _bag(bag, finish=False)  # flushed, never finished: no summary, as a kill -9
    killed = tmp_path / 'copy.mcap'
    shutil.copy(bag, killed)
    rec.close()
    config = recorded_config(killed)
    assert config is not None and config['objects'] == ['generator']
    result = run_replay(killed)  # no params file: the recorded configuration
    assert [o.name for o in result.objects] == ['generator'] and len(result.deck) > 0


def _stamped_bag(path, t, a_h):
    rec = Recorder(path, metadata={'objects': "['generator']", 'generator.width': '1.0',
                                   'generator.height': '4.0'})
    for k in range(t.size):
        ns = int(round(t[k] * 1e9))
        data = cdr.encode_imu(ns // 10 ** 9, ns % 10 ** 9, 'deck_link', (a_h[k], 0.0, G))
        assert rec.write('/imu/data', 'sensor_msgs/msg/Imu', data, ns, qos=SENSOR_QOS)
    rec.close()


@pytest.mark.timeout(300)
def test_one_sample_stamped_ahead_costs_a_gaps_worth_of_input_not_the_rest(tmp_path):
    """A probe's bag with one sample stamped 1000 s ahead: the replay rejected everything
    after it and never saw the generator overturn. Now the samples behind it are refused
    for max_gap (0.5 s) of their stamps, then taken as after a gap: the replay ends as the
    same bag without the glitch and those samples does, overturn and all, and says so."""
    t = 1000.0 + np.arange(3000) / 100.0
    # a swaying deck, then at 20 s a steady push over the tipping level (g B / H)
    a_h = np.where(t - t[0] < 20.0, 0.5 * np.sin(6.0 * (t - t[0])), 6.0)
    glitch = t.copy()
    glitch[500] += 1000.0
    _stamped_bag(tmp_path / 'glitch.mcap', glitch, a_h)
    resume = 501 + int(np.flatnonzero(t[501:] - t[501] > 0.5)[0])
    keep = np.r_[0:500, resume:t.size]
    _stamped_bag(tmp_path / 'clean.mcap', t[keep], a_h[keep])
    got, ref = run_replay(tmp_path / 'glitch.mcap'), run_replay(tmp_path / 'clean.mcap')
    cnt = got.monitor.counters
    assert cnt.steps_back == 1 and cnt.rejected_stamp == resume - 501
    assert got.monitor.statuses == ref.monitor.statuses
    assert got.monitor.statuses[0].mode.name == 'OVERTURNED'
    np.testing.assert_array_equal(got.rows[-(t.size - resume):], ref.rows[-(t.size - resume):])
    proc = _cli('replay', 'glitch.mcap', '--out', 'out.mcap', cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert 'stepped back 1 time(s)' in proc.stdout and 'OVERTURNED' in proc.stdout
