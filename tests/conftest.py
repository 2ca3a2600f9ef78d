"""Test-wide settings: a shared numba cache and a ROS domain of this run's own."""

import os
import pathlib

_ROOT = pathlib.Path(__file__).resolve().parents[1]
os.environ.setdefault('NUMBA_CACHE_DIR', str(_ROOT / '.numba_cache'))
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
