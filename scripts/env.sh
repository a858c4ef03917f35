# shellcheck shell=bash
# Source this file to enter the workspace environment made by scripts/setup.sh:
#   . scripts/env.sh
# It activates the project venv (or the system ROS 2 distro and its venv), sources the colcon
# install space when it exists, and sets the defaults the workspace runs with. It installs
# nothing.
_apprentice_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -n "${ROS_DISTRO:-}" ] && [ -f "/opt/ros/${ROS_DISTRO}/setup.bash" ]; then
  _apprentice_venv="${APPRENTICE_VENV:-${_apprentice_root}/.venv-${ROS_DISTRO}}"
  # shellcheck disable=SC1090
  . "/opt/ros/${ROS_DISTRO}/setup.bash"
else
  _apprentice_venv="${APPRENTICE_VENV:-${_apprentice_root}/.venv}"
  # the venv prefix, where the ROS 2 wheels live, is the workspace's underlay: its
  # local_setup.sh (written by the set-up) puts it on AMENT_PREFIX_PATH and CMAKE_PREFIX_PATH
  # once, as /opt/ros/<distro>/setup.bash does for a distro
  if [ -f "${_apprentice_venv}/local_setup.sh" ]; then
    # shellcheck disable=SC1091
    . "${_apprentice_venv}/local_setup.sh"
  else
    export AMENT_PREFIX_PATH="${_apprentice_venv}${AMENT_PREFIX_PATH:+:${AMENT_PREFIX_PATH}}"
    export CMAKE_PREFIX_PATH="${_apprentice_venv}${CMAKE_PREFIX_PATH:+:${CMAKE_PREFIX_PATH}}"
  fi
  export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
fi
if [ -f "${_apprentice_venv}/bin/activate" ]; then
  # shellcheck disable=SC1091
  . "${_apprentice_venv}/bin/activate"
fi
if [ -f "${_apprentice_root}/install/setup.bash" ]; then
  # shellcheck disable=SC1091
  . "${_apprentice_root}/install/setup.bash"
fi
# Discovery stays on this host unless the user says otherwise (see README, multi-host use).
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# Quicker DDS discovery, so that a restarted node rejoins within a second or two (see the file).
# Fast DDS 2 (Jazzy) reads FASTRTPS_DEFAULT_PROFILES_FILE, Fast DDS 3 (Kilted) the FASTDDS_ one.
_apprentice_profile="${_apprentice_root}/src/eye_arm_nodes/config/fastdds_discovery.xml"
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-${_apprentice_profile}}"
export FASTDDS_DEFAULT_PROFILES_FILE="${FASTDDS_DEFAULT_PROFILES_FILE:-${_apprentice_profile}}"
# MuJoCo renders offscreen on the CPU through Mesa's EGL.
export MUJOCO_GL="${MUJOCO_GL:-egl}"
export PYOPENGL_PLATFORM="${PYOPENGL_PLATFORM:-${MUJOCO_GL}}"
export MPLBACKEND="${MPLBACKEND:-Agg}"
export APPRENTICE_ROOT="${_apprentice_root}"
unset _apprentice_root _apprentice_venv _apprentice_profile
