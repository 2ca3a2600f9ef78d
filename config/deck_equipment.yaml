# Equipment on the deck, for rocking_monitor (ROS 2 parameters file).
# Floats need a decimal point. Units: m, rad, s; friction and thresholds dimensionless.
rocking_monitor:
  ros__parameters:
    input_type: imu            # imu (sensor_msgs/Imu) | accel (geometry_msgs/AccelStamped)
    input_topic: imu/data
    gravity_included: true     # raw accelerometer specific force (+9.81 on z at rest)
    deck_rotation: 'off'       # off | gyro (Imu angular_velocity) | angular_accel: Euler moment
    rotation_filter: 0.05      # [s] low-pass on the deck's angular acceleration
    input_queue_depth: 50
    max_gap: 0.5               # [s] longer gaps restart the objects from rest
    max_accel: 49.03325        # [m/s^2] implausible beyond this (gravity removed)
    publish_every: 1
    alert_period: 1.0          # [s]
    diagnostics_period: 1.0    # [s]
    frame_id: deck_link
    record_path: ''
    objects: [generator, container]
    generator:                 # the paper's slender block with sliding (B/H = 1/4)
      width: 1.0
      height: 4.0
      mu_s: 0.35
      mu_k: 0.3
      yaw: 0.0
      clearance: 0.5
    container:                 # a stockier object, turned 0.5 rad on the deck
      width: 1.5
      height: 2.0
      mu_s: 0.5
      mu_k: 0.4
      yaw: 0.5
      clearance: 1.0
