"""Files: message definitions, the interface package for colcon and the rosidl build, MCAP."""
