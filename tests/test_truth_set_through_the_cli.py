"""The truth set's figures (bench/bench_truth_set.py, docs/model.md) are what a user gets from
``rocking-monitor forecast``: one of its records, written as an IMU bag and forecast by the
command line in its own process, gives the very probabilities, intervals and outcome that the
bench computes from the bag's values."""

import pathlib
import subprocess
import sys

import numpy as np
import pytest

from rocking_monitor.analysis.seastate import DeckMotion
from rocking_monitor.io.bag_read import read_deck
from rocking_monitor.io.deck_bag import write_imu_bag

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))
import bench_truth_set as truth  # noqa: E402

HISTORY, HORIZON, MEMBERS = 300.0, 60.0, 40
PARAMS = '''/**:
  ros__parameters:
    objects: [block]
    block:
      width: 1.0
      height: 4.0
      mu_s: 0.35
      mu_k: 0.3
'''


@pytest.mark.timeout(300)
def test_a_truth_set_record_forecast_by_the_command_line_is_the_benchs(tmp_path):
    # the rest protocol's severe sea: the block rocks within the history and P is neither 0
    # nor 1 over a minute (seed chosen so that it stands at the forecast's start)
    state = truth.REST_STATES[2]
    t, fx, fz = truth.deck(state, np.random.default_rng(7), HISTORY + HORIZON + 5.0)
    f = np.stack([fx, np.zeros_like(fx), fz], axis=1)
    still = np.zeros_like(f)
    bag = write_imu_bag(tmp_path / 'deck.mcap',
                        DeckMotion(t + 1000.0, f, still, *still.T))
    (tmp_path / 'p.yaml').write_text(PARAMS)
    proc = subprocess.run(
        [sys.executable, '-m', 'rocking_monitor.cli.main', 'forecast', str(bag),
         '--at', f'{HISTORY:g}', '--horizon', f'{HORIZON:g}', '--members', str(MEMBERS),
         '--window', f'{HISTORY:g}', '--params-file', str(tmp_path / 'p.yaml'),
         '--out', str(tmp_path / 'fc'), '--quiet'],
        capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with np.load(tmp_path / 'fc' / 'forecast.npz') as z:
        cli = (float(z['p'][0, 0, 0]), (float(z['low'][0, 0, 0]), float(z['high'][0, 0, 0])),
               (float(z['sea_low'][0, 0, 0]), float(z['sea_high'][0, 0, 0])),
               bool(z['actual'][0, 0, 0] == 1.0), bool(z['overturned_at_start'][0, 0]),
               int(z['validity'][0]), float(z['bin_width'][0]))
    deck = read_deck(bag)  # the stamps as the bag holds them (whole nanoseconds)
    bench = truth.judge_record(deck.t, deck.f[:, 0], deck.f[:, 2], MEMBERS,
                               history=HISTORY, horizon=HORIZON)
    assert not bench[4], 'the block overturned within the history: choose another seed'
    assert 0.0 < bench[0] < 1.0
    assert cli == bench
