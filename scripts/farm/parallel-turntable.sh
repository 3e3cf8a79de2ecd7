#!/usr/bin/env bash
# Example: a 1200-frame turntable in 16 slices with GNU parallel, on this machine
# (JOBS at a time) or, with NODES naming a GNU parallel --sshloginfile, on several machines
# that share the repository's folder (same path everywhere) and the output folder.
#
#   FRAMES=24 SIZE=320x180 scripts/farm/parallel-turntable.sh   # here, 2 slices at a time
#   NODES=nodes.txt JOBS=4 scripts/farm/parallel-turntable.sh
#
# Run it again after a failure: finished frames are skipped (and --joblog/--resume-failed
# can rerun only the slices that failed).
set -euo pipefail
cd "$(dirname "$0")/../.."

FRAMES=${FRAMES:-1200} COUNT=${COUNT:-16} JOBS=${JOBS:-2} SIZE=${SIZE:-1920x1080}
OUT=${OUT:-$PWD/frames}
remote=()
[ -n "${NODES:-}" ] && remote=(--sshloginfile "$NODES" --workdir "$PWD")
seq 0 $((COUNT - 1)) | parallel -j "$JOBS" "${remote[@]}" --halt soon,fail=1 \
  scripts/farm/render-slice.sh {} "$COUNT" "$FRAMES" "$OUT" --threads 1 --size "$SIZE" \
  scenes/glass.toml
