"""Node benchmark over real DDS: the node in its own process, a deck IMU publisher here.

For 1 and 10 objects and input rates up to 2 kHz: samples dropped (sent minus accepted),
processing latency from a message's arrival in the callback to the last state published
(p50, p99, max, from the node's diagnostics), and the node's resident memory; then the cost
of the live Rerun feed at 1 kHz with 10 objects. Prints figures; asserts nothing.
"""

import os
import pathlib
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import qos_profile_sensor_data  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from rocking_monitor.ros.convert import seconds_to_stamp  # noqa: E402

G = 9.80665


def params_file(folder: pathlib.Path, n: int, extra: dict | None = None) -> pathlib.Path:
    base = yaml.safe_load((ROOT / 'config' / 'deck_equipment.yaml').read_text())
    p = base['rocking_monitor']['ros__parameters']
    names = [f'obj{i}' for i in range(n)]
    p['objects'] = names
    for i, name in enumerate(names):
        p[name] = {'width': 1.0 + 0.1 * i, 'height': 4.0, 'mu_s': 0.35, 'mu_k': 0.3,
                   'yaw': 0.1 * i, 'clearance': 0.5}
    p['input_queue_depth'] = 1000
    p['diagnostics_period'] = 0.5
    p.update(extra or {})
    path = folder / f'params_{n}.yaml'
    path.write_text(yaml.safe_dump(base))
    return path


def rss_kib(pid: int) -> int:
    for line in pathlib.Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    return -1


def measure(params: pathlib.Path, rates, seconds: float = 4.0):
    proc = subprocess.Popen([sys.executable, '-m', 'rocking_monitor.cli.main', 'node',
                             '--params-file', str(params)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    node = rclpy.create_node('bench_deck')
    pub = node.create_publisher(Imu, '/imu/data', qos_profile_sensor_data)
    diags = []
    node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 50)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    results = []
    try:
        end = time.monotonic() + 60
        while (pub.get_subscription_count() == 0 or not diags) and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        stamp = 1.8e9
        sent = 0
        for rate in rates:
            before = _accepted(diags)
            n = int(seconds * rate)
            msg = Imu()
            msg.linear_acceleration.z = G
            start = time.perf_counter()
            for k in range(n):
                due = start + k / rate
                while time.perf_counter() < due:
                    pass
                stamp += 1.0 / rate
                msg.header.stamp = seconds_to_stamp(stamp)
                msg.linear_acceleration.x = 2.0 * ((k % 50) / 25.0 - 1.0)
                pub.publish(msg)
                sent += 1
            achieved = n / (time.perf_counter() - start)
            t_end = time.monotonic() + 1.5
            while time.monotonic() < t_end:
                ex.spin_once(timeout_sec=0.05)
            values = _values(diags)
            got = int(values['accepted']) - before
            results.append((rate, achieved, n, got, values['latency_p50_ms'],
                            values['latency_p99_ms'], values['latency_max_ms'],
                            rss_kib(proc.pid)))
    finally:
        ex.shutdown()
        node.destroy_node()
        proc.terminate()
        proc.wait(timeout=30)
    return results


def _values(diags):
    last = diags[-1]
    return {kv.key: kv.value for kv in last.status[0].values}


def _accepted(diags):
    return int(_values(diags)['accepted']) if diags else 0


def main():
    rclpy.init()
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        print(f'{"objects":>7} {"rate Hz":>8} {"achieved":>9} {"sent":>6} {"accepted":>8} '
              f'{"dropped":>7} {"p50 ms":>7} {"p99 ms":>7} {"max ms":>7} {"RSS MiB":>8}')
        for n_obj in (1, 10):
            for row in measure(params_file(folder, n_obj), (100, 500, 1000, 2000)):
                rate, achieved, n, got, p50, p99, mx, rss = row
                print(f'{n_obj:7d} {rate:8d} {achieved:9.0f} {n:6d} {got:8d} {n - got:7d} '
                      f'{float(p50):7.3f} {float(p99):7.3f} {float(mx):7.3f} '
                      f'{rss / 1024:8.1f}')
        print('with the live Rerun feed (rerun_mode save):')
        rrd = folder / 'live.rrd'
        for row in measure(params_file(folder, 10, {'rerun_mode': 'save',
                                                     'rerun_path': str(rrd)}), (1000,)):
            rate, achieved, n, got, p50, p99, mx, rss = row
            print(f'{10:7d} {rate:8d} {achieved:9.0f} {n:6d} {got:8d} {n - got:7d} '
                  f'{float(p50):7.3f} {float(p99):7.3f} {float(mx):7.3f} {rss / 1024:8.1f}'
                  f'   ({rrd.stat().st_size / 1e6:.1f} MB .rrd)')
    rclpy.shutdown()


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    main()
