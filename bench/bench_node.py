"""Node benchmark from outside, as a user runs it: three processes over real DDS.

* the node: ``rocking-monitor node --params-file P`` (its own process, as deployed);
* a deck IMU publisher (``bench_node.py publish``): ``sensor_msgs/Imu`` at the rate, each
  stamped by the wall clock when it is sent; its index is its sequence number, kept with its
  stamp, and the states carry the stamp back;
* a listener (``bench_node.py listen``): ``~/state_array`` and ``~/states``, serialized, the
  arrival time of each, taken straight from rcl as the node takes its deck (rclpy's
  executor turn per message cost this measuring process a third of a core).

For 1, 10 and 100 objects at 100, 200 and 1000 Hz, with and without recording, on the
settings the README recommends (``publish_every`` keeping ``~/states`` at most 1000
messages/s in all; every sample in ``~/state_array``): inputs sent, inputs whose states
arrived (the rest are drops, wherever they happened), end-to-end latency from input publish
to arrival in the listener (p50, p99, max; the array message, and the last object's
``~/states`` message), node CPU [% of one core] and RSS over the run, and the model's own
cost per object-sample on the same deck motion (in-process, batch) beside the node's cost
per object-sample. Then the lever-arm cases (``bench_node.py lever`` alone): 100 objects at
200 Hz and 10 at 1 kHz, each object at a position of its own (the gyro carried, the transfer
on), beside the same case with every object at the IMU; and the two-plane cases
(``bench_node.py depth``): the same deck scale with every object given a footprint depth,
beside it planar, recording and forecast on. Prints the tables; asserts nothing.
``BENCH_SECONDS`` sets the seconds per case (6 by default; the p99 of a 6 s run rests on its
12 slowest samples, so compare runs of 30 s or more).
"""

import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

G = 9.80665
SECONDS = float(os.environ.get('BENCH_SECONDS', 6.0))  # [s] per case
RATES = (100, 200, 1000)
OBJECTS = (1, 10, 100)
TICKS = os.sysconf('SC_CLK_TCK')
WARM_UP = 0.5  # [s] at the start of each run left out of the latency figures (not of drops)


def publish_every(rate: float, n_obj: int) -> int:
    """The README's recommendation: ~/states at most 1000 messages/s in all."""
    return max(1, math.ceil(rate * n_obj / 1000))


def deck(t: np.ndarray) -> tuple[np.ndarray, ...]:
    """The demo's deck motion (the paper's case with sliding, and its small pitch): every
    object rocks. Returns f_x, f_y, f_z [m/s^2] and w_x, w_y, w_z [rad/s]."""
    from rocking_monitor.cli.demo import deck_motion
    both = [deck_motion(x) for x in t]
    f = np.array([b[0] for b in both])
    w = np.array([b[1] for b in both])
    return f[:, 0], f[:, 1], f[:, 2], w[:, 0], w[:, 1], w[:, 2]


