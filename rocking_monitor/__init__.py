"""rocking_monitor: rock/slide monitoring of free-standing objects on a moving deck.

Importing this package never imports rclpy, mcap or rerun; the ROS node, the recording tools
and the viewers live in sub-packages that are imported on demand.
"""

__version__ = '0.1.0'
