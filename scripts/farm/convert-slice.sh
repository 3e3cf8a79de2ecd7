#!/usr/bin/env bash
# Converts slice INDEX of COUNT of a batch: LIST holds one input path per line; line n
# (from 0) belongs to slice n mod COUNT and becomes OUTDIR/<input's name without
# extension>.EXT. An output already there is skipped: speculum writes each file to a
# temporary and renames it into place only when complete, so a file at the final name is
# whole. A batch that died is resumed by running the same slices again.
#
#   scripts/farm/convert-slice.sh INDEX COUNT LIST OUTDIR EXT [SPECULUM CONVERT ARGS...]
#   scripts/farm/convert-slice.sh 0 8 maps.txt /shared/cubes exr --to hcross --size 512
#
# File outputs only (not `--to faces` folders, six files that are renamed one by one).
# SPECULUM names the binary (default: speculum on PATH).
set -euo pipefail

if [ $# -lt 5 ]; then
  echo "usage: $0 INDEX COUNT LIST OUTDIR EXT [speculum convert arguments...]" >&2
  exit 2
fi
index=$1 count=$2 list=$3 outdir=$4 ext=$5
shift 5
for v in "$index" "$count"; do
  case $v in '' | *[!0-9]*) echo "$0: INDEX and COUNT must be whole numbers, got '$v'" >&2; exit 2 ;; esac
done
if [ "$count" -lt 1 ] || [ "$index" -ge "$count" ]; then
  echo "$0: INDEX must be below COUNT (got $index of $count)" >&2
  exit 2
fi
mkdir -p "$outdir"
n=-1 done=0 skipped=0
while IFS= read -r input || [ -n "$input" ]; do
  [ -n "$input" ] || continue
  n=$((n + 1))
  [ $((n % count)) -eq "$index" ] || continue
  name=$(basename "$input")
  out="$outdir/${name%.*}.$ext"
  if [ -f "$out" ]; then
    skipped=$((skipped + 1))
    continue
  fi
  "${SPECULUM:-speculum}" convert "$input" "$out" --quiet "$@"
  done=$((done + 1))
done <"$list"
echo "slice $index of $count: converted $done, skipped $skipped already in $outdir"
