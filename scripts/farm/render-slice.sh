#!/usr/bin/env bash
# Renders slice INDEX of COUNT of a FRAMES-frame turntable into the folder OUT (shared by all
# machines), skipping frames already there. Every scheduler example in docs/farm.md runs this,
# passing its own task index; slice i is frames [i*FRAMES/COUNT, (i+1)*FRAMES/COUNT), so the
# COUNT slices cover every frame exactly once, in sizes that differ by at most one.
#
#   scripts/farm/render-slice.sh INDEX COUNT FRAMES OUT [SPECULUM RENDER ARGS...]
#   scripts/farm/render-slice.sh 3 16 1200 /shared/frames scenes/glass.toml --size 1920x1080
#
# SPECULUM names the binary (default: speculum on PATH).
set -euo pipefail

if [ $# -lt 4 ]; then
  echo "usage: $0 INDEX COUNT FRAMES OUT [speculum render arguments...]" >&2
  exit 2
fi
index=$1 count=$2 frames=$3 out=$4
shift 4
for v in "$index" "$count" "$frames"; do
  case $v in '' | *[!0-9]*) echo "$0: INDEX, COUNT and FRAMES must be whole numbers, got '$v'" >&2; exit 2 ;; esac
done
if [ "$count" -lt 1 ] || [ "$index" -ge "$count" ]; then
  echo "$0: INDEX must be below COUNT (got $index of $count)" >&2
  exit 2
fi
start=$((index * frames / count))
end=$(((index + 1) * frames / count))
if [ "$start" -ge "$end" ]; then
  echo "slice $index of $count: no frames (more slices than the $frames frames)"
  exit 0
fi
exec "${SPECULUM:-speculum}" render "$@" --turntable "$frames" --frames "$start..$end" \
  --skip-existing -o "$out"
