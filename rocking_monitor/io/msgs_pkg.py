"""The ``rocking_monitor_msgs`` interface package, generated from the repository's ``msg/``.

``msg/`` is the single source of the message definitions. :func:`write_package` writes an
ordinary ament_cmake interface package from it (for colcon workspaces:
``rocking-monitor make-msgs-pkg <ws>/src``); ``make setup`` builds the same package with the
real rosidl pipeline into the virtual environment.
"""

from __future__ import annotations

import pathlib
import sys

PACKAGE = 'rocking_monitor_msgs'
DEPENDENCIES = ('std_msgs', 'builtin_interfaces')

PACKAGE_XML = """<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd"
  schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rocking_monitor_msgs</name>
  <version>{version}</version>
  <description>Messages of rocking_monitor: predicted rock/slide state and risk alerts of
    free-standing objects on a moving deck. Generated from rocking_monitor's msg/.</description>
  <maintainer email="rocking-monitor@example.com">rocking_monitor maintainers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <depend>builtin_interfaces</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
"""

CMAKELISTS = """cmake_minimum_required(VERSION 3.16)
project(rocking_monitor_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${{PROJECT_NAME}}
{files}
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
"""


def msg_dir() -> pathlib.Path:
    """Folder holding the ``.msg`` files: the source tree's ``msg/`` or the installed copy."""
    here = pathlib.Path(__file__).resolve()
    candidates = [here.parents[2] / 'msg',
                  pathlib.Path(sys.prefix) / 'share' / 'rocking_monitor' / 'msg']
    for folder in candidates:
        if folder.is_dir() and any(folder.glob('*.msg')):
            return folder
    raise FileNotFoundError('no msg/ folder found (looked in ' +
                            ', '.join(str(p) for p in candidates) + ')')


def message_texts() -> dict[str, str]:
    """``{'RockingState': text, ...}`` of every message definition."""
    return {p.stem: p.read_text() for p in sorted(msg_dir().glob('*.msg'))}


def write_package(dest: pathlib.Path | str, version: str = '0.1.0') -> pathlib.Path:
    """Write ``dest/rocking_monitor_msgs`` (package.xml, CMakeLists.txt, msg/); returns it."""
    root = pathlib.Path(dest) / PACKAGE
    (root / 'msg').mkdir(parents=True, exist_ok=True)
    texts = message_texts()
    for name, text in texts.items():
        target = root / 'msg' / f'{name}.msg'
        if not target.exists() or target.read_text() != text:
            target.write_text(text)
    files = '\n'.join(f'  "msg/{name}.msg"' for name in texts)
    for name, text in (('package.xml', PACKAGE_XML.format(version=version)),
                       ('CMakeLists.txt', CMAKELISTS.format(files=files))):
        target = root / name
        if not target.exists() or target.read_text() != text:
            target.write_text(text)
    return root


if __name__ == '__main__':
    print(write_package(sys.argv[1] if len(sys.argv) > 1 else '.'))
