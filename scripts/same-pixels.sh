#!/usr/bin/env bash
# Renders every scene under scenes/ (and the built-in default) with every pass written out,
# traces each at a small size, bakes one dynamic cube map and converts the real maps into
# every layout, then writes one SHA-256 line per output file. A refactor that must change
# no pixel runs it before and after and compares the two lists:
#
#   scripts/same-pixels.sh record before.sha256       # on the old commit
#   scripts/same-pixels.sh check  before.sha256       # on the new one: exit 1 on any change
#
# SPECULUM names the binary to run (default: target/release/speculum, built first).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=${1:-}; list=${2:-}
if [ "$mode" != record ] && [ "$mode" != check ] || [ -z "$list" ]; then
  echo "usage: $0 record|check LIST" >&2; exit 2
fi
if [ -z "${SPECULUM:-}" ]; then
  cargo build --release --quiet
  SPECULUM=$PWD/target/release/speculum
fi
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
run() { "$SPECULUM" --threads 2 "$@" >/dev/null 2>&1 || { echo "failed: speculum $*" >&2; exit 1; }; }
# The image size (convert --size WxH) of LAYOUT at size parameter N (a face edge, a panorama's width).
dims() {
  n=$2
  case $1 in
    hcross) echo "$((4 * n))x$((3 * n))" ;;
    vcross) echo "$((3 * n))x$((4 * n))" ;;
    hstrip) echo "$((6 * n))x$n" ;;
    vstrip) echo "${n}x$((6 * n))" ;;
    equirect) echo "${n}x$(((n + 1) / 2))" ;;
    paraboloid) echo "$((2 * n))x$n" ;;
    *) echo "${n}x$n" ;;
  esac
}

run render --size 320x180 --passes "$out/default-passes" -o "$out/default.png"
run trace --size 160x90 -q -o "$out/default-trace.png"
for scene in scenes/*.toml scenes/bench/*.toml; do
  name=$(echo "${scene#scenes/}" | tr / -); name=${name%.toml}
  run render "$scene" --size 320x180 --passes "$out/$name-passes" -o "$out/$name.png"
  run trace "$scene" --size 160x90 -q -o "$out/$name-trace.png"
done
for p in cube equirect sphere octahedral paraboloid; do
  run render scenes/chrome.toml --size 320x180 --projection "$p" --projection-size 64 -o "$out/chrome-$p.png"
done
run render scenes/mirror.toml --size 320x180 --mirrors reflect-first -o "$out/mirror-reflect-first.png"
run render scenes/chrome.toml --size 320x180 --envmap-interp vertex -o "$out/chrome-vertex.png"
run bake scenes/dynamic.toml --object "chrome sphere" -o "$out/bake.hdr" --face-size 32
run bake --at 0,1,0 -o "$out/bake-default.png" --face-size 32 --to equirect
for layout in hcross vcross hstrip vstrip equirect sphere octahedral paraboloid; do
  run convert -q data/hdri/studio.hdr "$out/studio-$layout.hdr" --to "$layout" --size "$(dims "$layout" 64)"
  run convert -q data/cubemaps/humus_bridge2 "$out/bridge-$layout.png" --to "$layout" --size "$(dims "$layout" 48)" --filter bilinear
done
run convert -q data/hdri/sunset_512x256_zip.exr "$out/sunset-faces" --to faces --size 32x32 --face-format exr

(cd "$out" && find . -type f | LC_ALL=C sort | xargs sha256sum) > "$out/list"
if [ "$mode" = record ]; then
  cp "$out/list" "$list"; echo "recorded $(wc -l < "$list") outputs in $list"
elif diff "$list" "$out/list" > "$out/diff"; then
  echo "all $(wc -l < "$list") outputs identical"
else
  echo "outputs differ:" >&2; cat "$out/diff" >&2; exit 1
fi
