"""Packaging a ROS user expects: package.xml declares the ROS packages the code imports,
setup.py the Python ones, and the launch file names the package's own executable and file."""

import ast
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / 'rocking_monitor'
# import name -> distribution on PyPI, for the third-party imports
DISTRIBUTIONS = {'numpy': 'numpy', 'numba': 'numba', 'yaml': 'PyYAML', 'mcap': 'mcap',
                 'mcap_ros2': 'mcap-ros2-support', 'zstandard': 'zstandard', 'lz4': 'lz4',
                 'scipy': 'scipy', 'matplotlib': 'matplotlib', 'dask': 'dask',
                 'distributed': 'distributed', 'rerun': 'rerun-sdk'}
ROS = ('rclpy', 'rcl_interfaces', 'rosgraph_msgs', 'builtin_interfaces', 'std_msgs',
       'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs', 'visualization_msgs',
       'rocking_monitor_msgs')


def _top_imports(paths):
    names = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(a.name.split('.')[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module.split('.')[0])
    return names - set(sys.stdlib_module_names) - {'rocking_monitor', '__future__'}


def _setup_call():
    tree = ast.parse((ROOT / 'setup.py').read_text())
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, 'id', '') == 'setup')
    return {k.arg: k.value for k in call.keywords}


def test_every_import_is_declared():
    imports = _top_imports(PKG.rglob('*.py'))
    assert imports <= set(DISTRIBUTIONS) | set(ROS), imports - set(DISTRIBUTIONS) - set(ROS)
    xml = (ROOT / 'package.xml').read_text()
    declared = set(re.findall(r'<exec_depend>([^<]+)</exec_depend>', xml))
    assert {m for m in imports if m in ROS} <= declared
    kw = _setup_call()
    required = {ast.literal_eval(e) for e in kw['install_requires'].elts}
    extras = ast.literal_eval(kw['extras_require'])
    everything = required | set(extras['all'])
    assert {DISTRIBUTIONS[m] for m in imports if m in DISTRIBUTIONS} <= everything


# import name -> the rosdep key package.xml declares it under
ROSDEP = {'numpy': 'python3-numpy', 'numba': 'python3-numba', 'yaml': 'python3-yaml',
          'mcap': 'python3-mcap-pip', 'zstandard': 'python3-zstandard', 'lz4': 'python3-lz4',
          'scipy': 'python3-scipy', 'matplotlib': 'python3-matplotlib'}
OPTIONAL = {'dask', 'distributed', 'rerun'}  # extras a monitor-only install can skip


def test_package_xml_declares_every_python_import_and_setup_requires_only_imports():
    """What the code imports at run time is in package.xml (for rosdep), and every
    install_requires entry is imported by the package (mcap was missing from package.xml,
    and mcap-ros2-support, which only the tests import, was required)."""
    imports = _top_imports(PKG.rglob('*.py'))
    xml = (ROOT / 'package.xml').read_text()
    declared = set(re.findall(r'<exec_depend>([^<]+)</exec_depend>', xml))
    third_party = {m for m in imports if m in DISTRIBUTIONS} - OPTIONAL
    assert {ROSDEP[m] for m in third_party} <= declared, third_party
    required = {ast.literal_eval(e) for e in _setup_call()['install_requires'].elts}
    imported = {DISTRIBUTIONS[m] for m in imports if m in DISTRIBUTIONS}
    assert required <= imported, required - imported
    test_imports = _top_imports((ROOT / 'tests').rglob('*.py'))
    assert 'mcap_ros2' not in imports and 'mcap_ros2' in test_imports
    extras = ast.literal_eval(_setup_call()['extras_require'])
    assert 'mcap-ros2-support' in extras['test']


def test_the_launch_file_names_this_package_and_is_installed():
    launch = ROOT / 'launch' / 'rocking_monitor.launch.py'
    consts = {t.id: n.value.value for n in ast.parse(launch.read_text()).body
              if isinstance(n, ast.Assign) and isinstance(n.value, ast.Constant)
              for t in n.targets}
    kw = _setup_call()
    scripts = ast.literal_eval(kw['entry_points'])['console_scripts']
    assert consts['PACKAGE'] == 'rocking_monitor'
    assert any(s.split('=')[0].strip() == consts['EXECUTABLE'] for s in scripts)
    assert (ROOT / 'config' / consts['PARAMS_FILE']).is_file()
    assert "glob('launch/*.launch.py')" in (ROOT / 'setup.py').read_text()
    xml = (ROOT / 'package.xml').read_text()
    assert '<exec_depend>launch_ros</exec_depend>' in xml
