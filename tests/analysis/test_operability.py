"""The operability chart: probabilities over a grid of sea states, resumable, the same on
Dask as locally."""

import json
import math

import numpy as np
import pytest

from rocking_monitor.analysis import calibration as cal
from rocking_monitor.analysis.forecast_plots import operability_chart
from rocking_monitor.analysis.operability import Operability, operability

GRID = dict(hs=[0.4, 3.0, 9.0], tp=[9.0], heading=[math.pi / 2], duration=120.0,
            members=6, sea=cal.standard_sea(1.0))


@pytest.fixture(scope='module')
def chart(tmp_path_factory):
    folder = tmp_path_factory.mktemp('operability')
    op = operability(cal.standard_objects()[1:], workers=1,
                     checkpoint=folder / 'cells.jsonl', **GRID)
    return op, folder


def test_probability_goes_from_zero_in_calm_seas_to_one_in_storms(chart, tmp_path):
    op, _ = chart
    assert op.p_overturn.shape == (3, 1, 1, 2)
    stocky = op.p_overturn[:, 0, 0, 0]
    assert stocky[0] == 0.0 and stocky[-1] == 1.0 and np.all(np.diff(stocky) >= 0)
    slider = op.p_clearance[:, 0, 0, 1]
    assert slider[0] == 0.0 and slider[-1] == 1.0
    lo, hi = op.interval(op.overturned)
    assert np.all(lo <= op.p_overturn) and np.all(op.p_overturn <= hi)
    assert hi[0, 0, 0, 0] == pytest.approx(3.8415 / (6 + 3.8415), rel=1e-3)  # Wilson at 0/6
    back = Operability.load(op.save(tmp_path / 'op.npz'))
    np.testing.assert_array_equal(back.overturned, op.overturned)
    assert back.metadata['objects'][0]['name'] == 'stocky'
    assert operability_chart(op, tmp_path / 'chart.png').stat().st_size > 10000


def test_a_stopped_run_resumes_from_its_checkpoint(chart, tmp_path):
    op, folder = chart
    lines = (folder / 'cells.jsonl').read_text().splitlines()
    assert len(lines) == 1 + 3
    partial = tmp_path / 'cells.jsonl'
    partial.write_text('\n'.join(lines[:2]) + '\n' + lines[2][:10])  # killed mid-line
    seen = []
    again = operability(cal.standard_objects()[1:], workers=1, checkpoint=partial,
                        on_progress=lambda stage, x: seen.append(x), **GRID)
    np.testing.assert_array_equal(again.overturned, op.overturned)
    np.testing.assert_array_equal(again.clearance, op.clearance)
    assert len(seen) == 2  # only the two cells not in the checkpoint ran
    other = dict(GRID, members=5)
    with pytest.raises(ValueError, match='another run'):
        operability(cal.standard_objects()[1:], workers=1, checkpoint=partial, **other)
    assert json.loads(partial.read_text().splitlines()[0])['signature']


def test_dask_gives_the_same_chart(chart):
    distributed = pytest.importorskip('distributed')
    op, _ = chart
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        on_dask = operability(cal.standard_objects()[1:], scheduler=cluster.scheduler_address,
                              **GRID)
    np.testing.assert_array_equal(on_dask.overturned, op.overturned)
    np.testing.assert_array_equal(on_dask.clearance, op.clearance)


def test_bad_grids_are_refused():
    with pytest.raises(ValueError, match='members'):
        operability(cal.standard_objects()[1:], **dict(GRID, members=0))
    with pytest.raises(ValueError, match='hs'):
        operability(cal.standard_objects()[1:], **dict(GRID, hs=[-1.0]))
