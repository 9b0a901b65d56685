# Source me: the environment of the built workspace (venv + ROS 2 wheels + install/).
# `. tools/env.sh` after tools/setup.sh; --no-install skips sourcing install/.
_top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export VIRTUAL_ENV="$_top/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
case ":${AMENT_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}";; esac
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export PYTHONDONTWRITEBYTECODE=1
mkdir -p "$_top/log"
if [ "${1:-}" != "--no-install" ] && [ -f "$_top/install/local_setup.bash" ]; then
  # colcon's local_setup uses unbound variables
  set +u
  # shellcheck disable=SC1091
  . "$_top/install/local_setup.bash"
fi
unset _top
