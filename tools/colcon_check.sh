#!/usr/bin/env bash
# Build this repository and the generated rocking_monitor_msgs as ordinary packages in a colcon
# workspace at $1, against the ROS 2 wheels in the virtual environment $2 (default .venv).
set -euo pipefail
ws=$1
venv=$(cd "${2:-.venv}" && pwd)
root=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$ws" && mkdir -p "$ws/src"
mkdir -p "$ws/src/rocking_monitor"
(cd "$root" && git ls-files | tar -cf - -T -) | tar -xf - -C "$ws/src/rocking_monitor"
"$venv/bin/python" -m rocking_monitor.io.msgs_pkg "$ws/src" >/dev/null
export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv" PATH="$venv/bin:$PATH"
cd "$ws"
colcon build --cmake-args "-DPython3_EXECUTABLE=$venv/bin/python" -DBUILD_TESTING=OFF \
  >"$ws/colcon.log" 2>&1 || { tail -40 "$ws/colcon.log"; exit 1; }
echo "built: $(ls "$ws/install" | tr '\n' ' ')"
