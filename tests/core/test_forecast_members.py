"""A forecast member steps each object exactly as the monitor would on the same samples:
the same input rule (rotation low-pass, lever-arm transfer where the object stands), the
same model step, bit for bit."""

import copy
import math

import numpy as np
import pytest

from rocking_monitor.analysis.seastate import SeaState, deck_motion
from rocking_monitor.core import Block
from rocking_monitor.core import layout as lay
from rocking_monitor.core.forecast import forecast_params
from rocking_monitor.core.kernels import ensemble
from rocking_monitor.core.monitor import Monitor, MonitoredObject, MonitorSettings

COMPARED = [lay.S_T, lay.S_THETA, lay.S_OMEGA, lay.S_U, lay.S_V, lay.S_MODE, lay.S_SIGMA,
            lay.S_NU, lay.S_IMPACTS, lay.S_FLAGS]


@pytest.mark.parametrize('origin', [0.0, 1797927000.0])  # [s] stamps from 0, and of 2026
@pytest.mark.parametrize('rotation_filter', [0.0, 0.05])
def test_a_member_steps_each_object_as_the_monitor_would_where_it_stands(rotation_filter,
                                                                        origin):
    sea = SeaState(hs=3.0, heading=math.radians(80.0), imu_position=(0.0, 0.0, 0.0), seed=4)
    past = deck_motion(sea, 60.0, 4.0)
    future = deck_motion(sea, 30.0, 4.0, t0=60.25)
    # at the IMU a low-friction crate that slides; 27 m away a block that rocks there only
    objects = [MonitoredObject('at_imu', Block(1.0, 4.0, mu_s=0.06, mu_k=0.05), yaw=0.6),
               MonitoredObject('away', Block(1.0, 4.0, mu_s=0.6, mu_k=0.5), yaw=0.6,
                               position=(25.0, -4.0, 10.0)),
               # and one with a depth: its two planes and their shared cone
               MonitoredObject('deep', Block(1.0, 4.0, mu_s=0.12, mu_k=0.1), yaw=0.6,
                               position=(5.0, 3.0, 2.0), depth=0.8)]
    mon = Monitor(objects, MonitorSettings(gravity_included=False, deck_rotation='gyro',
                                           rotation_filter=rotation_filter))
    mon.process_batch(past.t + origin, past.f[:, 0], past.f[:, 1], past.f[:, 2] - 9.80665,
                      *past.omega[:, :2].T, w_z=past.omega[:, 2])
    # the monitor goes on over the future's samples from the same state, on the members'
    # model step
    params = forecast_params(mon.params, 0.05)
    twin = copy.deepcopy(mon)
    twin.params = params.copy()
    a_z = future.f[:, 2] - 9.80665
    twin.process_batch(future.t + origin, future.f[:, 0], future.f[:, 1], a_z,
                       *future.omega[:, :2].T, w_z=future.omega[:, 2])
    channels = np.column_stack([future.f[:, 0], future.f[:, 1], a_z, future.omega])
    # the members run on the monitor's clock (stamps minus its origin)
    t0 = float(mon.t) - mon.clock_origin
    t_first = float(future.t[0]) + origin - mon.clock_origin
    clock = (t0, t_first, 0.25, t_first + float(future.t[-1] - future.t[0]) - t0)
    for i in range(len(objects)):
        j = int(mon.object_rows[i, lay.OBJ_ACROSS])
        rows = [i] if j < 0 else [i, j]
        st = mon.states[rows].copy()
        res = np.zeros(lay.RES_COLS)
        ensemble.run_future(st, params[rows], mon.object_rows[rows], mon.last_rows[rows].copy(),
                            mon.deck_row.copy(), mon.settings_row, channels, clock, res,
                            np.empty(0), 0)
        np.testing.assert_array_equal(st[:, COMPARED], twin.states[rows][:, COMPARED])
        assert res[lay.RES_OVERTURNED] == float((twin.states[rows, lay.S_MODE] == 4).any())
    # the object with a depth slid in both planes over the future
    deep = [2, int(mon.object_rows[2, lay.OBJ_ACROSS])]
    assert (np.abs(twin.states[deep, lay.S_U] - mon.states[deep, lay.S_U]) > 0.01).all()
    # a real comparison: over the future the crate slid and the block rocked, neither fell
    assert abs(twin.states[0, lay.S_U] - mon.states[0, lay.S_U]) > 0.01
    assert twin.states[1, lay.S_IMPACTS] > mon.states[1, lay.S_IMPACTS]
    assert not (twin.states[:, lay.S_MODE] == 4).any()
