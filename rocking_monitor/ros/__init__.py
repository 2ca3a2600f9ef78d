"""ROS 2 layer: the monitor node, its messages and diagnostics (imports rclpy)."""
