# Stand-in for /opt/ros/jazzy/local_setup.bash of ros:jazzy-ros-base (tests/deploy/emulated_image.py).
# This directory is an ament prefix, as /opt/ros/jazzy is: its share/ is the share/ of the ROS 2 pip
# wheels (their ament index); their Python modules are in the emulated image's Python, where
# apt puts them in the real image. bin/ has a stand-in for the ros2 CLI.
_jazzy="$(builtin cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ROS_VERSION=2 ROS_PYTHON_VERSION=3 ROS_DISTRO=jazzy
case ":${AMENT_PREFIX_PATH:-}:" in
    *":${_jazzy}:"*) ;;
    *) export AMENT_PREFIX_PATH="${_jazzy}${AMENT_PREFIX_PATH:+:${AMENT_PREFIX_PATH}}" ;;
esac
case ":${PATH}:" in
    *":${_jazzy}/bin:"*) ;;
    *) export PATH="${_jazzy}/bin:${PATH}" ;;
esac
unset _jazzy
