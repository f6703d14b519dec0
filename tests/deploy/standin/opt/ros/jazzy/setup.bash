# Stand-in for /opt/ros/jazzy/setup.bash of ros:jazzy-ros-base (tests/deploy/emulated_image.py).
# shellcheck disable=SC1091
source "$(builtin cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/local_setup.bash"