def lever_arms(n: int) -> dict:
    """Each object at a position of its own on a 60 x 20 m deck (the IMU at the origin),
    with the gyro read for the transfer (what a deployment with a layout runs)."""
    return {'deck_rotation': 'gyro', 'rotation_filter': 0.0,
            **{f'obj{i}': {'x': -30.0 + 60.0 * (i % 10) / 9.0,
                           'y': -10.0 + 20.0 * (i // 10 % 10) / 9.0, 'z': 2.0 + i % 3}
               for i in range(n)}}


def params_file(folder: pathlib.Path, n: int, rate: float, record: str,
                extra: dict | None = None) -> pathlib.Path:
    base = yaml.safe_load((ROOT / 'config' / 'deck_equipment.yaml').read_text())
    p = base['/**']['ros__parameters']
    names = [f'obj{i}' for i in range(n)]
    for old in list(p['objects']):
        del p[old]
    p['objects'] = names
    for i, name in enumerate(names):
        p[name] = {'width': 1.0 + 0.01 * i, 'height': 4.0, 'mu_s': 0.35, 'mu_k': 0.3,
                   'yaw': 0.0, 'clearance': 0.5}
    p['publish_every'] = publish_every(rate, n)
    p['input_queue_depth'] = 200
    p['record_path'] = record
    for key, value in (extra or {}).items():
        if isinstance(value, dict):
            p[key].update(value)
        else:
            p[key] = value
    path = folder / f'params_{n}_{rate}.yaml'
    path.write_text(yaml.safe_dump(base))
    return path


# --- the publisher process -------------------------------------------------------------------
def run_publisher(rate: float, seconds: float, out: str) -> None:
    import rclpy
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Imu
    rclpy.init()
    node = rclpy.create_node('bench_deck')
    pub = node.create_publisher(Imu, '/imu/data', qos_profile_sensor_data)
    end = time.monotonic() + 60
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        time.sleep(0.05)
    time.sleep(1.0)  # let every other match settle
    n = int(seconds * rate)
    t = np.arange(n) / rate
    fx, fy, fz, wx, wy, wz = deck(t)
    stamps = np.zeros(n, dtype=np.int64)
    msg = Imu()
    msg.header.frame_id = 'deck_link'
    start = time.monotonic()
    for k in range(n):
        due = start + k / rate
        delay = due - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        now = time.time_ns()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now, 1_000_000_000)
        msg.linear_acceleration.x, msg.linear_acceleration.y = fx[k], fy[k]
        msg.linear_acceleration.z = fz[k]
        msg.angular_velocity.x, msg.angular_velocity.y = wx[k], wy[k]
        msg.angular_velocity.z = wz[k]
        pub.publish(msg)
        stamps[k] = now
    achieved = n / (time.monotonic() - start)
    np.savez(out, stamps=stamps, achieved=achieved)
    node.destroy_node()
    rclpy.shutdown()


# --- the listener process --------------------------------------------------------------------
def run_listener(seconds: float, out: str) -> None:
    import gc

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rocking_monitor_msgs.msg import RockingState, RockingStateArray
    rclpy.init()
    node = rclpy.create_node('bench_listener')
    arrays: list[tuple[int, int]] = []
    states: list[tuple[int, int]] = []

    def stamp(data: bytes) -> int:
        return (int.from_bytes(data[4:8], 'little', signed=True) * 1_000_000_000
                + int.from_bytes(data[8:12], 'little'))

    array_sub = node.create_subscription(RockingStateArray, '/rocking_monitor/state_array',
                                         lambda d: None, 1000, raw=True)
    state_sub = node.create_subscription(RockingState, '/rocking_monitor/states',
                                         lambda d: None, 10000, raw=True)
    diags: list[tuple[int, bytes]] = []  # kept serialized: decoding them would stall us
    diag_sub = node.create_subscription(DiagnosticArray, '/diagnostics', lambda d: None, 10,
                                        raw=True)
    # taken straight from rcl, as the node takes its deck (ros/deck_loop.py): the executor's
    # turn per message cost this measuring process a third of a core, on a 2-core machine
    # whose other core the node needs
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    wait_set = _rclpy.WaitSet(3, 0, 0, 0, 0, 0, node.context.handle)
    taking = ((array_sub, lambda d: arrays.append((stamp(d), time.time_ns()))),
              (state_sub, lambda d: states.append((stamp(d), time.time_ns()))),
              (diag_sub, lambda d: diags.append((time.time_ns(), d))))

    def spin_once(timeout: float) -> None:
        wait_set.clear_entities()
        for sub, _ in taking:
            wait_set.add_subscription(sub.handle)
        wait_set.wait(int(timeout * 1e9))
        for sub, keep in taking:
            for _ in range(10000):
                taken = sub.handle.take_message(sub.msg_type, True)
                if taken is None:
                    break
                keep(taken[0])

    gc.freeze()  # as the node does: no full collections of the start-up heap mid-run
    end = time.monotonic() + 60
    while time.monotonic() < end and not node.count_publishers('/rocking_monitor/state_array'):
        spin_once(0.05)
    print('ready', flush=True)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        spin_once(0.05)
    # the worst input status while the deck was publishing, and the last one then
    diag: dict[str, str] = {}
    last_processed = -1
    if arrays:
        from rclpy.serialization import deserialize_message
        first, last = arrays[0][1], arrays[-1][1]
        worst = -1
        for arrival, data in diags:
            if first <= arrival <= last + 500_000_000:
                st = deserialize_message(data, DiagnosticArray).status[0]
                values = {kv.key: kv.value for kv in st.values}
                if st.level[0] >= worst:
                    worst = st.level[0]
                    diag = dict(values, level=str(st.level[0]), message=st.message)
                diag.update({k: values[k] for k in ('latency_p99_ms', 'latency_max_ms')})
        # the node's count of processed inputs once the deck stopped
        for _, data in diags:
            st = deserialize_message(data, DiagnosticArray).status[0]
            last_processed = max(last_processed, int(next(
                (kv.value for kv in st.values if kv.key == 'processed'), -1)))
    np.savez(out, arrays=np.array(arrays, dtype=np.int64).reshape(-1, 2),
             states=np.array(states, dtype=np.int64).reshape(-1, 2),
             node_p99=float(diag.get('latency_p99_ms', 'nan')),
             node_max=float(diag.get('latency_max_ms', 'nan')),
             node_level=int(diag.get('level', -1)), node_message=diag.get('message', ''),
             node_processed=int(last_processed))
    node.destroy_node()
    rclpy.shutdown()


# --- the orchestrator ------------------------------------------------------------------------
def cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def children(pid: int) -> list[int]:
    """The node's helper processes (its recording writer, its forecast process)."""
    out = []
    for task in pathlib.Path(f'/proc/{pid}/task').iterdir():
        text = (task / 'children').read_text().split()
        out.extend(int(c) for c in text)
    return out


def helpers_cpu(pids: list[int]) -> float:
    total = 0.0
    for pid in pids:
        try:
            total += cpu_seconds(pid)
        except OSError:  # ended
            pass
    return total


def rss_mib(pid: int) -> float:
    for line in pathlib.Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    return float('nan')


def measure(folder: pathlib.Path, n_obj: int, rate: int, record: bool,
            extra: dict | None = None, seconds: float = SECONDS) -> dict:
    """One case (``extra``: more node parameters); the figures of the module docstring."""
    bag = str(folder / f'rec_{n_obj}_{rate}') if record else ''
    params = params_file(folder, n_obj, rate, bag, extra)
    env = dict(os.environ)
    node_log = folder / 'node.log'
    # BENCH_NODE_PREFIX: a command the node runs under (e.g. 'chrt -f -R 20')
    prefix = os.environ.get('BENCH_NODE_PREFIX', '').split()
    with open(node_log, 'w') as log:
        node = subprocess.Popen([*prefix, sys.executable, '-m', 'rocking_monitor.cli.main',
                                 'node',
                                 '--params-file', str(params)], stdout=log,
                                stderr=subprocess.STDOUT, env=env)
    listen_out = folder / 'listen.npz'
    pub_out = folder / 'pub.npz'
    listener = subprocess.Popen([sys.executable, __file__, 'listen', str(seconds + 8.0),
                                 str(listen_out)], stdout=subprocess.PIPE, text=True, env=env)
    try:
        listener.stdout.readline()  # 'ready': the node is up
        publisher = subprocess.Popen([sys.executable, __file__, 'publish', str(rate),
                                      str(seconds), str(pub_out)], env=env)
        time.sleep(1.2)  # the publisher's match wait
        cpu0, wall0 = cpu_seconds(node.pid), time.monotonic()
        helpers = children(node.pid)
        helpers0 = helpers_cpu(helpers)
        # BENCH_PROFILE=out.txt: py-spy samples of every node thread (pip install py-spy)
        spy = os.environ.get('BENCH_PROFILE')
        if spy:
            subprocess.run([str(pathlib.Path(sys.executable).with_name('py-spy')), 'record',
                            '--pid', str(node.pid), '--duration', str(int(seconds * 0.8)),
                            '--threads', '--nonblocking', '--rate', '400', '--format', 'raw',
                            '-o', spy],
                           capture_output=True, timeout=60)
        time.sleep(max(0.0, wall0 + seconds * 0.9 - time.monotonic()))
        helpers = sorted(set(helpers) | set(children(node.pid)))
        cpu1, wall1 = cpu_seconds(node.pid), time.monotonic()
        helpers1 = helpers_cpu(helpers)
        rss = rss_mib(node.pid)
        publisher.wait(timeout=120 + seconds)
        listener.wait(timeout=120 + seconds)
    finally:
        exited = node.poll()
        node.terminate()
        node.wait(timeout=30)
    if exited is not None:
        raise SystemExit(f'the node exited ({exited}) during the case: '
                         f'{node_log.read_text()[-2000:]}')
    sent = np.load(pub_out)
    got = np.load(listen_out)
    if os.environ.get('BENCH_DUMP'):  # a folder to keep the raw arrival records in
        dump = pathlib.Path(os.environ['BENCH_DUMP'])
        dump.mkdir(parents=True, exist_ok=True)
        np.savez(dump / f'case_{n_obj}_{rate}_{int(record)}.npz', stamps=sent['stamps'],
                 arrays=got['arrays'], states=got['states'])
    stamps = sent['stamps']
    arrays = got['arrays']
    arrived = np.isin(stamps, arrays[:, 0])
    steady = arrays[:, 0] >= stamps[0] + int(WARM_UP * 1e9)
    lat_a = (arrays[steady, 1] - arrays[steady, 0]) * 1e-6
    # the last object's per-object state of each published sample
    st = got['states']
    lat_s = np.array([])
    if st.size:
        order = np.lexsort((st[:, 1], st[:, 0]))
        st = st[order]
        last = np.r_[st[1:, 0] != st[:-1, 0], True] & (st[:, 0] >= stamps[0] + int(WARM_UP * 1e9))
        lat_s = (st[last, 1] - st[last, 0]) * 1e-6
    expected_states = (stamps.size // publish_every(rate, n_obj)) * n_obj
    return dict(sent=int(stamps.size), achieved=float(sent['achieved']),
                arrived=int(arrived.sum()), lat=np.percentile(lat_a, [50, 99, 100])
                if lat_a.size else [np.nan] * 3,
                lat_states=np.percentile(lat_s, 99) if lat_s.size else np.nan,
                states=int(st.shape[0]), expected_states=expected_states,
                cpu=100.0 * (cpu1 - cpu0) / (wall1 - wall0), rss=rss,
                helpers_cpu=100.0 * (helpers1 - helpers0) / (wall1 - wall0),
                node_p99=float(got['node_p99']), node_max=float(got['node_max']),
                node_level=int(got['node_level']), node_message=str(got['node_message']),
                processed=int(got['node_processed']))


def model_cost(n_obj: int, rate: int, extra: dict | None = None) -> float:
    """The model's own cost [us per object-sample] on the same deck motion, batch (best of
    three runs)."""
    from rocking_monitor.core.monitor import Monitor
    from rocking_monitor.io import params as table
    flat = table.flatten(yaml.safe_load(params_file(
        pathlib.Path(tempfile.gettempdir()), n_obj, rate, '', extra).read_text())['/**'][
        'ros__parameters'])
    _, objects, settings = table.monitor_config(flat)
    t = np.arange(int(SECONDS * rate)) / rate
    fx, fy, fz, wx, wy, wz = deck(t)
    Monitor(objects, settings).process_batch(t[:10], fx[:10], fy[:10], fz[:10], wx[:10],
                                             wy[:10], w_z=wz[:10])
    best = math.inf
    for _ in range(3):  # the best of three: the first run in a process pays for loading
        mon = Monitor(objects, settings)
        start = time.perf_counter()
        mon.process_batch(t, fx, fy, fz, wx, wy, store=False, w_z=wz)
        best = min(best, time.perf_counter() - start)
    return best / (t.size * n_obj) * 1e6


LEVELS = ('OK', 'WARN', 'ERROR', 'STALE')
DELIVERY_HEAD = (f'{"sent":>6} {"got":>6} {"drop":>5} {"p50 ms":>7} {"p99 ms":>7} '
                 f'{"max ms":>7}')


def delivery_cells(r: dict) -> str:
    """The columns every table shares: inputs sent, arrived, dropped; p50 / p99 / max ms."""
    p50, p99, mx = r['lat']
    return (f'{r["sent"]:6d} {r["arrived"]:6d} {r["sent"] - r["arrived"]:5d} '
            f'{p50:7.2f} {p99:7.2f} {mx:7.2f}')


def print_worst_diagnostics(r: dict) -> None:
    if r['node_level'] != 0:
        print(f'      worst /diagnostics during the run: {r["node_message"]}')


LEVER_CASES = ((100, 200), (10, 1000))


def lever_main(cases=LEVER_CASES) -> None:
    """Each object where it stands (lever arms, the gyro read) beside the same case with
    every object at the IMU, in the same run."""
    print('lever arms: every object at its own position (gyro transfer) against all at the '
          'IMU; no recording')
    print(f'{"objects":>7} {"Hz":>5} {"layout":>8} {DELIVERY_HEAD} '
          f'{"CPU %":>6} {"model us/os":>11} '
          f'{"diag":>4}')
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        for n_obj, rate in cases:
            for layout in ('at IMU', 'spread'):
                extra = lever_arms(n_obj) if layout == 'spread' else {'deck_rotation': 'gyro',
                                                                      'rotation_filter': 0.0}
                model = model_cost(n_obj, rate, extra)
                r = measure(folder, n_obj, rate, False, extra)
                print(f'{n_obj:7d} {rate:5d} {layout:>8} {delivery_cells(r)} '
                      f'{r["cpu"]:6.1f} {model:11.2f} {LEVELS[r["node_level"]]:>4}', flush=True)
                print_worst_diagnostics(r)


DECK_CASES = ((10, 1000), (100, 200))
# what a deployment runs, beside the plain case: the forecast updating all through the run
# (its window need not be full: a 10 s minimum and a 10 s period keep the forecast process busy
# from the 11th second on, the worst case for the deck callback), and the recording
DECK_MODES = {'plain': {'forecast_enabled': False},
              'rec': {'forecast_enabled': False},
              'fc': {'forecast_enabled': True, 'forecast_min_window': 10.0,
                     'forecast_max_order': 10, 'forecast_period': 10.0},
              'rec+fc': {'forecast_enabled': True, 'forecast_min_window': 10.0,
                         'forecast_max_order': 10, 'forecast_period': 10.0}}


def bag_counts(path: pathlib.Path) -> dict[str, int]:
    """Messages per topic of a bag folder, read by rosbags (a reader nobody here wrote)."""
    from rosbags.highlevel import AnyReader
    counts: dict[str, int] = {}
    with AnyReader([path]) as reader:
        for conn, _, _ in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    return counts


def deck_main(cases=DECK_CASES, modes=('plain', 'rec', 'rec+fc')) -> None:
    """The deck-scale cases with everything on that a deployment runs, beside the plain case
    in the same run; each recording read back by rosbags and checked complete (every input
    the node processed and its state array in the bag)."""
    print(f'deck scale, {SECONDS:g} s per case: plain / recording / recording + forecast; '
          'latency input publish -> ~/state_array in another process; CPU: the node, '
          '"help": its writer and forecast processes (% of one core); "bag": inputs and '
          'state arrays in the recording (rosbags) of the inputs the node processed')
    print(f'{"objects":>7} {"Hz":>5} {"case":>7} {DELIVERY_HEAD} '
          f'{"CPU %":>6} {"help %":>6} '
          f'{"cb p99":>6} {"bag":>19} {"diag":>4}')
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        for n_obj, rate in cases:
            for mode in modes:
                record = mode.startswith('rec')
                r = measure(folder, n_obj, rate, record, DECK_MODES[mode])
                bag = '-'
                if record:
                    counts = bag_counts(folder / f'rec_{n_obj}_{rate}')
                    imu = counts.get('/imu/data', 0)
                    arr = counts.get('/rocking_monitor/state_array', 0)
                    bag = f'{imu}/{arr} of {r["processed"]}'
                    if imu != r['processed'] or arr != imu:
                        bag += ' !'
                    shutil.rmtree(folder / f'rec_{n_obj}_{rate}')
                print(f'{n_obj:7d} {rate:5d} {mode:>7} {delivery_cells(r)} '
                      f'{r["cpu"]:6.1f} {r["helpers_cpu"]:6.1f} {r["node_p99"]:6.2f} {bag:>19} '
                      f'{LEVELS[r["node_level"]]:>4}', flush=True)
                print_worst_diagnostics(r)


def footprints(n: int, depth: float) -> dict:
    """Every object turned 0.5 rad on the deck (so the deck's x motion has a component
    across it) and, with ``depth`` > 0 [m], given that footprint depth: its across plane and
    the shared friction cone run."""
    extra = {'yaw': 0.5, **({'depth': depth} if depth > 0.0 else {})}
    return {f'obj{i}': dict(extra) for i in range(n)}


def depth_main(cases=DECK_CASES) -> None:
    """Objects with a footprint depth (two planes) beside the same objects planar, with the
    recording and the forecast on, in the same run; and the model's own cost of each."""
    print(f'two planes, {SECONDS:g} s per case, recording + forecast on: every object at yaw '
          '0.5 rad, planar or with a depth of 1.2 m; "model us/os": the monitor alone per '
          'object-sample, and its ratio to the planar one')
    print(f'{"objects":>7} {"Hz":>5} {"layout":>7} {DELIVERY_HEAD} {"CPU %":>6} '
          f'{"cb p99":>6} {"model us/os":>11} {"ratio":>5} {"diag":>4}')
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        for n_obj, rate in cases:
            planar = None
            for layout, depth in (('planar', 0.0), ('depth', 1.2)):
                extra = {**DECK_MODES['rec+fc'], **footprints(n_obj, depth)}
                model = model_cost(n_obj, rate, extra)
                planar = planar or model
                r = measure(folder, n_obj, rate, True, extra)
                shutil.rmtree(folder / f'rec_{n_obj}_{rate}', ignore_errors=True)
                print(f'{n_obj:7d} {rate:5d} {layout:>7} {delivery_cells(r)} {r["cpu"]:6.1f} '
                      f'{r["node_p99"]:6.2f} {model:11.2f} {model / planar:5.2f} '
                      f'{LEVELS[r["node_level"]]:>4}', flush=True)
                print_worst_diagnostics(r)


def main(objects=OBJECTS, rates=RATES, records=(False, True)) -> None:
    print(f'{SECONDS:g} s per case; node CPU in % of one core; latency from input publish to '
          f'arrival in another process, after the first {WARM_UP:g} s; "st p99": the last '
          'object\'s ~/states message of a sample; "cb": the node\'s own callback time; '
          '"node us/os": node CPU per object-sample, "model us/os": the model alone')
    head = (f'{"objects":>7} {"Hz":>5} {"rec":>4} {"every":>5} {DELIVERY_HEAD} {"st p99":>7} '
            f'{"states":>12} {"CPU %":>6} {"RSS MiB":>7} {"node us/os":>10} '
            f'{"model us/os":>11} {"cb p99":>6} {"cb max":>6} {"diag":>4}')
    print(head)
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        for n_obj in objects:
            for rate in rates:
                model = model_cost(n_obj, rate)
                for record in records:
                    r = measure(folder, n_obj, rate, record)
                    per = r['cpu'] / 100.0 / (rate * n_obj) * 1e6
                    print(f'{n_obj:7d} {rate:5d} {"yes" if record else "no":>4} '
                          f'{publish_every(rate, n_obj):5d} {delivery_cells(r)} '
                          f'{r["lat_states"]:7.2f} {r["states"]:>5d}/{r["expected_states"]:<6d} '
                          f'{r["cpu"]:6.1f} {r["rss"]:7.1f} {per:10.2f} {model:11.2f} '
                          f'{r["node_p99"]:6.2f} {r["node_max"]:6.2f} '
                          f'{LEVELS[r["node_level"]]:>4}', flush=True)
                    print_worst_diagnostics(r)


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if len(sys.argv) > 1 and sys.argv[1] == 'publish':
        run_publisher(float(sys.argv[2]), float(sys.argv[3]), sys.argv[4])
    elif len(sys.argv) > 1 and sys.argv[1] == 'listen':
        run_listener(float(sys.argv[2]), sys.argv[3])
    elif len(sys.argv) > 1 and sys.argv[1] == 'lever':  # bench_node.py lever: the layouts
        lever_main()
    elif len(sys.argv) > 1 and sys.argv[1] == 'depth':  # bench_node.py depth: two planes
        depth_main()
    elif len(sys.argv) > 1 and sys.argv[1] == 'deck':  # bench_node.py deck [OBJ RATE]
        deck_main(((int(sys.argv[2]), int(sys.argv[3])),) if len(sys.argv) > 3 else DECK_CASES)
    elif len(sys.argv) > 1:  # bench_node.py OBJECTS RATE [rec]: one case
        main((int(sys.argv[1]),), (int(sys.argv[2]),),
             (True,) if sys.argv[3:] == ['rec'] else (False,))
    else:
        main()
        deck_main()
        lever_main()
        depth_main()
