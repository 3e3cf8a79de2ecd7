#!/usr/bin/env bash
# Makes docs/images/passes.png, the README's row of the stencil algorithm's passes on
# benchmark scene d (scenes/bench/mirror.toml, a floor mirror): `speculum render --passes`
# writes every buffer after every pass, and five of them are set side by side, 6 px apart
# on white: the world's colour, the stencil after marking the mirror, the depth cleared
# there, the reflected world's colour, the tint blended.
#
#   scripts/passes-figure.sh [OUT]          # default docs/images/passes.png
#
# SPECULUM names the binary (default: target/release/speculum, built first). Needs only
# python3's standard library to join the PNGs.
set -euo pipefail
cd "$(dirname "$0")/.."

out=${1:-docs/images/passes.png}
if [ -z "${SPECULUM:-}" ]; then
  cargo build --release --quiet
  SPECULUM=$PWD/target/release/speculum
fi
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
"$SPECULUM" render scenes/bench/mirror.toml --size 480x270 --passes "$dir" -o "$dir/final.png" >/dev/null
python3 - "$out" "$dir"/01-world-color.png "$dir"/02-*-mark-stencil.png \
  "$dir"/03-*-depth-clear-depth.png "$dir"/04-*-reflected-world-color.png \
  "$dir"/05-*-tint-color.png <<'PY'
import sys
sys.path.insert(0, "scripts/lib")
from png_rgb8 import read_rgb8, write_side_by_side

out, panels = sys.argv[1], [read_rgb8(p) for p in sys.argv[2:]]
w, h = write_side_by_side(out, panels)
print(f"wrote {out} ({w}x{h}, {len(panels)} passes)")
PY
