"""rocking_monitor: an ament_python package that also installs with pip."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'rocking_monitor'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, f'{PACKAGE}.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/msg', glob('msg/*.msg')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
    ],
    # what the code imports (ROS packages come from package.xml); the offline analysis
    # (scipy, matplotlib, dask) and the Rerun views are extras a monitor-only install can skip
    install_requires=['numpy', 'numba', 'PyYAML', 'mcap', 'zstandard', 'lz4'],
    extras_require={
        'analysis': ['scipy', 'matplotlib', 'dask', 'distributed'],
        'viz': ['rerun-sdk'],
        'all': ['scipy', 'matplotlib', 'dask', 'distributed', 'rerun-sdk'],
        # the tests read recordings back with readers nobody here wrote
        'test': ['pytest', 'pytest-timeout', 'mcap-ros2-support', 'rosbags'],
    },
    python_requires='>=3.10',
    zip_safe=False,
    maintainer='rocking_monitor maintainers',
    maintainer_email='rocking-monitor@example.com',
    description='Rock/slide/overturning monitor for free-standing objects on a moving deck',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'rocking-monitor = rocking_monitor.cli.main:main',
            'rocking_monitor_node = rocking_monitor.ros.node:main',
        ],
    },
)
