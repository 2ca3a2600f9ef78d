"""Replay benchmark: a one-hour, 100 Hz deck IMU bag (sea state) with 3 objects, read,
monitored and written back as MCAP; and the recording overhead on the node's callback.
Prints figures (and ratios against real time and against the node without recording)."""

import pathlib
import statistics
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from rocking_monitor.analysis.seastate import SeaState, deck_motion  # noqa: E402
from rocking_monitor.io import params as table  # noqa: E402
from rocking_monitor.io.bag_read import read_deck  # noqa: E402
from rocking_monitor.io.deck_bag import write_imu_bag  # noqa: E402
from rocking_monitor.io.replay import replay, run_replay  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
HOUR = 3600.0


def three_objects() -> dict:
    flat = table.flatten(table.load_yaml(ROOT / 'config' / 'deck_equipment.yaml'))
    flat['objects'] = ['generator', 'container', 'cabinet']
    flat.update({'cabinet.width': 0.6, 'cabinet.height': 2.0, 'cabinet.mu_s': 0.4,
                 'cabinet.mu_k': 0.35, 'cabinet.yaw': 1.2})
    return flat


def replay_throughput(folder: pathlib.Path) -> None:
    t0 = time.perf_counter()
    motion = deck_motion(SeaState(hs=2.5, tp=9.0), HOUR, 100.0, t0=1.8e9)
    bag = write_imu_bag(folder / 'hour.mcap', motion)
    print(f'generated 1 h sea-state bag ({motion.t.size} Imu msgs, '
          f'{bag.stat().st_size / 1e6:.1f} MB) in {time.perf_counter() - t0:.1f} s')
    flat = three_objects()
    run_replay(bag, flat)  # warm: compile or load every kernel
    t0 = time.perf_counter()
    deck = read_deck(bag)
    t_read = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = run_replay(bag, flat)
    t_run = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = replay(bag, folder / 'out.mcap', flat)
    t_all = time.perf_counter() - t0
    n = len(deck)
    print(f'read deck topic:             {t_read:6.2f} s  ({t_read / n * 1e6:.2f} us/msg)')
    print(f'read + monitor (3 objects):  {t_run:6.2f} s  = {HOUR / t_run:7.0f}x real time')
    print(f'read + monitor + write MCAP: {t_all:6.2f} s  = {HOUR / t_all:7.0f}x real time '
          f'(target >= 500x); {result.states_published} state msgs, {result.alerts} alerts, '
          f'{(folder / "out.mcap").stat().st_size / 1e6:.1f} MB')
    for s in result.monitor.statuses:
        print(f'   {s.name:>10}: final {s.mode.name}, max |theta/psi| {s.max_theta_norm:.3f}, '
              f'max slide {s.max_abs_slide:.3f} m, impacts {s.impacts}')


def recording_overhead(folder: pathlib.Path) -> None:
    """The node's deck callback with and without recording, called directly (no DDS)."""
    import rclpy
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import Imu

    from rocking_monitor.ros.convert import seconds_to_stamp
    from rocking_monitor.ros.node import RockingMonitorNode

    rclpy.init(args=['--ros-args', '--params-file', str(ROOT / 'config' /
                                                         'deck_equipment.yaml')])
    motion = deck_motion(SeaState(hs=2.5), 60.0, 100.0, t0=1.8e9)
    msgs = []
    for t, f in zip(motion.t, motion.f):
        m = Imu()
        m.header.stamp = seconds_to_stamp(t)
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = f
        msgs.append(m)
    per = {}
    for label, path in (('off', ''), ('on', str(folder / 'node.mcap'))):
        node = RockingMonitorNode(parameter_overrides=[
            Parameter('record_path', Parameter.Type.STRING, path)])
        times = []
        for m in msgs:
            t0 = time.perf_counter()
            node._on_deck(m)
            times.append(time.perf_counter() - t0)
        node.destroy_node()
        per[label] = times
        print(f'node callback, recording {label:>3}: median {statistics.median(times) * 1e6:6.1f}'
              f' us, p99 {np.percentile(times, 99) * 1e6:6.1f} us (2 objects, per sample)')
    ratio = statistics.median(per['on']) / statistics.median(per['off'])
    print(f'recording overhead: x{ratio:.2f} on the median callback')
    rclpy.shutdown()


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        replay_throughput(folder)
        recording_overhead(folder)


if __name__ == '__main__':
    main()
