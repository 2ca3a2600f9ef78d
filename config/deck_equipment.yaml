# Equipment on the deck, for rocking_monitor (ROS 2 parameters file).
# Generated from rocking_monitor/io/params.py (python -m rocking_monitor.io.params);
# every parameter, with its default, unit and meaning. Floats need a decimal point.
/**:
  ros__parameters:
    input_type: imu  # deck input message: imu (sensor_msgs/Imu) or accel (geometry_msgs/AccelStamped)
    input_topic: imu/data  # deck acceleration topic (relative names follow the node namespace)
    gravity_included: true  # input is specific force including gravity (raw accelerometer: +9.81 on z at rest); false for acceleration without gravity
    deck_rotation: 'off'  # the deck's angular acceleration in the rocking equations (spec §9 Euler moment): off, gyro (Imu angular_velocity, differentiated between samples) or angular_accel (AccelStamped accel.angular)
    rotation_filter: 0.05  # [s] time constant of the low-pass filter on the deck's angular acceleration (0: none)
    imu_x: 0.0  # [m] the IMU's position along the deck's x axis (forward; deck frame frame_id, REP-103); objects away from it are excited where they stand
    imu_y: 0.0  # [m] the IMU's position along the deck's y axis (to port)
    imu_z: 0.0  # [m] the IMU's height along the deck's z axis (up)
    imu_roll: 0.0  # [rad] the IMU's mounting: roll of its axes against the deck's (fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll), v_deck = R v_imu)
    imu_pitch: 0.0  # [rad] the IMU's mounting: pitch of its axes against the deck's
    imu_yaw: 0.0  # [rad] the IMU's mounting: yaw of its axes against the deck's
    input_queue_depth: 50  # [samples] subscription queue depth (sensor-data QoS)
    max_gap: 0.5  # [s] a longer gap between stamps restarts the objects from rest (settable at run time)
    max_accel: 49.03325  # [m/s^2] samples beyond this (any axis, gravity removed) are rejected as implausible (settable at run time)
    publish_every: 1  # [samples] publish states every n-th accepted sample (settable at run time)
    alert_period: 1.0  # [s] steady re-publication period of risk alerts (settable at run time)
    alert_deadband: 0.1  # an alert level clears only below its thresholds lowered by this fraction (energy, theta/psi, clearance) (settable at run time)
    alert_on_delay: 0.0  # [s] a rise of the alert level (below CRITICAL) must hold this long; CRITICAL and OVERTURNED are never delayed (settable at run time)
    alert_off_delay: 5.0  # [s] a fall of the alert level must hold this long (settable at run time)
    publish_array: true  # publish ~/state_array (every object in one message) at every accepted sample, whatever publish_every says
    diagnostics_period: 1.0  # [s] period of /diagnostics
    silence_warn: 1.0  # [s] /diagnostics goes WARN when no deck sample has arrived for this long (also before the first) (settable at run time)
    silence_error: 5.0  # [s] /diagnostics goes ERROR when no deck sample has arrived for this long (settable at run time)
    max_stamp_lag: 1.0  # [s] /diagnostics goes ERROR when a sample arrives this much later than its header stamp (0: no limit; for sensors whose clock is not synchronized) (settable at run time)
    frame_id: deck_link  # the deck frame: frame_id of the published states; an input whose non-empty frame_id differs is reported (log, /diagnostics WARN)
    record_path: ''  # where to record inputs and outputs: a path ending in .mcap is one MCAP file, any other a rosbag2 bag folder (empty: off)
    record_split_seconds: 0.0  # [s] start a new numbered file after this much recording time (0: never)
    record_split_megabytes: 0.0  # [MB] start a new numbered file after this size (0: never)
    rerun_mode: 'off'  # live Rerun views: off, save (to rerun_path), spawn (a viewer) or serve (gRPC, for a viewer that connects)
    rerun_path: rocking_monitor.rrd  # .rrd file for rerun_mode save
    rerun_draw_rate: 20.0  # [Hz] how often the block and phase trail are drawn
    forecast_enabled: true  # publish ~/forecast: the ensemble forecast of overturning and sliding (docs/model.md)
    forecast_window: 600.0  # [s] deck input the forecast's deck model is fitted to
    forecast_min_window: 120.0  # [s] no forecast from less input (flagged WINDOW_SHORT until forecast_window is full)
    forecast_horizon: 600.0  # [s] how far ahead the forecast looks
    forecast_members: 200  # [members] deck futures drawn per forecast
    forecast_period: 60.0  # [s] a forecast at the first accepted sample of each period of stamps
    forecast_dt: 0.25  # [s] coarsest bin width of the deck model (the input is averaged over bins; each forecast takes the coarsest width that holds the input's motion)
    forecast_dt_min: 0.05  # [s] finest bin width of the deck model (forecast_dt must be a whole multiple; forecast_dt if finer)
    forecast_max_order: 40  # highest order of the deck model tried (BIC picks)
    forecast_step_tau: 0.05  # the members' RK4 step (normalized; an object's own step if coarser)
    forecast_seed: 0  # seed of the members (with the forecast's own input)
    forecast_threads: 0  # [threads] threads of the forecast process (0: every core but one)
    forecast_alert_probability: 0.1  # P(overturn) or P(clearance) that raises a WARNING on ~/forecast_alerts
    forecast_critical_probability: 0.5  # P(overturn) that raises a CRITICAL on ~/forecast_alerts
    objects: [generator, container]  # names of the monitored objects; each has its own parameters under its name
    generator:  # the paper's slender block with sliding (B/H = 1/4)
      width: 1.0  # [m] block width B
      height: 4.0  # [m] block height H
      depth: 0.0  # [m] footprint depth D across the rocking axis (0: not given, a planar object: the deck motion across its axis is not modelled, it neither rocks nor slides that way)
      mu_s: 0.35  # static friction coefficient (0 <= mu_k <= mu_s, mu_k < 4/3; .inf: the base never slides, as Block and Case default)
      mu_k: 0.3  # kinetic friction coefficient (-1: same as mu_s)
      mu_s_impact: -1.0  # static friction at impact (-1: same as mu_s)
      mu_k_impact: -1.0  # kinetic friction at impact (-1: same as mu_k)
      restitution: auto  # 'auto' (Housner's impulse law) or a number in [0, 1] (theta_dot ratio at impact; 1.0 undamped)
      yaw: 0.0  # [rad] angle from the deck's x axis to the object's rocking axis
      x: 0.0  # [m] base centre's position along the deck's x axis (forward; deck frame, as imu_x)
      y: 0.0  # [m] base centre's position along the deck's y axis (to port)
      z: 0.0  # [m] base centre's height along the deck's z axis (up)
      clearance: 0.5  # [m] sliding distance to the nearest obstacle, in any direction (with a depth: the slide vector's length; .inf: none)
      warning_energy: 0.5  # energy ratio E/E_crit for WARNING (settable at run time)
      critical_energy: 0.9  # energy ratio E/E_crit for CRITICAL (settable at run time)
      warning_theta_norm: 0.5  # |theta/psi| for WARNING (settable at run time)
      critical_theta_norm: 0.9  # |theta/psi| for CRITICAL (settable at run time)
      rocking_impact: auto  # pure-rocking impact law
      friction_impact: incremental  # impact law with friction
      overturning: psi  # overturning criterion
      step_tau: 0.004  # RK4 step in normalized time tau = p t
    container:  # a stockier object, turned 0.5 rad on the deck, with its footprint's depth (it rocks and slides across its axis too)
      width: 1.5  # [m] block width B
      height: 2.0  # [m] block height H
      depth: 2.4  # [m] footprint depth D across the rocking axis (0: not given, a planar object: the deck motion across its axis is not modelled, it neither rocks nor slides that way)
      mu_s: 0.5  # static friction coefficient (0 <= mu_k <= mu_s, mu_k < 4/3; .inf: the base never slides, as Block and Case default)
      mu_k: 0.4  # kinetic friction coefficient (-1: same as mu_s)
      mu_s_impact: -1.0  # static friction at impact (-1: same as mu_s)
      mu_k_impact: -1.0  # kinetic friction at impact (-1: same as mu_k)
      restitution: auto  # 'auto' (Housner's impulse law) or a number in [0, 1] (theta_dot ratio at impact; 1.0 undamped)
      yaw: 0.5  # [rad] angle from the deck's x axis to the object's rocking axis
      x: 0.0  # [m] base centre's position along the deck's x axis (forward; deck frame, as imu_x)
      y: 0.0  # [m] base centre's position along the deck's y axis (to port)
      z: 0.0  # [m] base centre's height along the deck's z axis (up)
      clearance: 1.0  # [m] sliding distance to the nearest obstacle, in any direction (with a depth: the slide vector's length; .inf: none)
      warning_energy: 0.5  # energy ratio E/E_crit for WARNING (settable at run time)
      critical_energy: 0.9  # energy ratio E/E_crit for CRITICAL (settable at run time)
      warning_theta_norm: 0.5  # |theta/psi| for WARNING (settable at run time)
      critical_theta_norm: 0.9  # |theta/psi| for CRITICAL (settable at run time)
      rocking_impact: auto  # pure-rocking impact law
      friction_impact: incremental  # impact law with friction
      overturning: psi  # overturning criterion
      step_tau: 0.004  # RK4 step in normalized time tau = p t
