"""The node's start: after the warm-up the deck callback compiles nothing (the first real
samples are processed at full speed even on a cold cache), and a stop request during a cold
warm-up is acted on at once."""

import os
import pathlib
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

CALLBACK_COMPILES = textwrap.dedent('''
    import math, sys
    import rclpy
    from rclpy.parameter import Parameter
    rclpy.init()
    from rocking_monitor.ros.node import RockingMonitorNode
    from rocking_monitor.io import cdr
    node = RockingMonitorNode(parameter_overrides=[
        Parameter('forecast_enabled', value=True), Parameter('max_stamp_lag', value=0.0),
        Parameter('record_path', value=sys.argv[1])])
    from numba.core.dispatcher import Dispatcher
    compiled = []
    original = Dispatcher._compile_for_args
    def spy(self, *args, **kwargs):  # every compile or cache load passes here
        compiled.append(self.py_func.__qualname__)
        return original(self, *args, **kwargs)
    Dispatcher._compile_for_args = spy
    for i in range(400):  # 2 s at 200 Hz, rocking: every path of the callback
        t = 1000.0 + i * 0.005
        f = (6.0 * math.sin(2 * math.pi * t), 0.5, 9.80665)
        node._on_deck(cdr.encode_imu(int(t), int(round((t % 1) * 1e9)) % 10 ** 9, '', f),
                      None)
    accepted = node.monitor.counters.accepted
    node.stop_input()
    node.destroy_node()
    rclpy.try_shutdown()
    print('compiled in the callback:', sorted(set(compiled)), 'accepted:', accepted)
    sys.exit(1 if compiled or accepted != 400 else 0)
''')


