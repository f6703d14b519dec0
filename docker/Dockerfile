# The youBot pick-and-place graph on a real ROS 2 Jazzy installation.
# Build from the repository root:  docker build -f docker/Dockerfile -t youbot-capstone .
# Run the demo:                    docker run --rm -v "$PWD/out:/out" youbot-capstone
# (docker/README.md has the rest: ros2 run, ros2 launch, ros2 bag info, Foxglove.)
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]

ENV ROS_DISTRO=jazzy \
    WS=/ws \
    # DDS discovery stays inside the container unless the user opts into a network (README).
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    # Logs and the ROS home must be writable when run as --user "$(id -u):$(id -g)".
    ROS_HOME=/tmp/ros \
    MPLCONFIGDIR=/tmp/matplotlib \
    MPLBACKEND=Agg \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    # Ubuntu 24.04 marks the system Python as externally managed; rosbags and mcap have no
    # apt packages, so pip puts them next to the apt-installed ROS Python packages.
    PIP_BREAK_SYSTEM_PACKAGES=1
# The entrypoint's paths (docker/entrypoint.sh): the ROS underlay it sources and where the demo
# writes (`-e DEMO_OUT=/out/other` for another run).
ENV ROS_SETUP=/opt/ros/${ROS_DISTRO}/setup.bash \
    DEMO_OUT=/out/run

WORKDIR ${WS}

# System dependencies first, from the package.xml files only, so editing code keeps this layer cached.
# Why DL3008 (pin apt versions) is ignored: the ROS and Ubuntu archives drop superseded versions,
# so a pinned python3-pip would break the build within weeks, and rosdep installs the apt
# packages it resolves unpinned anyway. Versions are those of the Jazzy/Ubuntu 24.04 archives
# at build time; the Python packages without apt packages are pinned (requirements.txt).
# hadolint ignore=DL3008
RUN --mount=type=bind,source=ros2_ws/src,target=/tmp/src \
    apt-get update \
    && apt-get install -y --no-install-recommends python3-pip \
    && rosdep update --rosdistro "${ROS_DISTRO}" \
    && rosdep install --from-paths /tmp/src --ignore-src --rosdistro "${ROS_DISTRO}" -y \
    && rm -rf /var/lib/apt/lists/*

# The pip-only dependencies (imported, no rosdep key: tests/deploy/test_package_xml.py keeps this list
# equal to the imports), at the versions pinned in requirements.txt (the single place they are pinned).
COPY requirements.txt /tmp/requirements.txt
RUN grep -E '^(rosbags|mcap|numba|llvmlite|mujoco|mujoco-core|mujoco-studio|glfw|PyOpenGL|foxglove-sdk)==' /tmp/requirements.txt > /tmp/pip-only.txt \
    && python3 -m pip install --no-cache-dir -r /tmp/pip-only.txt \
    && rm /tmp/requirements.txt /tmp/pip-only.txt

COPY ros2_ws/src ${WS}/src
# The compiled servo kernel (numba) is compiled here, once, into the install tree's cache, so a
# container's nodes load it at start instead of each compiling it for a minute or two.
RUN . "${ROS_SETUP}" \
    && colcon build --base-paths src --event-handlers console_direct- \
    && rm -rf build log \
    && . install/setup.sh \
    && python3 -m youbot_core.warm

COPY --chmod=755 docker/entrypoint.sh /entrypoint.sh
VOLUME ["/out"]
ENTRYPOINT ["/entrypoint.sh"]
CMD ["demo"]
