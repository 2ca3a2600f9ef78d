"""Spectra, classification, sweeps (local processes, Dask, resume), result files, plots and
the paper-reproduction command."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.poincare import Section, classify, section
from rocking_monitor.analysis.spectrum import response_psd
from rocking_monitor.analysis.sweep import RunLengths, SweepResult, bifurcation, sweep

PNG = b'\x89PNG\r\n\x1a\n'


def _section(points, impacts, overturned=False):
    p = np.asarray(points, dtype=float)
    return Section(case=Case(), tau=np.arange(len(p)), theta_norm=p[:, 0],
                   theta_norm_dot=p[:, 1], slip_norm_dot=np.zeros(len(p)), impacts=impacts,
                   overturned=overturned, tau_overturn=math.nan, max_theta_norm=1.0,
                   net_slide_norm=0.0)


def test_classification_rule():
    cycle = [[0.1, 0.2], [-0.05, 0.3], [0.02, -0.1]] * 20  # period 3, 40 impacts in 20 cycles
    assert classify(_section(cycle, 40)).label == 'periodic (1,3)'
    assert classify(_section([[0.1, 0.2]] * 30, 60)).label == 'periodic (1,1)'
    rng = np.random.default_rng(0)
    noisy = rng.normal(size=(60, 2))
    assert classify(_section(noisy, 100)).kind == 'aperiodic'
    assert classify(_section(noisy, 100), 0.5).kind == 'chaotic'
    assert classify(_section(noisy, 100), 0.0).kind == 'quasi-periodic'
    assert classify(_section(np.zeros((10, 2)), 0)).kind == 'rest'
    assert classify(_section(noisy, 0, overturned=True)).kind == 'overturned'


def test_rest_below_the_static_threshold_and_overturning_far_above():
    block = Case().block()
    threshold = math.tan(block.psi) / block.psi  # A_h at which a_h = g tan(psi)
    below = section(Case(A_h=0.99 * threshold), 10, 10)
    assert classify(below).kind == 'rest' and below.max_theta_norm == 0.0
    assert section(Case(A_h=1.01 * threshold), 10, 10).max_theta_norm > 0.0
    # quasi-static: a long half-period well above the threshold tips the block over
    assert classify(section(Case(A_h=3.0, Omega=0.5), 0, 3)).kind == 'overturned'


def test_psd_of_periodic_responses_has_lines_at_the_response_frequency():
    harmonic = Case(A_h=3.0, Omega=15.708)
    spec = response_psd(run(harmonic, 1100.0), harmonic.Omega, 100.0, 1100.0)
    assert spec.peak_frequency() == pytest.approx(harmonic.Omega / (2 * math.pi), rel=0.01)
    third = Case(A_h=5.2, Omega=10.0, rocking_impact='paper')  # a (1,3) response
    assert classify(section(third, 200, 60)).label == 'periodic (1,3)'
    spec3 = response_psd(run(third, 1300.0), third.Omega, 300.0, 1300.0)
    assert spec3.peak_frequency() == pytest.approx(third.Omega / (2 * math.pi) / 3, rel=0.01)
    chaotic = Case(A_h=3.0, A_v=2.5, Omega=10.0)
    specc = response_psd(run(chaotic, 1300.0), chaotic.Omega, 300.0, 1300.0)
    assert specc.spectral_flatness() > 1e3 * spec.spectral_flatness()


VALUES = np.round(np.arange(4.0, 6.01, 0.25), 10)
LENGTHS = RunLengths(250, 30)


@pytest.fixture(scope='module')
def serial():
    return bifurcation(Case(Omega=10.0, rocking_impact='paper'), 'A_h', VALUES, LENGTHS,
                       workers=1)


def test_parallel_sweep_equals_the_serial_one(serial):
    par = bifurcation(Case(Omega=10.0, rocking_impact='paper'), 'A_h', VALUES, LENGTHS,
                      workers=2)
    np.testing.assert_array_equal(par.theta_norm, serial.theta_norm)
    assert list(par.labels()) == list(serial.labels())
    assert 'periodic (1,3)' in serial.labels()


def test_dask_cluster_sweep_equals_the_serial_one(serial):
    distributed = pytest.importorskip('distributed')
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        res = bifurcation(Case(Omega=10.0, rocking_impact='paper'), 'A_h', VALUES, LENGTHS,
                          scheduler=cluster.scheduler_address)
    np.testing.assert_array_equal(res.theta_norm, serial.theta_norm)
    assert res.metadata['workers'].startswith('dask tcp://')


def test_interrupted_sweep_resumes_from_its_checkpoint(serial, tmp_path):
    ck = tmp_path / 'sweep.jsonl'
    base = Case(Omega=10.0, rocking_impact='paper')
    bifurcation(base, 'A_h', VALUES, LENGTHS, workers=1, checkpoint=ck)
    lines = ck.read_text().splitlines()
    ck.write_text('\n'.join(lines[:4]) + '\n' + lines[4][:20])  # 3 points done, one cut
    calls = []
    res = bifurcation(base, 'A_h', VALUES, LENGTHS, workers=1, checkpoint=ck,
                      on_progress=lambda s, f: calls.append(f))
    assert len(calls) == VALUES.size - 3
    np.testing.assert_array_equal(res.theta_norm, serial.theta_norm)
    with pytest.raises(ValueError, match='another run'):
        bifurcation(base, 'A_h', VALUES[:3], LENGTHS, workers=1, checkpoint=ck)


def test_results_file_is_self_describing(serial, tmp_path):
    path = serial.save(tmp_path / 'b.npz')
    back = SweepResult.load(path)
    assert back.base == serial.base and back.lengths == serial.lengths
    np.testing.assert_array_equal(back.axes['A_h'], VALUES)
    np.testing.assert_array_equal(back.theta_norm, serial.theta_norm)
    with np.load(path) as z:
        meta = json.loads(str(z['metadata']))
    assert meta['base_case']['rocking_impact'] == 'paper' and meta['units']['theta_norm']
    np.savez(tmp_path / 'other.npz', metadata=json.dumps({'format': 'x'}))
    with pytest.raises(ValueError, match='not a rocking_monitor sweep'):
        SweepResult.load(tmp_path / 'other.npz')


def test_response_map_covers_the_grid_and_marks_overturning():
    res = sweep(Case(), {'A_h': [2.0, 8.0], 'Omega': [0.5, 15.0]}, RunLengths(20, 10),
                workers=1)
    assert res.shape == (2, 2)
    kinds = res.kind.reshape(res.shape)
    assert kinds[1, 0] == 'overturned' and kinds[0, 1] != 'overturned'


def test_bad_sweep_parameters_are_named():
    with pytest.raises(ValueError, match="unknown case parameter 'A_x'"):
        bifurcation(Case(), 'A_x', [1.0])
    with pytest.raises(ValueError, match='n_sampled'):
        section(Case(), 10, 0)


def test_reproduce_writes_figures_and_a_report(tmp_path):
    from rocking_monitor.analysis.paper import Settings, reproduce
    report = reproduce(tmp_path, Settings(sweep=RunLengths(40, 20), tau_end=1500.0,
                                          psd_start=500.0, lyapunov_periods=200),
                       only=('13',))
    text = report.read_text()
    assert '## Fig. 13' in text and '| housner | paper |' in text
    assert 'a 1/3 subharmonic (1,3)' in text and text.count('**yes**') + text.count(
        '**no**') == 2
    for law in ('housner', 'paper'):
        assert (tmp_path / f'fig13_{law}.png').read_bytes()[:8] == PNG


def test_analyze_command_errors_are_clear(tmp_path):
    res = subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'analyze',
                          'bifurcation', '--values', '1:x:2', '--out', str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and 'start:stop:step' in res.stderr
    assert 'Traceback' not in res.stderr
