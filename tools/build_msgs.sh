#!/usr/bin/env bash
# Build rocking_monitor_msgs from msg/ with the real rosidl pipeline into the virtual
# environment given as $1 (default .venv). Idempotent: rebuilds only when msg/ changed.
set -euo pipefail
venv=$(cd "${1:-.venv}" && pwd)
root=$(cd "$(dirname "$0")/.." && pwd)
py="$venv/bin/python"
stamp="$venv/share/rocking_monitor_msgs/.built-from"
digest=$(cat "$root"/msg/*.msg | sha1sum | cut -c1-16)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$digest" ] && \
   "$py" -c 'import rocking_monitor_msgs.msg' 2>/dev/null; then
  echo "rocking_monitor_msgs is up to date"
  exit 0
fi
# The ROS wheels' exported CMake targets name include folders of the machine that built them;
# point them at this interpreter's headers and numpy's.
py_inc=$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
np_inc=$("$py" -c 'import numpy; print(numpy.get_include())')
tag=$("$py" -c 'import sys; print(f"cp{sys.version_info[0]}{sys.version_info[1]}")')
ver=$("$py" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
grep -rlF "/opt/python/$tag-$tag" "$venv/share" 2>/dev/null | while read -r f; do
  sed -i -e "s#/opt/python/$tag-$tag/lib/python$ver/site-packages/numpy/_core/include#$np_inc#g" \
         -e "s#/opt/python/$tag-$tag/include/python$ver#$py_inc#g" "$f"
done
build="$root/build/msgs"
src=$(PYTHONPATH="$root" "$py" -m rocking_monitor.io.msgs_pkg "$build/src")
export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv"
cmake -S "$src" -B "$build/build" -DCMAKE_PREFIX_PATH="$venv" -DCMAKE_INSTALL_PREFIX="$venv" \
  -DPython3_EXECUTABLE="$py" -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release >"$build/cmake.log" 2>&1 \
  || { tail -40 "$build/cmake.log"; exit 1; }
cmake --build "$build/build" -j 2 >"$build/build.log" 2>&1 || { tail -40 "$build/build.log"; exit 1; }
cmake --install "$build/build" >"$build/install.log" 2>&1 || { tail -40 "$build/install.log"; exit 1; }
"$py" -c 'import rocking_monitor_msgs.msg as m; m.RockingState(); m.RiskAlert()'
mkdir -p "$(dirname "$stamp")" && echo "$digest" >"$stamp"
echo "built rocking_monitor_msgs into $venv"
