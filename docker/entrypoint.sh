#!/usr/bin/env bash
# Source ROS 2 Jazzy and the workspace's install tree, then run the command (default: the demo).
set -eo pipefail
# setup.bash reads unset variables, so -u only after sourcing.
# shellcheck disable=SC1090,SC1091
source "/opt/ros/${ROS_DISTRO:-jazzy}/setup.bash"
# shellcheck disable=SC1091
source "${WS:-/ws}/install/setup.bash"
set -u
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

if [[ "${1:-demo}" == "demo" ]]; then
    # The demo: launch the graph and record it, then analyse the bag, all into the /out volume.
    run="${DEMO_OUT:-/out/run}"
    network=()
    [[ "${ROS_AUTOMATIC_DISCOVERY_RANGE}" != "LOCALHOST" ]] && network=(--network)
    youbot-launch --out "${run}" "${network[@]}" "${@:2}" || status=$?
    youbot-analyze "${run}/bag" --out "${run}/analysis"
    exit "${status:-0}"
fi
exec "$@"
