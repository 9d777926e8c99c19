#!/usr/bin/env bash
# The main job: as much of the cell as exists, on the simulated cell. Today:
# the simulator drops a random 20-part bin (seed 7 unless given), records a
# capture of it through the simulated projector and camera with the cell's
# measuring pattern set (10-bit Gray code under a 4-step phase shift) and
# prints every part; `binlight decode` turns the capture into projector
# coordinates, depth and a point cloud; `binlight process` finds the parts
# in it and prints the ordered picks with their timings, and draws them on
# the white frame (runs/sim-capture/picks.png). It becomes the whole cell
# (binlightd driven by a simulated robot) when the daemon lands.
#
#   tools/run-cell.sh [--seed N] [--out DIR] [any binlight-sim option]
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/install-deps.sh"
"$root/tools/build.sh" "$root/build" -- binlight-sim binlight

args=("$@")
case " ${args[*]-} " in *" --seed "*) ;; *) args+=(--seed 7) ;; esac
capture="$root/runs/sim-capture"
for ((i = 0; i < ${#args[@]}; ++i)); do
  if [ "${args[$i]}" = "--out" ] && [ $((i + 1)) -lt ${#args[@]} ]; then
    capture="${args[$((i + 1))]}"
  fi
done
case " ${args[*]} " in *" --out "*) ;; *) args+=(--out "$capture") ;; esac
# The measuring set first, so a --set on the command line still wins.
precise=(--set patterns.codec=gray+phase --set patterns.gray_bits=10 --set patterns.phase_period_px=6)

"$root/build/tools/binlight-sim" "${precise[@]}" "${args[@]}"
"$root/build/src/binlight" decode "$capture" --out "$capture/decoded"
"$root/build/src/binlight" process "$capture" --png "$capture/picks.png"
