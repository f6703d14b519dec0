#!/usr/bin/env bash
# Source ROS 2 Jazzy and the workspace's install tree, then run the command (default: the demo).
#
# Every path comes from the image's ENV (docker/Dockerfile): ROS_SETUP (the ROS underlay),
# WS (the colcon workspace) and DEMO_OUT (where the demo writes). Sourcing WS/install/setup.bash
# puts each package's lib/<pkg>/ on PATH (the packages' colcon.pkg hooks), so the product's
# commands run by name (youbot-launch) as well as by `ros2 run youbot_bringup youbot-launch`.
# tests/deploy/test_docker_image.py runs this script against an emulated image.
set -eo pipefail
: "${ROS_SETUP:?is set by docker/Dockerfile (ENV)}" "${WS:?is set by docker/Dockerfile (ENV)}"
# setup.bash reads unset variables, so -u only after sourcing.
# shellcheck disable=SC1090
source "${ROS_SETUP}"
# shellcheck disable=SC1091
source "${WS}/install/setup.bash"
set -u
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

# Print a command (as `set -x` would), then run it.
run() {
    printf '+ %s\n' "$*" >&2
    "$@"
}

if [[ "${1:-demo}" == "demo" ]]; then
    # The demo: launch the graph and record it, then analyse the bag, all into the /out volume.
    # Arguments after `demo` go to youbot-launch.
    shift $(($# > 0 ? 1 : 0))
    out="${DEMO_OUT:?is set by docker/Dockerfile (ENV)}"
    for exe in youbot-launch youbot-analyze; do
        command -v "${exe}" >/dev/null \
            || { echo "entrypoint: ${exe} is not on PATH after sourcing ${WS}/install/setup.bash" >&2; exit 127; }
    done
    network=()
    [[ "${ROS_AUTOMATIC_DISCOVERY_RANGE}" != "LOCALHOST" ]] && network=(--network)
    status=0
    run youbot-launch --out "${out}" "${network[@]}" "$@" || status=$?
    # Analyse whatever was recorded, a failed task too; with no bag the launcher has said why.
    [[ -d "${out}/bag" ]] || exit "${status}"
    run youbot-analyze "${out}/bag" --out "${out}/analysis" || exit $((status ? status : $?))
    exit "${status}"
fi
exec "$@"