@pytest.mark.timeout(300)
def test_the_deck_callback_compiles_nothing_after_the_warm_up(tmp_path):
    """Before, the forecast's binning kernel compiled inside the first deck callback (a
    771 ms stall on a cold cache: the first 104 samples at 200 Hz lost)."""
    proc = subprocess.run([sys.executable, '-c', CALLBACK_COMPILES, str(tmp_path / 'r.mcap')],
                          capture_output=True, text=True, timeout=280, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'compiled in the callback: []' in proc.stdout


@pytest.mark.timeout(120)
@pytest.mark.parametrize('delay', [3.0, 4.5, 6.0, 8.0])  # [s]: different kernels compiling
def test_a_stop_request_during_a_cold_warm_up_is_acted_on_at_once(tmp_path, delay):
    """On an empty numba cache the warm-up compiles for about a minute; SIGINT there ends
    the node within seconds, exit 0, no traceback (it was not acted on within 30 s). A race
    with the compiler: an interrupt inside one of its C callbacks is swallowed and delivered
    again, and one that breaks a compile half way is the stop too (it was a traceback, or a
    SIGSEGV at exit, in 1 of 14 loaded runs); each delay lands in another phase."""
    env = {**os.environ, 'NUMBA_CACHE_DIR': str(tmp_path / 'cold_cache')}
    proc = subprocess.Popen([sys.executable, '-m', 'rocking_monitor.cli.main', 'node'],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env, cwd=ROOT)
    try:
        time.sleep(delay)  # imports done, compiling
        assert proc.poll() is None
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    assert 'Traceback' not in out
    assert 'monitoring' not in out  # it stopped before subscribing
    assert took < 30.0, f'{took:.1f} s after SIGINT'


@pytest.mark.timeout(120)
def test_a_sample_arriving_as_the_context_shuts_down_publishes_nothing_and_raises_nothing(
        tmp_path):
    """The shutdown race made deterministic: the context goes down (as rclpy's signal
    thread does it) and then the deck callback runs with a sample in hand. It used to raise
    `RCLError: Failed to publish` out of the callback (exit -2 and a traceback at SIGINT);
    now it stops taking samples, and the recording still closes complete."""
    import rclpy
    from mcap.reader import make_reader
    from rclpy.parameter import Parameter

    from rocking_monitor.io import cdr
    from rocking_monitor.ros.node import RockingMonitorNode
    context = rclpy.Context()
    rclpy.init(context=context)
    record = tmp_path / 'r.mcap'
    node = RockingMonitorNode(context=context, parameter_overrides=[
        Parameter('max_stamp_lag', value=0.0), Parameter('record_path', value=str(record))])
    try:
        node._on_deck(cdr.encode_imu(1000, 0, '', (0.0, 0.0, 9.80665)), None)
        assert node.monitor.counters.accepted == 1
        rclpy.shutdown(context=context)
        node._on_deck(cdr.encode_imu(1000, 10_000_000, '', (0.5, 0.0, 9.80665)), None)
        node._on_deck(cdr.encode_imu(1000, 20_000_000, '', (0.5, 0.0, 9.80665)), None)
        assert node.monitor.counters.accepted <= 2
    finally:
        node.destroy_node()
    with open(record, 'rb') as f:
        assert make_reader(f).get_summary() is not None


FORECAST_AFTER_SETUP = textwrap.dedent('''
    import sys
    from rocking_monitor.core.kernels import ensemble
    from rocking_monitor.io import warm_up
    from rocking_monitor.io import params as table
    from rocking_monitor.core.monitor import Monitor
    _, objects, settings = table.monitor_config({})
    warm_up.warm_forecast(Monitor(objects, settings))
    stats = ensemble.run_ensemble.stats
    print('hits', stats.cache_hits, 'misses', stats.cache_misses)
    sys.exit(0 if sum(stats.cache_hits.values()) and not sum(stats.cache_misses.values())
             else 1)
''')


@pytest.mark.timeout(400)
def test_make_setup_s_warm_up_leaves_the_forecast_kernels_in_the_cache(tmp_path):
    """On a cache without the forecast's ensemble, `python -m rocking_monitor.io.warm_up`
    (what `make setup` runs) compiles it, so a later process (the node's forecast worker)
    loads it from the cache: on a fresh clone the first forecast compiled for longer than
    the demo's period and the later ones were skipped. (The cache is the shared one less
    every ensemble kernel: its other kernels, which the ensemble's compile reads, would
    take another minute from nothing.)"""
    cache = tmp_path / 'cache'
    shared = os.environ.get('NUMBA_CACHE_DIR', str(ROOT / '.numba_cache'))
    if os.path.isdir(shared):
        shutil.copytree(shared, cache, ignore=shutil.ignore_patterns('ensemble.*'))
    assert not list(cache.rglob('ensemble.*'))
    env = {**os.environ, 'NUMBA_CACHE_DIR': str(cache)}
    setup = subprocess.run([sys.executable, '-m', 'rocking_monitor.io.warm_up'], env=env,
                           cwd=ROOT, capture_output=True, text=True, timeout=380)
    assert setup.returncode == 0, setup.stderr[-2000:]
    assert list(cache.rglob('ensemble.run_ensemble-*.nbi'))
    later = subprocess.run([sys.executable, '-c', FORECAST_AFTER_SETUP], env=env, cwd=ROOT,
                           capture_output=True, text=True, timeout=120)
    assert later.returncode == 0, later.stdout + later.stderr[-2000:]


@pytest.mark.timeout(400)
def test_the_same_sources_installed_elsewhere_load_the_kernels_compiled_here(tmp_path):
    """A copy of the package at another path (a colcon install space, a second clone) loads
    the forecast's ensemble this checkout compiled into the same cache, compiling nothing
    (numba's own locator named the cache's folders after each source's absolute path)."""
    from rocking_monitor.core.monitor import Monitor
    from rocking_monitor.io import params as table
    from rocking_monitor.io import warm_up
    _, objects, settings = table.monitor_config({})
    warm_up.warm_forecast(Monitor(objects, settings))  # loaded, or compiled into the cache
    elsewhere = tmp_path / 'elsewhere'
    shutil.copytree(ROOT / 'rocking_monitor', elsewhere / 'rocking_monitor',
                    ignore=shutil.ignore_patterns('__pycache__'))
    check = 'import rocking_monitor; print(rocking_monitor.__file__)\n' + FORECAST_AFTER_SETUP
    later = subprocess.run([sys.executable, '-c', check], cwd=tmp_path,
                           env={**os.environ, 'PYTHONPATH': str(elsewhere)},
                           capture_output=True, text=True, timeout=300)
    assert later.returncode == 0, later.stdout + later.stderr[-2000:]
    assert later.stdout.startswith(str(elsewhere)), later.stdout


def test_a_source_that_differs_elsewhere_gets_a_cache_folder_of_its_own(tmp_path):
    """The cache folder of a file is its path inside the package and its content: an
    identical copy elsewhere shares it, one that differs (an `io/cdr.py` of another
    revision, which the top folder's digest of `core` does not cover) does not, so two
    installs never read each other's index and data (a reviewer ran one's code in the
    other)."""
    elsewhere = tmp_path / 'elsewhere'
    shutil.copytree(ROOT / 'rocking_monitor', elsewhere / 'rocking_monitor',
                    ignore=shutil.ignore_patterns('__pycache__'))
    with open(elsewhere / 'rocking_monitor' / 'io' / 'cdr.py', 'a') as f:
        f.write('# another revision\n')
    names = textwrap.dedent('''
        import pathlib, rocking_monitor
        from rocking_monitor.core.kernels.jit import PackageCacheLocator
        package = pathlib.Path(rocking_monitor.__file__).parent
        for rel in ('core/kernels/ensemble.py', 'io/cdr.py'):
            print(PackageCacheLocator.get_suitable_cache_subpath(str(package / rel)))
    ''')

    def subpaths(root):
        run = subprocess.run([sys.executable, '-c', names], cwd=tmp_path, text=True,
                             env={**os.environ, 'PYTHONPATH': str(root)},
                             capture_output=True, timeout=120)
        assert run.returncode == 0, run.stderr[-2000:]
        return run.stdout.split()
    (ensemble_here, cdr_here), (ensemble_there, cdr_there) = subpaths(ROOT), subpaths(elsewhere)
    assert ensemble_here == ensemble_there
    assert ensemble_here.startswith('rocking_monitor-core-kernels-ensemble-')
    assert cdr_here != cdr_there and cdr_here.startswith('rocking_monitor-io-cdr-')
