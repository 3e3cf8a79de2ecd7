"""8-bit RGB PNG reading and writing with Python's standard library alone, for the scripts
that set speculum's pictures side by side (speculum writes 8-bit RGB, non-interlaced)."""

import os
import struct
import sys
import zlib


def read_rgb8(path):
    """(width, height, rows) of an 8-bit RGB, non-interlaced PNG, each row `3·width` bytes."""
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


def crop(image, x, y, w, h, zoom=1):
    """The `w`x`h` window at `(x, y)` of `image`, each pixel repeated `zoom` times each way
    (nearest neighbour: the pixels stay visible)."""
    _, _, rows = image
    out = []
    for row in rows[y:y + h]:
        line = b"".join(row[3 * i:3 * i + 3] * zoom for i in range(x, x + w))
        out.extend([line] * zoom)
    return w * zoom, h * zoom, out


def _chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def write_side_by_side(out, panels, gap=6):
    """Writes `panels` (all of one height) side by side, `gap` white pixels apart, as an 8-bit
    RGB PNG at `out`, whole or not at all (a temporary renamed into place)."""
    h = panels[0][1]
    assert all(p[1] == h for p in panels), "panels of different heights"
    white = b"\xff" * 3 * gap
    rows = [white.join(p[2][y] for p in panels) for y in range(h)]
    w = sum(p[0] for p in panels) + gap * (len(panels) - 1)
    raw = b"".join(b"\x00" + r for r in rows)
    png = b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) \
        + _chunk(b"IDAT", zlib.compress(raw, 9)) + _chunk(b"IEND", b"")
    open(out + ".tmp", "wb").write(png)
    os.replace(out + ".tmp", out)
    return w, h
