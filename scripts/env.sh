# Source this file (bash) to enter the project's ROS environment: the venv, the workspace
# overlay, localhost-only DDS and a log folder. `make setup` must have run.
_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
_nounset=$(set -o | awk '$1 == "nounset" {print $2}')
set +u  # colcon's setup scripts read unset variables
# shellcheck disable=SC1091
source "$_root/ros_ws/install/local_setup.bash"
[ "$_nounset" = on ] && set -u
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$_root/log/ros}"
export PUPPET_ROOT="$_root"
# the project's Fast DDS profiles: faster discovery announcements and heartbeats
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$_root/ros_ws/src/puppet_graph/config/fastdds_profiles.xml}"
# offscreen MuJoCo rendering on the CPU (the report's filmstrip)
export MUJOCO_GL="${MUJOCO_GL:-osmesa}" PYOPENGL_PLATFORM="${PYOPENGL_PLATFORM:-osmesa}"
mkdir -p "$ROS_LOG_DIR"
unset _root _nounset
