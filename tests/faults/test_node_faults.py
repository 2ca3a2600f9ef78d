"""The node in its own process, driven by an independent publisher: every bad parameters file
ends in exit 2 with a clear message; SIGINT and SIGTERM at start-up, during the warm-up and at
full load while recording end in exit 0 with the recording complete (summary written) and no
traceback."""

import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest

rclpy = pytest.importorskip('rclpy')

from mcap.reader import make_reader  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
PARAMS = ROOT / 'config' / 'deck_equipment.yaml'
NODE = [sys.executable, '-m', 'rocking_monitor.cli.main', 'node']

BAD_FILES = {
    'missing': (None, 'does not exist'),
    'random bytes': (bytes(range(256)) * 4, 'parameters file'),
    'bad YAML': (b'/**:\n  ros__parameters: [unclosed\n', 'not valid YAML'),
    'a list at the top': (b'- a\n- b\n', 'holds a list at the top'),
    'no ros__parameters': (b'/**:\n  params:\n    max_gap: 0.5\n', 'no "ros__parameters:"'),
    'another node': (b'other_node:\n  ros__parameters:\n    max_gap: 0.5\n',
                     "no section for node 'rocking_monitor'"),
    'empty': (b'', 'is empty'),
    'a folder': ('dir', 'is a folder'),
    'no objects': (b'/**:\n  ros__parameters:\n    objects: []\n',
                   'parameter objects is empty: give the names'),
    'warn after error': (b'/**:\n  ros__parameters:\n    silence_warn: 10.0\n'
                         b'    silence_error: 2.0\n', 'silence_warn (10.0 s) must be <='),
    'alert above critical': (b'/**:\n  ros__parameters:\n    forecast_alert_probability: 0.9\n',
                             'parameter forecast_alert_probability (0.9) and '
                             'forecast_critical_probability (0.5) must satisfy'),
}


