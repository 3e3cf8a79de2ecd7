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
import os, struct, sys, zlib

def read_rgb8(path):
    """The pixel rows of an 8-bit RGB, non-interlaced PNG (what speculum writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, header = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, color, _, _, interlace = header
    if (depth, color, interlace) != (8, 2, 0):
        sys.exit(f"{path}: expected 8-bit RGB without interlacing")
    raw, stride, rows, prev = zlib.decompress(idat), 3 * w, [], bytearray(3 * w)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):  # the five PNG filters (PNG spec, section 9)
            a = line[x - 3] if x >= 3 else 0
            b, c = prev[x], prev[x - 3] if x >= 3 else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return w, h, rows

def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

out, panels, gap = sys.argv[1], [read_rgb8(p) for p in sys.argv[2:]], 6
h = panels[0][1]
assert all(p[1] == h for p in panels)
white = b"\xff" * 3 * gap
rows = [white.join(p[2][y] for p in panels) for y in range(h)]
w = sum(p[0] for p in panels) + gap * (len(panels) - 1)
raw = b"".join(b"\x00" + r for r in rows)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
open(out + ".tmp", "wb").write(png)
os.replace(out + ".tmp", out)  # whole or not at all
print(f"wrote {out} ({w}x{h}, {len(panels)} passes)")
PY
