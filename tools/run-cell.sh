#!/usr/bin/env bash
# The main job: the whole cell on the default simulated cell
# (firmware_config/sim-cell.toml). binlightd starts on it: the simulator
# drops a random 20-part pile into the simulated bin (seed 7), the simulated
# projector and camera take each scan with the cell's measuring pattern set.
# binlight-robot-sim, a robot speaking the robot protocol over TCP, then
# scans, takes each pick and reports it done, the simulated world removing
# the picked part and letting the pile settle, until the cell answers EMPTY
# or no pick is left. Every pick is printed with its cycle time; at the end
# the median cycle, the simulator's verdict on every pick against its truth,
# and the robot link's request latency. With --calibrate the robot first
# calibrates the camera with the ball on its tool (docs/calibration.md).
#
#   tools/run-cell.sh [--port N] [--calibrate] [--set section.key=value ...]
#   e.g. tools/run-cell.sh --set sim.seed=12 --set 'sim.set=["pile.count=25"]'
#        tools/run-cell.sh --calibrate --set 'sim.camera_pose_error=[6, -4, 3, 0.8, -0.6, 0.5]'
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/install-deps.sh"
"$root/tools/build.sh" "$root/build" -- binlightd binlight-robot-sim

port=50200
sets=()
robot=()
while [ $# -gt 0 ]; do
  case "$1" in
    --port) port="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --calibrate) robot+=(--calibrate); shift ;;
    *) echo "run-cell: unknown option $1 (expected --port N, --calibrate or --set section.key=value)" >&2; exit 2 ;;
  esac
done

mkdir -p "$root/runs"
log="$root/runs/binlightd.log"
# Each run starts from the configured camera pose, not from the hand-eye
# calibration a --calibrate run before it stored.
rm -f "$root/runs/run/hand-eye.toml"
"$root/build/src/binlightd" --config "$root/firmware_config/sim-cell.toml" --set "link.0.port=$port" \
  --set diagnostics.run_dir="$root/runs/run" ${sets[@]+"${sets[@]}"} 2> "$log" &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true' EXIT

status=0
"$root/build/tools/binlight-robot-sim" --port "$port" ${robot[@]+"${robot[@]}"} || status=$?
kill -TERM "$daemon"
wait "$daemon" || true
trap - EXIT
echo "--- binlightd ($log):"
grep -E "^binlightd: (scan|link|CAL)|requests, latency|^sim:" "$log" || true
exit "$status"
