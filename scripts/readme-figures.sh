#!/usr/bin/env bash
# Makes the README's pictures of what speculum renders, multisampled 4x (`--msaa 4`), and
# docs/images/msaa.png, the showroom's chrome sphere at 1x beside 4x (a window of it, each
# pixel shown 3x3):
#
#   docs/images/default.png    speculum render --size 960x540 --msaa 4
#   docs/images/chrome.png     scenes/chrome.toml, 480x270       (glass, dynamic, mirrors2 alike)
#   docs/images/pbr.png        scenes/pbr.toml, 960x360
#   docs/images/textured.png   scenes/textured.toml, 960x540 (its model made first)
#   docs/images/probe.png      the showroom's chrome sphere without its probe, with it, and
#                              traced (16 samples a pixel), a window of each, shown 2x2
#
#   scripts/readme-figures.sh
#
# SPECULUM names the binary (default: target/release/speculum, built first). Needs only
# python3's standard library to set the 1x/4x panels side by side.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ -z "${SPECULUM:-}" ]; then
  cargo build --release --quiet
  SPECULUM=$PWD/target/release/speculum
fi
img=docs/images
render() { "$SPECULUM" render "$@" --msaa 4 --quiet >/dev/null; echo "wrote ${*: -1}"; }

render --size 960x540 -o "$img/default.png"
for s in chrome glass dynamic mirrors2; do
  render "scenes/$s.toml" --size 480x270 -o "$img/$s.png"
done
render scenes/pbr.toml --size 960x360 -o "$img/pbr.png"
[ -f scenes/models/textured/tiles.gltf ] || cargo run --release --quiet -p scene --example textured_model
render scenes/textured.toml --size 960x540 -o "$img/textured.png"

dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
"$SPECULUM" render --size 960x540 --msaa 1 --quiet -o "$dir/1x.png" >/dev/null
python3 - "$img/msaa.png" "$dir/1x.png" "$img/default.png" <<'PY'
import sys
sys.path.insert(0, "scripts/lib")
from png_rgb8 import crop, read_rgb8, write_side_by_side

out, one, four = sys.argv[1], read_rgb8(sys.argv[2]), read_rgb8(sys.argv[3])
window = (290, 250, 110, 80)  # the chrome sphere's right edge over the checker floor
w, h = write_side_by_side(out, [crop(one, *window, zoom=3), crop(four, *window, zoom=3)])
print(f"wrote {out} ({w}x{h}: 1x, 4x)")
PY

# The probe: the showroom without its [[probe]], with it (default.png), and the trace.
"$SPECULUM" scene --print-default > "$dir/showroom.toml"
python3 - "$dir/showroom.toml" "$dir/no-probe.toml" <<'PY'
import sys
text = open(sys.argv[1]).read()
start, end = text.index("[[probe]]"), text.index("[[mirror]]")
open(sys.argv[2], "w").write(text[:start] + text[end:])
PY
"$SPECULUM" render "$dir/no-probe.toml" --size 960x540 --msaa 4 --quiet -o "$dir/no-probe.png" >/dev/null
"$SPECULUM" trace --size 960x540 --spp 16 --quiet -o "$dir/trace.png" >/dev/null
python3 - "$img/probe.png" "$dir/no-probe.png" "$img/default.png" "$dir/trace.png" <<'PY'
import sys
sys.path.insert(0, "scripts/lib")
from png_rgb8 import crop, read_rgb8, write_side_by_side

out, panels = sys.argv[1], [read_rgb8(p) for p in sys.argv[2:]]
window = (205, 190, 190, 170)  # the chrome sphere and the floor around it
w, h = write_side_by_side(out, [crop(p, *window, zoom=2) for p in panels])
print(f"wrote {out} ({w}x{h}: environment, probe, trace)")
PY