@pytest.mark.parametrize('case', list(BAD_FILES))
def test_a_bad_params_file_exits_2_with_what_is_wrong(tmp_path, case):
    content, message = BAD_FILES[case]
    path = tmp_path / 'params.yaml'
    if content == 'dir':
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    proc = subprocess.run([*NODE, '--params-file', str(path)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert message in proc.stderr and 'Traceback' not in proc.stdout + proc.stderr


def _start(tmp_path, record, rerun=False):
    extra = ['-p', 'rerun_mode:=save', '-p', f'rerun_path:={tmp_path / "live.rrd"}'] \
        if rerun else []
    return subprocess.Popen([*NODE, '--params-file', str(PARAMS), '--ros-args', '-p',
                             f'record_path:={record}', *extra], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _wait_for(proc, text, timeout=120.0):
    lines = []
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return lines
    raise AssertionError(''.join(lines))


class Flood:
    """An rclpy publisher in this process sending Imu samples at ``rate`` Hz."""

    def __init__(self, rate=1000.0):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('flood', context=self.context)
        self.pub = self.node.create_publisher(Imu, '/imu/data', QoSProfile(
            depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.rate = rate
        self.sent = 0
        self.running = True
        self.thread = threading.Thread(target=self._run)
        self.thread.start()

    def _run(self):
        t0 = time.monotonic()
        while self.running and time.monotonic() - t0 < 60.0:
            msg = Imu()
            t = 1000.0 + self.sent / self.rate
            msg.header.stamp.sec = int(t)
            msg.header.stamp.nanosec = int(round((t - int(t)) * 1e9)) % 1_000_000_000
            msg.linear_acceleration.z = 9.80665
            msg.linear_acceleration.x = 3.0 if (self.sent // 200) % 2 else -3.0
            self.pub.publish(msg)
            self.sent += 1
            pause = t0 + self.sent / self.rate - time.monotonic()
            if pause > 0:
                time.sleep(pause)

    def close(self):
        self.running = False
        self.thread.join(timeout=10.0)
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
@pytest.mark.parametrize('phase', ['start-up', 'warm-up', 'full load', 'full load, Rerun'])
def test_a_signal_at_any_phase_ends_cleanly_with_the_recording_complete(tmp_path, phase, sig):
    record = tmp_path / 'run.mcap'
    flood = Flood() if phase.startswith('full load') else None
    proc = _start(tmp_path, record, rerun='Rerun' in phase)
    try:
        if phase == 'start-up':
            time.sleep(0.3)
        elif phase == 'warm-up':
            _wait_for(proc, 'rocking_monitor')  # any first output: the node is being built
        else:
            _wait_for(proc, 'monitoring 2 object(s)')  # (with Rerun: after its line)
            end = time.monotonic() + 60.0  # discovery can take seconds on a loaded machine
            while flood.pub.get_subscription_count() == 0 and time.monotonic() < end:
                time.sleep(0.05)
            time.sleep(2.0)  # 1 kHz for 2 s
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=60)
    finally:
        if flood is not None:
            flood.close()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    assert 'Traceback' not in out and 'InvalidHandle' not in out
    if record.exists():
        with open(record, 'rb') as f:
            summary = make_reader(f).get_summary()
        assert summary is not None  # finished: summary and index written
        if phase.startswith('full load'):
            counts = summary.statistics.channel_message_counts
            topics = {ch.topic: counts.get(cid, 0) for cid, ch in summary.channels.items()}
            # every sample the node took has its states: shutdown waited for the callback
            assert topics.get('/imu/data', 0) > 100
            assert topics['/rocking_monitor/states'] == 2 * topics['/imu/data']
    if 'Rerun' in phase:
        assert (tmp_path / 'live.rrd').stat().st_size > 0


def _ten_objects(tmp_path, record):
    import yaml
    base = yaml.safe_load(PARAMS.read_text())
    p = base['/**']['ros__parameters']
    for old in list(p['objects']):
        del p[old]
    p['objects'] = [f'obj{i}' for i in range(10)]
    for i, name in enumerate(p['objects']):
        p[name] = {'width': 1.0 + 0.01 * i, 'height': 4.0, 'mu_s': 0.35, 'mu_k': 0.3}
    p.update(publish_every=10, input_queue_depth=200, record_path=str(record),
             forecast_enabled=True, forecast_window=10.0, forecast_min_window=10.0,
             forecast_period=5.0, forecast_horizon=5.0, forecast_members=16,
             forecast_max_order=4)
    path = tmp_path / 'ten.yaml'
    path.write_text(yaml.safe_dump(base))
    return path


RACE_REPEATS = 6


def _interrupt_cleanly(cmd, ready, pause, record, run):
    """Start ``cmd``, wait for the line ``ready``, SIGINT it after ``pause`` [s]: exit 0, no
    traceback or failed publish, and the recording ``record`` complete (summary written).
    Returns the output."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        _wait_for(proc, ready)
        time.sleep(pause)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, (run, out)
    assert 'Traceback' not in out and 'Failed to publish' not in out, (run, out)
    with open(record, 'rb') as f:
        assert make_reader(f).get_summary() is not None, run
    return out


@pytest.mark.timeout(600)
def test_sigint_at_full_load_while_recording_never_ends_in_a_traceback(tmp_path):
    """10 objects at 1 kHz, recording and forecast on, SIGINT at a different moment of the
    load each time (a race is tested many times): exit 0, no traceback, no failed publish,
    and the recording complete every time (it could end with `RCLError: Failed to publish`
    raised from the deck callback while the context shut down)."""
    import random
    rng = random.Random(7)
    flood = Flood()
    try:
        for run in range(RACE_REPEATS):
            record = tmp_path / f'run{run}.mcap'
            _interrupt_cleanly([*NODE, '--params-file', str(_ten_objects(tmp_path, record))],
                               'monitoring 10 object(s)', 0.5 + rng.random() * 2.0, record,
                               run)
    finally:
        flood.close()


@pytest.mark.timeout(600)
def test_sigint_during_the_demo_at_1khz_never_ends_in_a_traceback(tmp_path):
    """The demo (node, IMU and listener in one process, recording) stopped by SIGINT at a
    different moment each time: exit 0, no traceback, the recording complete (the demo used
    rclpy's own signal handler, which shut the context down under a publish)."""
    import random
    rng = random.Random(11)
    for run in range(RACE_REPEATS):
        out_dir = tmp_path / f'demo{run}'
        out = _interrupt_cleanly(
            [sys.executable, '-m', 'rocking_monitor.cli.main', 'demo', '--rate', '1000',
             '--duration', '30', '--out', str(out_dir)], 'deck samples at 1000 Hz',
            0.3 + rng.random() * 2.5, out_dir / 'demo.mcap', run)
        assert 'summary:' in out, (run, out)
