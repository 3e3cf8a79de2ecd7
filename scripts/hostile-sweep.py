#!/usr/bin/env python3
"""Hostile-input sweep of the speculum binary.

Generates several hundred hostile inputs into a temporary folder -- scenes, meshes (OBJ,
glTF, GLB), images (PNG, JPEG, .hdr, OpenEXR) and command lines -- runs the release binary
on each under a 20 s timeout and an 8 GiB address-space cap, and classifies every run:

  ok                  exit 0
  error               exit 1 or 2 with a message on stderr (a clean refusal)
  PANIC               exit 101 or "panicked" on stderr
  ABORT               killed by a signal (SIGABRT from a failed allocation, SIGSEGV, ...)
  TIMEOUT             still running after the timeout
  PARTIAL OUTPUT      a failed run left a new file or a temporary (or any run left a
                      temporary `.NAME.XXXXXX.tmp`)
  OLD FILE DESTROYED  a failed run changed or removed a file that was there before (every
                      run gets pre-existing output files, and its bytes are checked after)
  NO MESSAGE          a failure with another exit status, or without a message on stderr
  UNEXPECTED OK       a run that must fail (a write to /dev/full, an output onto a device
                      or a folder) exited 0

It prints a table per family and every bad run, and exits 1 if any bad class is non-empty.
Python 3 standard library only:

  scripts/hostile-sweep.py                      # against target/release/speculum
  scripts/hostile-sweep.py --only images --keep
  scripts/hostile-sweep.py --binary path/to/speculum --jobs 4 --filter gltf
"""

import argparse
import base64
import concurrent.futures
import hashlib
import json
import math
import os
import random
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
TIMEOUT_S = 20.0
ADDRESS_SPACE = 8 << 30
OLD = b"an old file: a failed run must leave these bytes as they are\n"
FAMILIES = ["scenes", "budget", "meshes", "images", "cli"]
BAD = [
    "PANIC",
    "ABORT",
    "TIMEOUT",
    "PARTIAL OUTPUT",
    "OLD FILE DESTROYED",
    "NO MESSAGE",
    "UNEXPECTED OK",
]
CLASSES = ["ok", "error"] + BAD


@dataclass
class Case:
    """One run: files to create in its own folder, the arguments, and how to run it."""

    family: str
    name: str
    args: list
    # relative path -> bytes, or ("link", target), ("dir",), ("fifo",)
    files: dict = field(default_factory=dict)
    # outputs that exist before the run (written with OLD); a failed run must keep them
    old: list = field(default_factory=list)
    stdout: str = "pipe"  # pipe | full (/dev/full) | closed (a pipe without a reader)
    stderr: str = "pipe"  # pipe | full
    must_fail: bool = False


# ---------------------------------------------------------------------------------------
# File builders
# ---------------------------------------------------------------------------------------


def png_chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def png(width, height, rows=None, color_type=2, bit_depth=8, idat=None, extra=b""):
    """A PNG from raw rows (each without its filter byte), or with the IDAT given."""
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    if idat is None:
        idat = zlib.compress(b"".join(b"\0" + r for r in rows), 9)
    return (
        b"\x89PNG\r\n\x1a\n"
        + png_chunk(b"IHDR", ihdr)
        + extra
        + png_chunk(b"IDAT", idat)
        + png_chunk(b"IEND", b"")
    )


def gradient_png(width, height):
    rows = [
        bytes(
            v
            for x in range(width)
            for v in (x * 255 // max(width - 1, 1), y * 255 // max(height - 1, 1), 128)
        )
        for y in range(height)
    ]
    return png(width, height, rows)


def png_bomb(width, height):
    """A small 1-bit grey PNG that decodes to width x height pixels."""
    row = b"\0" + bytes((width + 7) // 8)
    z = zlib.compressobj(9)
    parts = [z.compress(row) for _ in range(height)]
    parts.append(z.flush())
    return png(width, height, color_type=0, bit_depth=1, idat=b"".join(parts))


def hdr(width, height, pixel=(128, 64, 32, 129), header_size=None):
    """A flat (not run-length encoded) Radiance .hdr file."""
    size = header_size or f"-Y {height} +X {width}"
    head = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n{size}\n".encode()
    return head + bytes(pixel) * (width * height)


def obj_scene(mesh_file, extra=""):
    return (
        "[camera]\neye = [0, 1, 4]\ntarget = [0, 0, 0]\n"
        "[environment]\ncolor = [0.2, 0.3, 0.4]\n"
        "[[light]]\ntype = \"directional\"\ndirection = [0, 1, 1]\n"
        f'[[object]]\nname = "m"\nmesh = {{ file = "{mesh_file}"{extra} }}\n'
    ).encode()


SMALL_SCENE = b"""[camera]
eye = [0, 1, 4]
target = [0, 0.5, 0]
[environment]
color = [0.3, 0.4, 0.5]
[[light]]
type = "directional"
direction = [-0.4, 1.0, 0.6]
[[object]]
name = "box"
mesh = { primitive = "box" }
material = { type = "phong" }
[[object]]
name = "ball"
mesh = { primitive = "uv-sphere", segments = 16, rings = 8 }
translate = [1, 0.5, 0]
scale = 0.4
material = { type = "mirror" }
[[mirror]]
quad = { center = [0, 1, -2], u = [1.5, 0, 0], v = [0, 1, 0] }
"""


def env_scene(image, extra=""):
    return (
        f'[environment]\nfile = "{image}"\n{extra}'
        + mesh('primitive = "uv-sphere", segments = 8, rings = 4')
        + 'material = { type = "mirror" }\n'
    ).encode()


def sphere_map_scene(image):
    return (
        "[environment]\ncolor = [0.5, 0.5, 0.5]\n"
        + mesh('primitive = "uv-sphere", segments = 8, rings = 4')
        + 'material = { type = "mirror", shading = "sphere-map" }\n'
        f'environment = {{ kind = "sphere-map", file = "{image}" }}\n'
    ).encode()


# ---------------------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------------------


def mesh(keys):
    """An object with the mesh table `{ keys }`."""
    return f"[[object]]\nmesh = {{ {keys} }}\n"


def scene_texts():
    """(name, bytes) of hostile scene files."""
    big = 30_000_000
    obj = mesh('primitive = "box"')

    def shadowed(light):
        return "[settings]\nshadows = true\n[[light]]\n" + light + obj

    def lit_shadow(shadow, kind="directional"):
        where = "direction = [0, 1, 0]" if kind == "directional" else "position = [0, 3, 0]"
        return shadowed(f'type = "{kind}"\n{where}\nshadow = {shadow}\n')
    facing = (
        '[[mirror]]\nquad = { center = [0, 1, -2], u = [1, 0, 0], v = [0, 1, 0] }\n'
        '[[mirror]]\nquad = { center = [0, 1, 2], u = [-1, 0, 0], v = [0, 1, 0] }\n'
    )
    walls = facing + (
        '[[mirror]]\nquad = { center = [-2, 1, 0], u = [0, 0, 1], v = [0, 1, 0] }\n'
        '[[mirror]]\nquad = { center = [2, 1, 0], u = [0, 0, -1], v = [0, 1, 0] }\n'
    )
    t = [
        # syntax
        ("unclosed table", "[camera\neye = [0, 1, 4]\n"),
        ("duplicate key", "[camera]\nfov_y = 45\nfov_y = 50\n"),
        ("duplicate table", "[camera]\n[camera]\n"),
        ("unterminated string", '[[object]]\nname = "abc\n'),
        ("empty", ""),
        ("byte order mark only", b"\xef\xbb\xbf"),
        ("nul byte", b"[camera]\x00\nfov_y = 45\n"),
        ("not utf-8", b'[[object]]\nname = "\xff\xfe"\n' + obj.encode()),
        ("binary junk", bytes(random.Random(1).randrange(256) for _ in range(65536))),
        ("deep arrays", "x = " + "[" * 100_000 + "]" * 100_000 + "\n"),
        ("deep inline tables", "x = " + "{ a = " * 50_000 + "1" + " }" * 50_000 + "\n"),
        ("deep dotted key", "a." * 50_000 + "b = 1\n"),
        ("deep table header", "[" + "a." * 50_000 + "b]\n"),
        ("huge array", "x = [" + "1," * 1_000_000 + "]\n"),
        ("table array of 1e5 empty tables", "[[light]]\n" * 100_000),
        # unknown keys, control characters, huge strings
        ("unknown top-level key", "lights = 1\n"),
        ("unknown camera key", "[camera]\nfovy = 45\n"),
        ("unknown material key", obj + 'material = { type = "phong", colour = [1, 0, 0] }\n'),
        ("30 MB key", "k" * big + " = 1\n"),
        ("30 MB quoted key in object", obj + '"' + "k" * big + '" = 1\n'),
        ("30 MB object name", '[[object]]\nname = "' + "x" * big + '"\nmesh = { primitive = "teapot" }\nx = 1\n'),
        ("30 MB mesh file name", '[[object]]\nmesh = { file = "' + "m" * big + '.obj" }\n'),
        ("30 MB primitive name", '[[object]]\nmesh = { primitive = "' + "p" * big + '" }\n'),
        ("escape codes in key", '"\\u001b[2J\\u001b[31mred\\u0007" = 1\n'),
        ("escape codes in name", '[[object]]\nname = "\\u001b[2J\\r\\u0008x"\nmesh = { primitive = "box" }\nbogus = 1\n'),
        ("escape codes in file name", mesh('file = "\\u001b]0;title\\u0007.obj"')),
        ("raw control character", '[[object]]\nname = "a\x1bb"\n'),
        ("bidi override in key", '"\\u202e\\u2066abc" = 1\n'),
        # numbers
        ("fov 1e308", "[camera]\nfov_y = 1e308\n"),
        ("fov -1e308", "[camera]\nfov_y = -1e308\n"),
        ("fov 5e-324", "[camera]\nfov_y = 5e-324\n"),
        ("fov 179.99999999", "[camera]\nfov_y = 179.99999999\n"),
        ("fov nan", "[camera]\nfov_y = nan\n"),
        ("eye inf", "[camera]\neye = [inf, 0, 0]\n"),
        ("translate nan", obj + "translate = [nan, 0, 0]\n"),
        ("scale -inf", obj + "scale = -inf\n"),
        ("eye 1e15", "[camera]\neye = [1e15, 1e15, 1e15]\nfar = 1e15\n" + obj),
        ("near 1e-15 far 1e15", "[camera]\nnear = 1e-15\nfar = 1e15\n" + obj),
        ("eye 1e16", "[camera]\neye = [1e16, 0, 0]\n"),
        ("integer overflow", "[settings]\nmirror_depth = 99999999999999999999\n"),
        ("mirror depth i64 max", "[settings]\nmirror_depth = 9223372036854775807\n"),
        ("mirror depth negative", "[settings]\nmirror_depth = -1\n"),
        ("msaa 3", "[settings]\nmsaa = 3\n"),
        ("msaa 1e9", "[settings]\nmsaa = 1000000000\n"),
        ("msaa string", "[settings]\nmsaa = \"4x\"\n"),
        ("msaa nan", "[settings]\nmsaa = nan\n"),
        ("probe without volume", "[[probe]]\nname = \"p\"\n" + obj),
        ("probe radius nan", "[[probe]]\ninfluence = { shape = \"sphere\", radius = nan }\n" + obj),
        ("probe half size inf", "[[probe]]\ninfluence = { shape = \"box\", half_size = [inf, 1, 1] }\n" + obj),
        ("probe size 0", "[[probe]]\ninfluence = { shape = \"sphere\", radius = 1 }\nsize = 0\n" + obj),
        ("probe size 1e9", "[[probe]]\ninfluence = { shape = \"sphere\", radius = 1 }\nsize = 1000000000\n" + obj),
        ("probe capture outside", "[[probe]]\nposition = [5, 0, 0]\nproxy = { shape = \"sphere\", radius = 1 }\n" + obj),
        ("probe radius 1e15", "[[probe]]\ninfluence = { shape = \"sphere\", radius = 1e15 }\nblend = 1e15\n" + obj),
        ("probe ibl 4096", "[[probe]]\ninfluence = { shape = \"sphere\", radius = 100 }\nsize = 8\nibl = { size = 4096, samples = 1048576 }\n"
         + obj + 'material = { type = "pbr" }\n'),
        ("probe in a dynamic proxy", obj + "environment = { kind = \"dynamic\", proxy = { shape = \"sphere\", radius = -1 } }\n"),
        ("trace depth i64 min", "[settings]\ntrace_depth = -9223372036854775808\n"),
        ("trace depth 64", "[settings]\ntrace_depth = 64\n" + obj),
        ("size 0x0", "[settings]\nsize = [0, 0]\n"),
        ("size negative", "[settings]\nsize = [-1, 5]\n"),
        ("size 16385", "[settings]\nsize = [16385, 1]\n"),
        ("size 2^32+1", "[settings]\nsize = [4294967297, 1]\n"),
        ("size three values", "[settings]\nsize = [1, 2, 3]\n"),
        ("tonemap bogus", "[settings]\ntonemap = \"bogus\"\n"),
        ("tonemap number", "[settings]\ntonemap = 3\n"),
        ("settings exposure 1e15", "[settings]\nexposure = 1e15\n" + obj),
        ("settings exposure nan", "[settings]\nexposure = nan\n" + obj),
        ("agx at exposure 64", "[settings]\ntonemap = \"agx\"\nexposure = 64\n" + obj),
        ("size floats", "[settings]\nsize = [1.5, 2]\n"),
        ("animation 0 frames", "[camera]\nanimation = { frames = 0 }\n"),
        ("animation 2^32 frames", "[camera]\nanimation = { frames = 4294967296 }\n"),
        ("animation degrees 1e15", "[camera]\nanimation = { frames = 2, degrees = 1e15 }\n" + obj),
        ("exposure 1e15", "[environment]\nprocedural = \"sky\"\nexposure = 1e15\n" + obj),
        ("exposure -1e15", "[environment]\nprocedural = \"sky\"\nexposure = -1e15\n" + obj),
        ("rotate degrees 1e15", "[environment]\nprocedural = \"sky\"\nrotate = { axis = [0, 1, 0], degrees = 1e15 }\n"),
        ("rotate zero axis", obj + "rotate = { axis = [0, 0, 0], degrees = 10 }\n"),
        ("matrix zero", obj + "matrix = [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,1]]\n"),
        ("matrix 1e15", obj + "matrix = [[1e15,0,0,0],[0,1e15,0,0],[0,0,1e15,0],[0,0,0,1]]\n"),
        ("matrix nearly singular", obj + "matrix = [[1,0,0,0],[0,1e-15,0,0],[0,0,1,0],[0,0,0,1]]\n"),
        ("matrix 3 rows", obj + "matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0]]\n"),
        ("matrix ragged", obj + "matrix = [[1,0,0],[0,1,0,0,5],[0,0,1,0],[0,0,0,1]]\n"),
        ("scale 1e-15 and 1e15", obj + "scale = [1e15, 1e-15, 1]\n"),
        ("up parallel", "[camera]\neye = [0, 5, 0]\ntarget = [0, 0, 0]\n"),
        ("light intensity 1e15", "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nintensity = 1e15\n" + obj),
        ("attenuation zero", "[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\nattenuation = [0, 0, 0]\n" + obj),
        ("ior 1e15 per channel", obj + 'material = { type = "glass", ior = [1, 1e15, 1], interfaces = "double" }\n'),
        ("ior below one", obj + 'material = { type = "glass", ior = 0.5 }\n'),
        ("checker size 1e-15", obj + 'material = { type = "phong", checker = { size = 1e-15 } }\n'),
        ("shininess 1e15", obj + 'material = { type = "phong", shininess = 1e15 }\n'),
        ("fit 1e-15", mesh('primitive = "teapot", fit = 1e-15')),
        ("fit 0", mesh('primitive = "teapot", fit = 0')),
        # huge counts and sizes
        ("uv-sphere 2^32 segments", mesh('primitive = "uv-sphere", segments = 4294967297, rings = 2')),
        ("uv-sphere at the vertex limit", mesh('primitive = "uv-sphere", segments = 2047, rings = 2047')),
        ("uv-sphere past the vertex limit", mesh('primitive = "uv-sphere", segments = 2048, rings = 2048')),
        ("uv-sphere i64 max", mesh('primitive = "uv-sphere", segments = 9223372036854775807, rings = 9223372036854775807')),
        ("icosphere 8", mesh('primitive = "icosphere", subdivisions = 8')),
        ("icosphere 9", mesh('primitive = "icosphere", subdivisions = 9')),
        ("icosphere 2^32", mesh('primitive = "icosphere", subdivisions = 4294967296')),
        ("torus 2^32+1 wraps", mesh('primitive = "torus", segments = 4294967297, sides = 4294967297')),
        ("torus 65536 squared", mesh('primitive = "torus", segments = 65536, sides = 65536')),
        ("cylinder 1e9 segments", mesh('primitive = "cylinder", segments = 1000000000')),
        ("cylinder 0 segments", mesh('primitive = "cylinder", segments = 0')),
        ("disc 2^32+3 segments", mesh('primitive = "disc", segments = 4294967299')),
        ("disc 1 segment", mesh('primitive = "disc", segments = 1')),
        ("box size 0", mesh('primitive = "box", size = [0, 0, 0]')),
        ("plane size 1e15", mesh('primitive = "plane", size = [1e15, 1e15]')),
        ("quad zero", mesh('primitive = "quad", u = [0, 0, 0], v = [0, 0, 0]')),
        ("many objects 20000", obj * 20_000),
        ("many lights 5000", '[[light]]\ntype = "point"\nposition = [0, 2, 0]\n' * 5000 + obj),
        ("many mirrors 2000", facing * 1000 + "[settings]\nmirror_depth = 2\n"),
        ("facing mirrors depth 255", facing + obj + "[settings]\nmirror_depth = 255\n"),
        ("four walls depth 8", walls + obj + "[settings]\nmirror_depth = 8\n"),
        ("four walls depth 7", walls + obj + "[settings]\nmirror_depth = 7\n"),
        ("mirror polygon 1024", "[[mirror]]\npolygon = [" + ",".join(
            f"[{math.cos(i * 6.283185307 / 1024):.9f}, {math.sin(i * 6.283185307 / 1024):.9f}, 0]"
            for i in range(1024)) + "]\n" + obj),
        ("mirror polygon 100000", "[[mirror]]\npolygon = [" + "[0, 0, 0]," * 100_000 + "]\n"),
        ("mirror huge quad", "[[mirror]]\nquad = { u = [1e15, 0, 0], v = [0, 1e-15, 0] }\n" + obj),
        ("mirror degenerate polygon", "[[mirror]]\npolygon = [[0,0,0],[0,0,0],[0,0,0]]\n"),
        ("mirror nan tint alpha", "[[mirror]]\nquad = { u = [1, 0, 0], v = [0, 1, 0] }\ntint_alpha = nan\n"),
        ("dynamic 4097", obj + 'material = { type = "mirror" }\nenvironment = { kind = "dynamic", size = 4097 }\n'),
        ("dynamic 0", obj + 'material = { type = "mirror" }\nenvironment = { kind = "dynamic", size = 0 }\n'),
        ("dynamic on 100 objects", (obj + 'material = { type = "mirror" }\nenvironment = { kind = "dynamic", size = 16 }\n') * 100),
        ("sphere map 0", obj + 'material = { type = "mirror", shading = "sphere-map" }\nenvironment = { kind = "sphere-map", size = 0 }\n'),
        ("sphere map quantize 17", obj + 'material = { type = "mirror", shading = "sphere-map" }\nenvironment = { kind = "sphere-map", quantize = 17 }\n'),
        ("sphere map view eye at target", obj + 'material = { type = "mirror", shading = "sphere-map" }\nenvironment = { kind = "sphere-map", view = { eye = [0, 0, 0], target = [0, 0, 0] } }\n'),
        ("bake 8193", '[environment]\nprocedural = "sky"\nbake = { size = 8193 }\n'),
        ("bake 0", '[environment]\nprocedural = "sky"\nbake = { size = 0 }\n'),
        ("bake quantize 0", '[environment]\nprocedural = "sky"\nbake = { quantize = 0 }\n'),
        ("two environments", '[environment]\nprocedural = "sky"\ncolor = [1, 1, 1]\n'),
        ("environment color nan", "[environment]\ncolor = [nan, 0, 0]\n"),
        ("environment layout faces on a file", '[environment]\nfile = "env.hdr"\nlayout = "faces"\n'),
        ("environment layout hcross on 2:1", '[environment]\nfile = "env.hdr"\nlayout = "hcross"\n'),
        ("environment missing file", '[environment]\nfile = "missing.hdr"\n'),
        ("environment the scene folder", '[environment]\nfile = "."\n'),
        ("environment /dev/zero", '[environment]\nfile = "/dev/zero"\n'),
        ("environment link to /dev/zero", '[environment]\nfile = "zero.hdr"\n'),
        ("environment fifo", '[environment]\nfile = "fifo.hdr"\n'),
        ("environment symlink loop", '[environment]\nfile = "loop.hdr"\n'),
        ("environment /proc/self/mem", '[environment]\nfile = "/proc/self/mem"\n'),
        ("mesh fifo", mesh('file = "fifo.obj"')),
        ("mesh link to /dev/zero", mesh('file = "zero.obj"')),
        ("mesh link to /dev/zero glb", mesh('file = "zero.glb"')),
        ("mesh the scene folder", mesh('file = "."')),
        ("sphere-map file fifo", obj + 'material = { type = "mirror", shading = "sphere-map" }\nenvironment = { kind = "sphere-map", file = "fifo.hdr" }\n'),
        # shadow maps: each bad `shadow` key is refused, naming it; odd lights still render
        ("shadow size 0", lit_shadow("{ size = 0 }")),
        ("shadow size 1e9", lit_shadow("{ size = 1000000000 }")),
        ("shadow size 2^32+16", lit_shadow("{ size = 4294967312 }")),
        ("shadow bias nan", lit_shadow("{ bias = nan }")),
        ("shadow bias -inf", lit_shadow("{ bias = -inf }")),
        ("shadow bias 1e30", lit_shadow("{ bias = 1e30 }")),
        ("shadow filter bogus", lit_shadow('{ filter = "gaussian" }')),
        ("shadow string", lit_shadow('"yes"')),
        ("shadow array", lit_shadow("[1024, 1, 1]")),
        ("shadow unknown key", lit_shadow("{ resolution = 512 }")),
        ("point shadow 8192", lit_shadow("{ size = 8192 }", "point")),
        ("shadows on, light inside the object", shadowed('type = "point"\nposition = [0, 0, 0]\n')),
        ("shadows on, spot 90 degrees",
         shadowed('type = "spot"\nposition = [0, 3, 0]\ntarget = [0, 0, 0]\nouter_angle = 90\n')),
        ("shadows on, light at 1e30", shadowed('type = "point"\nposition = [1e30, 0, 0]\n')),
        ("shadows on, no objects",
         "[settings]\nshadows = true\n[[light]]\ntype = \"directional\"\ndirection = [0, 1, 0]\n"),
    ]
    return [(n, s.encode() if isinstance(s, str) else s) for n, s in t]


def budget_cases():
    """Jobs whose parts each fit their own bound but whose sum does not: each must be
    refused, with the estimate and the limit, before it allocates (the memory budget), or
    finish within the timeout."""
    obj = "[[object]]\nmesh = { primitive = \"uv-sphere\" }\n"
    spheres = "".join(
        f'[[object]]\nmesh = {{ primitive = "uv-sphere", segments = 2047, rings = {2047 - i} }}\n'
        for i in range(40))
    heavy = '[[object]]\nmesh = { primitive = "icosphere", subdivisions = 8 }\n'
    facing = ('[[mirror]]\nquad = { center = [3, 1, 0], u = [0, 0, 3], v = [0, 1, 0] }\n'
              '[[mirror]]\nquad = { center = [-3, 1, 0], u = [0, 0, -3], v = [0, 1, 0] }\n')
    cubes = (obj + 'material = { type = "mirror" }\nenvironment = { kind = "dynamic", size = 4096 }\n') * 20
    maps = (obj + 'material = { type = "mirror", shading = "sphere-map" }\n'
            'environment = { kind = "sphere-map", view = "camera", size = 4096 }\n') * 30
    # One 200k-vertex mesh placed by 400 nodes: decoded once, placed 400 times.
    n = 200_000
    positions = b"".join(struct.pack("<3f", (i % 1000) * 1e-3, (i // 1000) * 1e-3, (i % 7) * 1e-3)
                         for i in range(n))
    indices = b"".join(struct.pack("<3I", i, i + 1, i + 2) for i in range(0, n - 2, 3))
    doc = {
        "asset": {"version": "2.0"}, "scene": 0,
        "scenes": [{"nodes": list(range(400))}],
        "nodes": [{"mesh": 0, "translation": [i * 2.0, 0, 0]} for i in range(400)],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5125, "count": len(indices) // 4, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
        ],
        "buffers": [{"uri": "m.bin", "byteLength": len(positions) + len(indices)}],
    }
    instanced = {"m.gltf": json.dumps(doc).encode(), "m.bin": positions + indices}
    texts = [
        ("40 distinct 4M-vertex spheres", spheres, {}),
        ("20 dynamic cube maps of 4096", cubes, {}),
        ("30 sphere maps of 4096", maps, {}),
        ("environment baked to 6x8192^2", '[environment]\nprocedural = "sky"\n'
         'bake = { layout = "cube", size = 8192 }\n' + obj, {}),
        ("400 instances of a 200k-vertex glTF mesh", '[[object]]\nmesh = { file = "m.gltf" }\n',
         instanced),
        ("facing mirrors depth 255 over 1.3M triangles", facing + heavy +
         "[settings]\nmirror_depth = 255\n", {}),
    ]
    cases = []
    for name, text, extra in texts:
        files = dict(extra, **{"s.toml": text.encode()})
        cases += check_and_render("budget", name, files)
        cases.append(Case("budget", f"{name}: trace",
                          ["trace", "s.toml", "--size", "16x9", "-q", "-o", "out.hdr"],
                          files, old=["out.hdr"]))
    # 8 samples of colour, depth and stencil for 8192x8192 pixels: 11.8 GB of framebuffer.
    cases.append(Case("budget", "render 8192x8192 at 8x MSAA",
                      ["render", "s.toml", "--size", "8192x8192", "--msaa", "8", "-q", "-o", "out.png"],
                      {"s.toml": obj.encode()}, old=["out.png"]))
    cases.append(Case("budget", "bake --face-size 4096 to an 8192-wide panorama",
                      ["bake", "--at", "0,0,0", "--face-size", "4096", "--to", "equirect",
                       "-o", "out.exr"], {}, old=["out.exr"]))
    return cases


def check_and_render(family, name, files):
    """`scene check s.toml` and a small `render` of it onto an old picture."""
    return [
        Case(family, f"{name}: check", ["scene", "check", "s.toml"], files),
        Case(family, f"{name}: render", ["render", "s.toml", "--size", "32x18", "-o", "out.png"],
             files, old=["out.png"]),
    ]


def scene_cases():
    specials = {
        "env.hdr": hdr(8, 4),
        "zero.hdr": ("link", "/dev/zero"),
        "zero.obj": ("link", "/dev/zero"),
        "zero.glb": ("link", "/dev/zero"),
        "fifo.hdr": ("fifo",),
        "fifo.obj": ("fifo",),
        "loop.hdr": ("link", "loop.hdr"),
    }
    cases = []
    for name, text in scene_texts():
        files = dict(specials, **{"s.toml": text})
        cases += check_and_render("scenes", name, files)
        if any(k in name for k in ("mirror", "ior", "trace depth", "many", "inf", "1e15")):
            cases.append(
                Case(
                    "scenes",
                    f"{name}: trace",
                    ["trace", "s.toml", "--size", "16x9", "-q", "-o", "out.hdr"],
                    files,
                    old=["out.hdr"],
                )
            )
    return cases


# ---------------------------------------------------------------------------------------
# Meshes
# ---------------------------------------------------------------------------------------

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


def obj_texts():
    rng = random.Random(2)
    t = [
        ("index zero", TRI + "f 0 1 2\n"),
        ("index past end", TRI + "f 1 2 99\n"),
        ("index 2^64", TRI + "f 1 2 18446744073709551617\n"),
        ("index 1e20", TRI + "f 1 2 99999999999999999999\n"),
        ("index i64 min", TRI + "f 1 2 -9223372036854775808\n"),
        ("negative index before start", TRI + "f -1 -2 -99\n"),
        ("texture index past end", TRI + "vt 0 0\nf 1/5 2/1 3/1\n"),
        ("normal index past end", TRI + "vn 0 0 1\nf 1//9 2//1 3//1\n"),
        ("garbage index", TRI + "f 1/a/b 2 3\n"),
        ("plus sign index", TRI + "f +1 +2 +3\n"),
        ("empty corner", TRI + "f 1  / 3\n"),
        ("face of 2 vertices", TRI + "f 1 2\n"),
        ("face of 1 vertex", TRI + "f 1\n"),
        ("face of 100000 vertices", TRI + "f" + " 1 2 3" * 33_334 + "\n"),
        ("a million faces", TRI + "f 1 2 3\n" * 1_000_000),
        ("v nan", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        ("v inf", "v inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        ("v 1e39", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        ("v 1e30 all", "v 1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\nf 1 2 3\n"),
        ("v two components", "v 1 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        ("v colours", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n"),
        ("v word", "v one two three\nf 1 1 1\n"),
        ("vn zero", TRI + "vn 0 0 0\nf 1//1 2//1 3//1\n"),
        ("vn nan", TRI + "vn nan 0 0\nf 1//1 2//1 3//1\n"),
        ("vt 1e39", TRI + "vt 1e39 0\nf 1/1 2/1 3/1\n"),
        ("all degenerate", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n"),
        ("no faces", TRI),
        ("empty", ""),
        ("only comments", "# nothing\n# here\n"),
        ("crlf", TRI.replace("\n", "\r\n") + "f 1 2 3\r\n"),
        ("backslash continuation", "v 0 0 \\\n0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n3\n"),
        ("binary junk", bytes(rng.randrange(256) for _ in range(65536))),
        ("nul bytes", TRI.encode() + b"f 1 2 3\x00\x00\n"),
        ("30 MB line", "v " + "1" * 30_000_000 + " 0 0\n"),
        ("mtllib missing", "mtllib nope.mtl\nusemtl x\n" + TRI + "f 1 2 3\n"),
        ("mtllib /dev/zero", "mtllib /dev/zero\n" + TRI + "f 1 2 3\n"),
        ("mtllib fifo", "mtllib fifo.mtl\n" + TRI + "f 1 2 3\n"),
        ("mtllib outside", "mtllib ../../../../../../etc/passwd\n" + TRI + "f 1 2 3\n"),
        ("lines and points", TRI + "l 1 2\np 3\nf 1 2 3\n"),
        ("unknown statements", TRI + "curv 0 1 1 2\nsurf 0 1 0 1 1 2\ncstype bezier\nf 1 2 3\n"),
        ("groups and objects", "o a\ng b c\ns off\n" + TRI + "f 1 2 3\n"),
    ]
    return [(n, s.encode() if isinstance(s, str) else s) for n, s in t]


def gltf_base():
    """A valid one-triangle glTF document (dict) and its binary buffer."""
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    indices = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    data = positions + indices
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
        ],
        "buffers": [{"byteLength": len(data)}],
    }
    return doc, data


def embed(doc, data):
    doc["buffers"][0].setdefault(
        "uri", "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    )
    return doc


def glb(doc, data, json_len=None, bin_len=None, total=None, magic=b"glTF", version=2):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    b = data + b"\0" * (-len(data) % 4)
    body = struct.pack("<I4s", json_len if json_len is not None else len(j), b"JSON") + j
    body += struct.pack("<I4s", bin_len if bin_len is not None else len(b), b"BIN\0") + b
    length = total if total is not None else 12 + len(body)
    return magic + struct.pack("<II", version, length) + body


def gltf_texts():
    """(name, file name, bytes, extra files) of hostile glTF and GLB models."""
    out = []

    def g(name, mutate, extra=None):
        doc, data = gltf_base()
        text = mutate(doc, data)
        if isinstance(text, (bytes, str)):
            content = text.encode() if isinstance(text, str) else text
        else:
            content = json.dumps(embed(doc, data)).encode()
        out.append((name, "m.gltf", content, extra or {}))

    def acc(i, **kv):
        return lambda d, _: d["accessors"][i].update(kv)

    def view(i, **kv):
        return lambda d, _: d["bufferViews"][i].update(kv)

    def node(**kv):
        return lambda d, _: d["nodes"][0].update(kv)

    g("valid", lambda d, _: None)
    g("accessor count 2^32-1", acc(0, count=4294967295))
    g("accessor count 2^31", acc(0, count=2147483648))
    g("accessor count 0", acc(0, count=0))
    g("accessor count -1", acc(0, count=-1))
    g("accessor count 1e30", acc(0, count=1e30))
    g("accessor offset 2^32", acc(0, byteOffset=4294967296))
    g("accessor offset past view", acc(0, byteOffset=40))
    g("accessor no view", lambda d, _: d["accessors"][0].pop("bufferView"))
    g("accessor view 99", acc(0, bufferView=99))
    g("accessor component 9999", acc(0, componentType=9999))
    g("positions as u8", acc(0, componentType=5121))
    g("positions as MAT4", acc(0, type="MAT4"))
    g("positions as SCALAR", acc(0, type="SCALAR", count=9))
    g("indices as float", acc(1, componentType=5126, count=1))
    g("indices out of range", lambda d, data: d["buffers"][0].update(
        uri="data:application/octet-stream;base64,"
        + base64.b64encode(data[:36] + struct.pack("<3H", 0, 1, 65535) + b"\0\0").decode()))
    g("index accessor 99", lambda d, _: d["meshes"][0]["primitives"][0].update(indices=99))
    g("view length 2^32", view(0, byteLength=4294967296))
    g("view offset 2^32", view(0, byteOffset=4294967296))
    g("view past buffer", view(0, byteLength=1000))
    g("view stride 0", view(0, byteStride=0))
    g("view stride 3", view(0, byteStride=3))
    g("view stride 256", view(0, byteStride=256))
    g("view buffer 7", view(0, buffer=7))
    g("buffer length larger", lambda d, _: d["buffers"][0].update(byteLength=1 << 40))
    g("buffer length smaller", lambda d, _: d["buffers"][0].update(byteLength=4))
    sparse = lambda count, **kv: acc(0, sparse=dict(
        {"count": count,
         "indices": {"bufferView": 1, "componentType": 5123},
         "values": {"bufferView": 0}}, **kv))
    g("sparse count 2^31", sparse(2147483648))
    g("sparse count 2^32-1 no view", lambda d, data: (
        d["accessors"][0].pop("bufferView"),
        d["accessors"][0].update(count=4294967295),
        sparse(3)(d, data)))
    g("sparse accessor 4194305 no view", lambda d, data: (
        d["accessors"][0].pop("bufferView"),
        d["accessors"][0].update(count=4194305),
        sparse(3)(d, data)))
    g("sparse count 0", sparse(0))
    g("sparse indices view 9", sparse(3, indices={"bufferView": 9, "componentType": 5123}))
    g("sparse index past count", lambda d, data: (
        d["buffers"][0].update(uri="data:application/octet-stream;base64," + base64.b64encode(
            data[:36] + struct.pack("<3H", 0, 1, 60000) + b"\0\0").decode()),
        sparse(3)(d, data)))
    for uri in ["../outside.bin", "/etc/passwd", "file:///etc/passwd", "%2e%2e/outside.bin",
                "sub/../../outside.bin", "http://example.invalid/x.bin", "missing.bin", ".",
                "link.bin", "fifo.bin", "x\u0000.bin", "\u001b[31m.bin",
                "data:application/octet-stream;base64,!!!!", "data:;base64,",
                "data:application/octet-stream,raw", "C:\\\\x.bin", "~/x.bin"]:
        g(f"uri {uri!r}", lambda d, _, u=uri: d["buffers"][0].update(uri=u),
          {"link.bin": ("link", "/dev/zero"), "fifo.bin": ("fifo",)})
    g("uri 3 MB", lambda d, _: d["buffers"][0].update(uri="a" * 3_000_000 + ".bin"))
    g("zero matrix", node(matrix=[0] * 16))
    g("nan-ish matrix", lambda d, _: json.dumps(embed(d, _)).replace('"mesh": 0', '"mesh": 0, "matrix": [1e39,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]'))
    g("matrix not affine", node(matrix=[1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0]))
    g("matrix 15 numbers", node(matrix=[1] * 15))
    g("zero quaternion", node(rotation=[0, 0, 0, 0]))
    g("huge quaternion", node(rotation=[3e38, 3e38, 3e38, 3e38]))
    g("scale 0 0 0", node(scale=[0, 0, 0]))
    g("scale 1e-30", node(scale=[1e-30, 1e-30, 1e-30]))
    g("translation 1e38", node(translation=[3e38, 3e38, 3e38]))
    g("node cycle", node(children=[0]))
    g("node child 99", node(children=[99]))
    g("two parents", lambda d, _: d.update(
        nodes=[{"children": [2]}, {"children": [2]}, {"mesh": 0}], scenes=[{"nodes": [0, 1]}]))
    g("deep hierarchy 100000", lambda d, _: d.update(
        nodes=[{"children": [i + 1]} for i in range(99_999)] + [{"mesh": 0}]))
    g("instances 100000", lambda d, _: d.update(
        nodes=[{"mesh": 0, "translation": [i * 0.01, 0, 0]} for i in range(100_000)],
        scenes=[{"nodes": list(range(100_000))}]))
    g("scene 5", lambda d, _: d.update(scene=5))
    g("scene node 99", lambda d, _: d.update(scenes=[{"nodes": [99]}]))
    g("no scenes", lambda d, _: (d.pop("scene"), d.pop("scenes")))
    g("mesh 99", node(mesh=99))
    g("no primitives", lambda d, _: d["meshes"][0].update(primitives=[]))
    g("no position", lambda d, _: d["meshes"][0]["primitives"][0].update(attributes={}))
    for mode in [0, 1, 5, 6, 7, -1]:
        g(f"mode {mode}", lambda d, _, m=mode: d["meshes"][0]["primitives"][0].update(mode=m))
    g("material 99", lambda d, _: d["meshes"][0]["primitives"][0].update(material=99))
    g("material ior 0", lambda d, _: (
        d["meshes"][0]["primitives"][0].update(material=0),
        d.update(materials=[{"extensions": {"KHR_materials_ior": {"ior": 0},
                                            "KHR_materials_transmission": {"transmissionFactor": 1}}}])))
    g("material ior 1e39", lambda d, _: json.dumps(embed(d, _)).replace(
        '"indices": 1}', '"indices": 1, "material": 0}').replace(
        '"asset"', '"materials": [{"extensions": {"KHR_materials_ior": {"ior": 1e39}, '
        '"KHR_materials_transmission": {"transmissionFactor": 1}}}], "asset"'))
    g("base colour negative", lambda d, _: (
        d["meshes"][0]["primitives"][0].update(material=0),
        d.update(materials=[{"pbrMetallicRoughness": {"baseColorFactor": [-5, 1e30, 0, 1]}}])))
    g("draco required", lambda d, _: d.update(extensionsRequired=["KHR_draco_mesh_compression"]))
    g("version 3.0", lambda d, _: d["asset"].update(version="3.0"))
    g("empty object", lambda d, _: "{}")
    g("json null", lambda d, _: "null")
    g("json deep", lambda d, _: "[" * 100_000 + "]" * 100_000)
    g("json truncated", lambda d, _: json.dumps(embed(d, _))[:200])
    g("json not utf-8", lambda d, _: b'{"asset": {"version": "\xff"}}')

    doc, data = gltf_base()
    ok = glb(doc, data)
    out.append(("glb valid", "m.glb", ok, {}))
    out.append(("glb bad magic", "m.glb", glb(doc, data, magic=b"glTX"), {}))
    out.append(("glb version 1", "m.glb", glb(doc, data, version=1), {}))
    out.append(("glb length larger", "m.glb", glb(doc, data, total=1 << 31), {}))
    out.append(("glb length smaller", "m.glb", glb(doc, data, total=16), {}))
    out.append(("glb json chunk 2^32-16", "m.glb", glb(doc, data, json_len=0xFFFFFFF0), {}))
    out.append(("glb bin chunk 2^32-16", "m.glb", glb(doc, data, bin_len=0xFFFFFFF0), {}))
    out.append(("glb json chunk odd", "m.glb", glb(doc, data, json_len=7), {}))
    for cut in [0, 4, 12, 20, len(ok) // 2, len(ok) - 1]:
        out.append((f"glb cut at {cut}", "m.glb", ok[:cut], {}))
    return out


def mesh_cases():
    cases = []
    models = [(f"obj {n}", "m.obj", c, {"fifo.mtl": ("fifo",)}) for n, c in obj_texts()]
    models += [((n if n.startswith("glb") else f"gltf {n}"), f, c, x) for n, f, c, x in gltf_texts()]
    for name, fname, content, extra in models:
        files = dict(extra, **{fname: content, "s.toml": obj_scene(fname)})
        cases += check_and_render("meshes", name, files)
    # fit and normals on a file mesh
    tri = TRI.encode() + b"f 1 2 3\n"
    for extra in [", fit = 0", ", fit = 1e-15", ", fit = 1e15", ', normals = "flat"', ', normals = "bogus"']:
        cases.append(Case("meshes", f"obj mesh keys{extra}: check", ["scene", "check", "s.toml"],
                          {"m.obj": tri, "s.toml": obj_scene("m.obj", extra)}))
    return cases


# ---------------------------------------------------------------------------------------
# Images
# ---------------------------------------------------------------------------------------


def corrupt(data, offset, length=64):
    b = bytearray(data)
    for i in range(offset, min(offset + length, len(b))):
        b[i] ^= 0xFF
    return bytes(b)


def exr_patch_window(data, box):
    """An OpenEXR file with its dataWindow replaced by box (xmin, ymin, xmax, ymax)."""
    key = b"dataWindow\0box2i\0"
    at = data.find(key)
    if at < 0:
        return None
    at += len(key) + 4
    return data[:at] + struct.pack("<4i", *box) + data[at + 16:]


def jpeg_patch_size(data, width, height):
    for marker in (b"\xff\xc0", b"\xff\xc2", b"\xff\xc1"):
        at = data.find(marker)
        if at >= 0:
            return data[:at + 5] + struct.pack(">HH", height, width) + data[at + 9:]
    return None


def image_variants(bases):
    """(name, file name, bytes) of hostile images made from valid base files."""
    out = []
    rng = random.Random(3)
    for ext, data in bases.items():
        fname = "i." + ext.split("-")[0]
        out.append((f"{ext} valid", fname, data))
        for cut in sorted({0, 4, 8, 16, 33, len(data) // 2, len(data) - 1}):
            out.append((f"{ext} cut at {cut}", fname, data[:cut]))
        for off in sorted({len(data) // 4, len(data) // 2, len(data) - 80}):
            out.append((f"{ext} corrupted at {off}", fname, corrupt(data, off)))
        junk = data[:8] + bytes(rng.randrange(256) for _ in range(4096))
        out.append((f"{ext} magic then junk", fname, junk))
    png_small = bases.get("png")
    if png_small:
        out.append(("png named .hdr", "i.hdr", png_small))
        out.append(("png named .exr", "i.exr", png_small))
        out.append(("png named .bmp", "i.bmp", png_small))
        out.append(("png without extension", "i", png_small))
    if "hdr" in bases:
        out.append(("hdr named .png", "i.png", bases["hdr"]))
    for w, h in [(0x7FFFFFFF, 0x7FFFFFFF), (0, 0), (65535, 65535), (1 << 24, 1)]:
        ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
        out.append((f"png header {w}x{h}", "i.png",
                    b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr)
                    + png_chunk(b"IDAT", zlib.compress(b"\0" * 100)) + png_chunk(b"IEND", b"")))
    out.append(("png bomb 16384x8192", "i.png", png_bomb(16384, 8192)))
    out.append(("png bomb 16384x16384", "i.png", png_bomb(16384, 16384)))
    out.append(("png 1x1", "i.png", png(1, 1, [b"\x10\x20\x30"])))
    out.append(("png 3x1", "i.png", png(3, 1, [b"\x10\x20\x30" * 3])))
    out.append(("png 16-bit grey alpha", "i.png", png(2, 1, [b"\x00\x01" * 4], color_type=4, bit_depth=16)))
    out.append(("png palette without PLTE", "i.png", png(2, 1, [b"\x00\x01"], color_type=3)))
    out.append(("png bad colour type", "i.png", png(2, 1, [b"\0" * 6], color_type=7)))
    out.append(("png bad crc", "i.png", corrupt(gradient_png(8, 4), 29, 1)))
    out.append(("png huge chunk length", "i.png",
                b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 8, 4, 8, 2, 0, 0, 0))
                + struct.pack(">I", 0x7FFFFFFF) + b"tEXt" + b"a" * 64))
    for size in ["-Y 1000000 +X 1000000", "-Y 0 +X 0", "+X 4 -Y 2", "-Y -5 +X 4", "-Y 99999999999999999999 +X 1",
                 "-Y 2 +X 4 extra", ""]:
        out.append((f"hdr header {size!r}", "i.hdr", hdr(4, 2, header_size=size)))
    out.append(("hdr exponent 255", "i.hdr", hdr(4, 2, pixel=(255, 255, 255, 255))))
    out.append(("hdr bad format", "i.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 2 +X 4\n" + b"\x80" * 32))
    out.append(("hdr rle run past row", "i.hdr",
                b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 16\n" + (b"\x02\x02\x00\x10" + b"\xff\x01" * 40) * 2))
    out.append(("hdr 10 MB header line", "i.hdr", b"#?RADIANCE\n" + b"X" * 10_000_000 + b"\n\n-Y 2 +X 4\n"))
    if "exr" in bases:
        for box in [(0, 0, 0x7FFFFFFE, 0x7FFFFFFE), (0, 0, -5, -5), (-0x7FFFFFFF, -0x7FFFFFFF, 0x7FFFFFFE, 0x7FFFFFFE),
                    (0, 0, 65535, 65535), (0, 0, 0, 0)]:
            patched = exr_patch_window(bases["exr"], box)
            if patched:
                out.append((f"exr data window {box}", "i.exr", patched))
    if "jpg" in bases:
        for w, h in [(65535, 65535), (0, 0), (65535, 1)]:
            patched = jpeg_patch_size(bases["jpg"], w, h)
            if patched:
                out.append((f"jpg header {w}x{h}", "i.jpg", patched))
    return out


def image_cases(bases):
    cases = []
    for name, fname, content in image_variants(bases):
        files = {fname: content}
        cases.append(Case("images", f"{name}: convert", ["convert", fname, "out.png", "--size", "8x4", "-q"],
                          files, old=["out.png"]))
        cases.append(Case("images", f"{name}: diff", ["diff", fname, fname, "-o", "heat.png"],
                          files, old=["heat.png"]))
        cases.append(Case("images", f"{name}: environment", ["render", "s.toml", "--size", "16x9", "-o", "out.png"],
                          dict(files, **{"s.toml": env_scene(fname)}), old=["out.png"]))
        cases.append(Case("images", f"{name}: sphere map", ["scene", "check", "s.toml"],
                          dict(files, **{"s.toml": sphere_map_scene(fname)})))
    # seeded random byte changes of each valid file (a small fuzz), converted
    rng = random.Random(4)
    for ext, data in bases.items():
        for k in range(20):
            b = bytearray(data)
            for _ in range(rng.randint(1, 8)):
                b[rng.randrange(8, len(b))] = rng.randrange(256)
            fname = "i." + ext.split("-")[0]
            cases.append(Case("images", f"{ext} mutation {k}: convert", ["convert", fname, "out.png", "--size", "8x4", "-q"],
                              {fname: bytes(b)}, old=["out.png"]))
    # cube-face folders
    face = gradient_png(8, 8)
    names = ["px", "nx", "py", "ny", "pz", "nz"]
    folders = {
        "faces missing one": {f"f/{n}.png": face for n in names[:5]},
        "faces of two sizes": dict({f"f/{n}.png": face for n in names}, **{"f/nz.png": gradient_png(4, 4)}),
        "faces named twice": dict({f"f/{n}.png": face for n in names}, **{"f/posx.png": face}),
        "faces one corrupt": dict({f"f/{n}.png": face for n in names}, **{"f/py.png": face[:40]}),
        "faces not square": {f"f/{n}.png": gradient_png(8, 4) for n in names},
        "faces one a folder": dict({f"f/{n}.png": face for n in names[:5]}, **{"f/nz.png": ("dir",)}),
        "faces one a fifo": dict({f"f/{n}.png": face for n in names[:5]}, **{"f/nz.png": ("fifo",)}),
        "faces empty folder": {"f/": ("dir",)},
    }
    for name, files in folders.items():
        cases.append(Case("images", f"{name}: convert", ["convert", "f", "out.hdr", "-q"], files, old=["out.hdr"]))
        cases.append(Case("images", f"{name}: environment", ["scene", "check", "s.toml"],
                          dict(files, **{"s.toml": b'[environment]\nfile = "f"\n'})))
    return cases


def make_bases(binary, work):
    """Valid base images: PNG and .hdr written here, JPEG and OpenEXR by the binary."""
    bases = {"png": gradient_png(64, 32), "hdr": hdr(64, 32)}
    work.mkdir(parents=True, exist_ok=True)
    (work / "base.png").write_bytes(bases["png"])
    for ext in ["jpg", "exr"]:
        target = work / f"base.{ext}"
        subprocess.run([binary, "convert", "base.png", target.name, "-q"], cwd=work,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)
        if target.exists():
            bases[ext] = target.read_bytes()
    # the project's own small OpenEXR files, when the checkout has them: other compressions
    for name, path in [("exr-zip", "data/hdri/studio_512x256_zip.exr"),
                       ("exr-dwab", "data/hdri/studio_512x256_dwab.exr"),
                       ("exr-cube", "data/openexr_envmaps/OrientationCube.exr")]:
        if (REPO / path).exists():
            bases[name] = (REPO / path).read_bytes()
    return bases


# ---------------------------------------------------------------------------------------
# Command lines
# ---------------------------------------------------------------------------------------


def cli_cases():
    c = []
    base = {"s.toml": SMALL_SCENE, "env.png": gradient_png(64, 32), "env.hdr": hdr(64, 32),
            "bad.toml": b"[camera\n"}

    def case(name, args, files=None, old=(), **kw):
        c.append(Case("cli", name, args, dict(base, **(files or {})), list(old), **kw))

    render = ["render", "s.toml", "-o", "out.png"]
    for size in ["0x0", "0x10", "10x0", "-1x10", "16385x1", "100000x100000", "99999999999999999999x1",
                 "3x", "x3", "", "10\u00d710", "8192x8193", "1x1", "16384x1", "a" * 100_000]:
        case(f"render --size {size[:20]!r}", render + ["--size", size], old=["out.png"])
    for threads in ["0", "1025", "-1", "99999999999999999999", "1"]:
        case(f"--threads {threads}", ["--threads", threads] + render + ["--size", "16x9"], old=["out.png"])
    small = render + ["--size", "16x9"]
    for flag, values in {
        "--mirror-depth": ["256", "-1", "255", "4294967296"],
        "--mirrors": ["bogus", ""],
        "--envmap-interp": ["bogus"],
        "--projection": ["bogus", "sphere", "paraboloid"],
        "--projection-size": ["0", "1", "100000", "4294967296", "-3"],
        "--ior": ["nan", "inf", "-1", "0", "0.5", "1e30", "diamnod", "", "1e-45"],
        "--turntable": ["0", "-1", "4294967296"],
        "--delay": ["0", "4294967296", "-1"],
        "--tonemap": ["bogus", "", "agx", "pbr-neutral"],
        "--exposure": ["nan", "inf", "65", "-1e30", "64"],
        "--msaa": ["0", "3", "16", "-4", "4x", "8", ""],
    }.items():
        for v in values:
            case(f"render {flag} {v!r}", small + [flag, v], old=["out.png"])
    tt = ["render", "s.toml", "--size", "8x4", "--turntable", "1000000"]
    for frames in ["5..3", "0..0", "..=18446744073709551615", "abc", "999999..1000000", "1000000..", "..1",
                   "2..=1", "-1..2"]:
        case(f"render --frames {frames!r}", tt + ["--frames", frames, "-o", "frames"],
             {"frames/frame_0000.png": OLD}, old=[])
    case("render --frames without --turntable", small + ["--frames", "0..1"], old=["out.png"])
    case("render gif delay 655360", ["render", "s.toml", "--size", "8x4", "--turntable", "2",
                                     "--delay", "655360", "-o", "anim.gif"], old=["anim.gif"])
    case("render turntable onto a file", ["render", "s.toml", "--size", "8x4", "--turntable", "2",
                                          "-o", "file.png"], old=["file.png"])
    # outputs: folders, devices, links, existing files, missing folders, odd names
    outs = {
        "onto a folder": (".", {}, True),
        "onto /dev/null": ("/dev/null", {}, True),
        "onto /dev/full": ("/dev/full", {}, True),
        "onto a link to /dev/null": ("null.png", {"null.png": ("link", "/dev/null")}, True),
        "onto a fifo": ("fifo.png", {"fifo.png": ("fifo",)}, True),
        "onto a link to a folder": ("d.png", {"d.png": ("link", "sub"), "sub/": ("dir",)}, True),
        "onto a symlink loop": ("loop.png", {"loop.png": ("link", "loop.png")}, True),
        "onto a link to a file": ("l.png", {"l.png": ("link", "sub/t.png"), "sub/t.png": OLD}, False),
        "onto a dangling link": ("l.png", {"l.png": ("link", "sub/new.png"), "sub/": ("dir",)}, False),
        "into a missing folder": ("nope/out.png", {}, True),
        "under a file": ("s.toml/out.png", {}, True),
        "unknown extension": ("out.txt", {}, True),
        "no extension": ("out", {}, True),
        "upper-case extension": ("OUT.PNG", {}, False),
        "255-byte name": ("a" * 251 + ".png", {}, False),
        "300-byte name": ("a" * 296 + ".png", {}, True),
        "empty name": ("", {}, True),
        "control characters": ("\x1b[2J\x07.png", {}, False),
        "invalid utf-8": (b"\xff\xfe.png", {}, False),
    }
    for name, (target, files, fails) in outs.items():
        for cmd in (["render", "s.toml", "--size", "16x9"], ["trace", "s.toml", "--size", "16x9", "-q"],
                    ["convert", "env.hdr", "--size", "8x4", "-q"], ["diff", "env.png", "env.png"],
                    ["bake", "s.toml", "--at", "0,1,0", "--face-size", "4", "--to", "hcross"]):
            args = cmd[:]
            if cmd[0] == "convert":
                args.append(target)
            else:
                args += ["-o", target]
            # convert writes the six faces into a folder (or a new name without an extension)
            folder_ok = cmd[0] == "convert" and name in ("onto a folder", "onto a link to a folder", "no extension")
            case(f"{cmd[0]} {name}", args, files, must_fail=fails and not folder_ok)
    # existing outputs and failing runs: old files stay
    for cmd, outputs in [
        (["render", "bad.toml", "-o", "out.png", "--buffers", "buf", "--passes", "pass"],
         ["out.png", "buf/depth.png", "pass/00-colour.png"]),
        (["render", "s.toml", "--size", "16x9", "-o", "out.png", "--buffers", "out.png"], ["out.png"]),
        (["render", "s.toml", "--size", "16x9", "-o", "out.png", "--passes", "/dev/null"], ["out.png"]),
        (["render", "s.toml", "--size", "16x9", "-o", "out.png", "--buffers", "s.toml"], ["out.png"]),
        (["compare", "bad.toml", "-o", "cmp"], ["cmp/raster.png", "cmp/trace.png", "cmp/report.txt"]),
        (["compare", "s.toml", "--size", "16x9", "-q", "-o", "s.toml"], []),
        (["compare", "s.toml", "--size", "16x9", "-q", "-o", "/dev/null"], []),
        (["convert", "missing.hdr", "faces", "--to", "faces"], ["faces/px.png", "faces/nz.png"]),
        (["convert", "env.hdr", "s.toml", "--to", "faces"], []),
        (["convert", "env.hdr", "faces", "--to", "faces", "--face-format", "bmp"], ["faces/px.png"]),
        (["bake", "bad.toml", "-o", "cube", "--at", "0,1,0"], ["cube/px.png"]),
        (["trace", "bad.toml", "-o", "out.exr"], ["out.exr"]),
        (["diff", "env.png", "env.hdr", "-o", "heat.png"], ["heat.png"]),
    ]:
        case(" ".join(cmd), cmd, old=outputs)
    # trace, compare, diff, convert, bake, bench flags
    for flag, values in {
        "--spp": ["0", "4294967296", "-1", "65536"],
        "--max-depth": ["65", "1000000", "-1"],
    }.items():
        for v in values:
            case(f"trace {flag} {v}", ["trace", "s.toml", "--size", "1x1", "-q", flag, v, "-o", "t.png"], old=["t.png"])
    case("trace -o .gif", ["trace", "s.toml", "--size", "4x4", "-q", "-o", "t.gif"], old=["t.gif"])
    for flag, values in {"--threshold": ["nan", "-1", "2", "inf"], "--scale": ["0", "-1", "nan", "1e-45"],
                         "--envmap-filter": ["bogus"], "--max-depth": ["1000000"], "--size": ["0x0", "16385x1"]}.items():
        for v in values:
            case(f"compare {flag} {v}", ["compare", "s.toml", "--size", "16x9", "-q", flag, v, "-o", "cmp"],
                 old=["cmp/report.txt"])
            if flag in ("--threshold", "--scale"):
                case(f"diff {flag} {v}", ["diff", "env.png", "env.png", flag, v, "-o", "heat.png"], old=["heat.png"])
    diff_inputs = {
        "a missing file": ("missing.png", {}),
        "a folder": (".", {}),
        "/dev/zero": ("/dev/zero", {}),
        "a fifo": ("fifo.png", {"fifo.png": ("fifo",)}),
        "a link to /dev/zero": ("z.png", {"z.png": ("link", "/dev/zero")}),
        "another size": ("small.png", {"small.png": gradient_png(8, 4)}),
        "a scene file": ("s.toml", {}),
    }
    for name, (path, files) in diff_inputs.items():
        case(f"diff against {name}", ["diff", "env.png", path, "-o", "heat.png"], files, old=["heat.png"])
        case(f"convert from {name}", ["convert", path, "out.png", "-q"], files, old=["out.png"])
        case(f"render scene {name}", ["render", path, "--size", "8x4", "-o", "out.png"], files, old=["out.png"])
    conv = ["convert", "env.hdr", "out.hdr", "-q"]
    for flag, values in {
        "--from": ["bogus", "faces", "hcross", "sphere"], "--to": ["bogus"],
        "--size": ["0", "0x0", "1x1", "100000x50000", "4294967296x1", "-1x1", "8"],
        "--exposure": ["nan", "inf", "1e30", "-1e30", "-inf"],
        "--view": ["0,0,0", "nan,0,0", "1,2", "a,b,c", "1e39,0,0", "0,1,0", "1,2,3,4"],
        "--filter": ["bogus"], "--face-names": ["bogus"], "--face-format": ["bmp", "", "gif"],
    }.items():
        for v in values:
            case(f"convert {flag} {v!r}", conv + [flag, v], old=["out.hdr"])
    # The smallest image of each layout (--size is the image written).
    for to, size in [("sphere", "1x1"), ("octahedral", "1x1"), ("paraboloid", "2x1"), ("vcross", "3x4"),
                     ("vstrip", "1x6"), ("faces", "1x1")]:
        case(f"convert --to {to} --size {size}", ["convert", "env.hdr", f"o-{to}" + ("" if to == "faces" else ".exr"),
                                                   "--to", to, "--size", size, "-q"])
    case("convert onto its input", ["convert", "env.png", "env.png", "-q"])
    bake = ["bake", "s.toml", "-o", "cube.hdr", "--to", "hcross"]
    for flag, values in {
        "--at": ["nan,0,0", "1e16,0,0", "1,2", "", "inf,inf,inf"],
        "--face-size": ["0", "1", "8193", "4294967296", "-1"],
        "--size": ["4"],
        "--object": ["nonexistent", "", "ball", "\x1b[31m"],
        "--to": ["bogus"],
    }.items():
        for v in values:
            case(f"bake {flag} {v!r}", bake + [flag, v] + ([] if flag in ("--at", "--object") else ["--at", "0,1,0"]),
                 old=["cube.hdr"])
    case("bake --at and --object", bake + ["--at", "0,1,0", "--object", "ball"], old=["cube.hdr"])
    case("bake without -o", ["bake", "s.toml", "--at", "0,1,0"])
    case("bake object of two", ["bake", "two.toml", "-o", "c.hdr", "--face-size", "4", "--object", "x"],
         {"two.toml": b'[[object]]\nname = "x"\nmesh = { primitive = "box" }\n' * 2})
    bench = ["bench", "s.toml", "--size", "4x4"]
    for flag, values in {"--frame-count": ["0", "4294967295", "-1"], "--frames": ["1"],
                         "--warmup": ["4294967296"]}.items():
        for v in values:
            case(f"bench {flag} {v}",
                 bench + [flag, v] + (["--frame-count", "1"] if flag == "--warmup" else ["--warmup", "0"]))
    # stdout and stderr
    case("print-default > /dev/full", ["scene", "--print-default"], stdout="full", must_fail=True)
    case("print-default | closed", ["scene", "--print-default"], stdout="closed")
    case("scene check > /dev/full", ["scene", "check", "s.toml"], stdout="full", must_fail=True)
    case("scene check | closed", ["scene", "check", "s.toml"], stdout="closed")
    case("diff > /dev/full", ["diff", "env.png", "env.png"], stdout="full", must_fail=True)
    case("diff | closed", ["diff", "env.png", "env.png"], stdout="closed")
    case("bench > /dev/full", bench + ["--frame-count", "1", "--warmup", "0"], stdout="full", must_fail=True)
    case("bench | closed", bench + ["--frame-count", "1", "--warmup", "0"], stdout="closed")
    case("convert > /dev/full", ["convert", "env.hdr", "o.png", "--size", "4x2"], stdout="full", must_fail=True)
    case("convert | closed", ["convert", "env.hdr", "o.png", "--size", "4x2"], stdout="closed")
    case("render > /dev/full", small, stdout="full")
    case("--help > /dev/full", ["--help"], stdout="full", must_fail=True)
    case("--help | closed", ["--help"], stdout="closed")
    case("bad scene 2> /dev/full", ["render", "bad.toml", "-o", "out.png"], old=["out.png"], stderr="full")
    case("bad scene >&2 /dev/full both", ["scene", "check", "bad.toml"], stdout="full", stderr="full")
    case("bad flag 2> /dev/full", ["render", "--size", "0x0"], stderr="full")
    case("usage error | closed", ["render", "--bogus"], stdout="closed")
    # the command line itself
    for name, args in {
        "no subcommand": [], "unknown subcommand": ["frobnicate"], "unknown flag": ["render", "--bogus"],
        "--threads 0 first": ["--threads", "0", "scene", "check", "s.toml"],
        "view without a display": ["view", "s.toml"], "view --size 0x0": ["view", "--size", "0x0"],
        "scene check missing": ["scene", "check", "missing.toml"],
        "scene check a folder": ["scene", "check", "."],
        "scene check /dev/zero": ["scene", "check", "/dev/zero"],
        "scene check a 5000-byte path": ["scene", "check", "d/" * 2500 + "s.toml"],
        "scene check invalid utf-8 path": ["scene", "check", b"\xff\xfe.toml"],
        "scene check control path": ["scene", "check", "\x1b[2J\x1b[31m.toml"],
        "scene with two files": ["scene", "check", "s.toml", "s.toml"],
        "render two scenes": ["render", "s.toml", "s.toml"],
        "size 100 kB argument": ["render", "s.toml", "--size", "9" * 100_000],
    }.items():
        case(name, args)
    return c


# ---------------------------------------------------------------------------------------
# Running and classifying
# ---------------------------------------------------------------------------------------


def limit_address_space():
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


def materialize(folder, files, old):
    for rel, content in files.items():
        path = folder / rel
        if rel.endswith("/"):
            path.mkdir(parents=True, exist_ok=True)
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        elif content[0] == "link":
            os.symlink(content[1], path)
        elif content[0] == "dir":
            path.mkdir(exist_ok=True)
        elif content[0] == "fifo":
            os.mkfifo(path)
    for rel in old:
        path = folder / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(OLD)


def snapshot(folder):
    """Every entry under folder: its kind and, for a file, a hash of its bytes."""
    seen = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in dirnames + filenames:
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, folder)
            st = os.lstat(path)
            if os.path.islink(path):
                seen[rel] = ("link", os.readlink(path))
            elif os.path.isdir(path):
                seen[rel] = ("dir",)
            elif os.path.isfile(path):
                with open(path, "rb") as f:
                    seen[rel] = ("file", hashlib.sha1(f.read()).hexdigest(), st.st_mode & 0o7777)
            else:
                seen[rel] = ("other", st.st_mode)
    return seen


def complete(path):
    """Whether an output file is whole: a PNG ends with its IEND chunk, anything else is
    not empty."""
    if path.is_dir():
        return True
    data = path.read_bytes()
    if data.startswith(b"\x89PNG"):
        return data.endswith(b"IEND\xaeB`\x82")
    return len(data) > 0


def to_arg(a):
    return os.fsdecode(a) if isinstance(a, bytes) else a


def run_case(case, root, binary, index, timeout):
    folder = root / case.family / f"{index:04d}"
    folder.mkdir(parents=True)
    materialize(folder, case.files, case.old)
    before = snapshot(folder)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["NO_COLOR"] = "1"
    closers = []
    stdout = subprocess.PIPE
    if case.stdout == "full":
        stdout = open("/dev/full", "wb")
        closers.append(stdout)
    elif case.stdout == "closed":
        r, w = os.pipe()
        os.close(r)
        stdout = w
        closers.append(w)
    stderr = subprocess.PIPE
    if case.stderr == "full":
        stderr = open("/dev/full", "wb")
        closers.append(stderr)
    start = time.monotonic()
    timed_out = False
    proc = subprocess.Popen(
        [str(binary)] + [a if isinstance(a, bytes) else a for a in case.args],
        cwd=folder, stdin=subprocess.DEVNULL, stdout=stdout, stderr=stderr, env=env,
        preexec_fn=limit_address_space, start_new_session=True,
    )
    for f in closers:
        if isinstance(f, int):
            os.close(f)
        else:
            f.close()
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        os.killpg(proc.pid, signal.SIGKILL)
        _, err = proc.communicate()
    seconds = time.monotonic() - start
    err = (err or b"").decode("utf-8", "replace")
    after = snapshot(folder)
    changed = sorted(k for k in before if after.get(k) != before[k])
    new = sorted(k for k in after if k not in before)
    temps = sorted(k for k in after if os.path.basename(k).startswith(".") and k.endswith(".tmp"))
    rc = proc.returncode
    detail = ""
    if timed_out:
        kind = "TIMEOUT"
    elif rc < 0:
        kind = "ABORT"
        detail = signal.Signals(-rc).name
        if "memory allocation" in err:
            detail += " (memory allocation failed)"
    elif rc == 101 or "panicked" in err:
        kind = "PANIC"
    elif rc != 0:
        if changed:
            kind, detail = "OLD FILE DESTROYED", ", ".join(changed)
        elif new and not (case.stdout != "pipe" and "standard output" in err and not temps
                          and all(complete(folder / k) for k in new)):
            # (Outputs are committed before the report line: one that cannot be printed
            # fails the run but leaves the complete files it wrote.)
            kind, detail = "PARTIAL OUTPUT", ", ".join(new)
        elif rc in (1, 2) and (err.strip() or case.stderr == "full"):
            kind = "error"
        else:
            kind = "NO MESSAGE"
            detail = f"exit {rc}"
    elif temps:
        kind, detail = "PARTIAL OUTPUT", ", ".join(temps)
    elif case.must_fail:
        kind = "UNEXPECTED OK"
    else:
        kind = "ok"
    if kind != "ok" and kind != "error" and not detail:
        detail = f"exit {rc}"
    return {"case": case, "kind": kind, "rc": rc, "seconds": seconds, "stderr": err,
            "detail": detail, "folder": folder}


def shown(args):
    out = []
    for a in args:
        a = to_arg(a)
        if len(a) > 40:
            a = a[:37] + "..."
        a = a.encode("unicode_escape").decode() if not a.isprintable() else a
        out.append(a if a and " " not in a else repr(a))
    return " ".join(out)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--binary", default=str(REPO / "target/release/speculum"),
                   help="the speculum binary (default: target/release/speculum)")
    p.add_argument("--only", choices=FAMILIES, action="append", help="run only this family (repeatable)")
    p.add_argument("--filter", default="", help="run only cases whose name contains this text")
    p.add_argument("--keep", action="store_true",
                   help="keep the temporary folder (with results.tsv, one line a run) and print its path")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="runs at once (default: all cores)")
    p.add_argument("--timeout", type=float, default=TIMEOUT_S, help="seconds per run (default: 20)")
    args = p.parse_args()
    binary = Path(args.binary).resolve()
    if not os.access(binary, os.X_OK):
        sys.exit(f"hostile-sweep: no executable at {binary}; run `cargo build --release` or pass --binary")
    root = Path(tempfile.mkdtemp(prefix="speculum-sweep-"))
    try:
        families = args.only or FAMILIES
        cases = []
        if "scenes" in families:
            cases += scene_cases()
        if "budget" in families:
            cases += budget_cases()
        if "meshes" in families:
            cases += mesh_cases()
        if "images" in families:
            cases += image_cases(make_bases(binary, root / "bases"))
        if "cli" in families:
            cases += cli_cases()
        cases = [c for c in cases if args.filter in c.name]
        print(f"{len(cases)} runs of {binary} ({args.jobs} at once, {args.timeout:g} s each, "
              f"{ADDRESS_SPACE >> 30} GiB address space)", flush=True)
        start = time.monotonic()
        results = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
            futures = [pool.submit(run_case, c, root, binary, i, args.timeout) for i, c in enumerate(cases)]
            for n, f in enumerate(concurrent.futures.as_completed(futures), 1):
                results.append(f.result())
                if n % 50 == 0:
                    print(f"  {n}/{len(cases)} done", flush=True)
        report(results, families, time.monotonic() - start)
        with open(root / "results.tsv", "w", encoding="utf-8") as f:
            for r in sorted(results, key=lambda r: str(r["folder"])):
                first = r["stderr"].strip().splitlines()[:1]
                f.write(f"{r['folder'].relative_to(root)}\t{r['kind']}\t{r['rc']}\t{r['seconds']:.2f}\t"
                        f"{r['case'].name}\t{shown(r['case'].args)}\t{first[0][:200] if first else ''}\n")
        bad = [r for r in results if r["kind"] in BAD]
    finally:
        if args.keep:
            print(f"inputs and outputs kept in {root}")
        else:
            shutil.rmtree(root, ignore_errors=True)
    sys.exit(1 if bad else 0)


def report(results, families, seconds):
    width = max(len(k) for k in CLASSES)
    print()
    print(f"{'class':<{width}} " + " ".join(f"{f:>7}" for f in families) + "    total")
    for kind in CLASSES:
        counts = [sum(1 for r in results if r["kind"] == kind and r["case"].family == f) for f in families]
        print(f"{kind:<{width}} " + " ".join(f"{n:>7}" for n in counts) + f" {sum(counts):>8}")
    print(f"{'runs':<{width}} " + " ".join(
        f"{sum(1 for r in results if r['case'].family == f):>7}" for f in families) + f" {len(results):>8}")
    slow = sorted(results, key=lambda r: -r["seconds"])[:5]
    print(f"\n{seconds:.0f} s in all; slowest: " + ", ".join(
        f"{r['case'].family}/{r['case'].name} {r['seconds']:.1f} s" for r in slow))
    bad = sorted((r for r in results if r["kind"] in BAD), key=lambda r: (r["kind"], r["case"].family, r["case"].name))
    for r in bad:
        c = r["case"]
        line = next((l for l in r["stderr"].splitlines() if "panicked" in l or "error" in l),
                    r["stderr"].strip().splitlines()[0] if r["stderr"].strip() else "")
        print(f"\n{r['kind']}: {c.family}/{c.name} ({r['detail']}, {r['seconds']:.1f} s, in {r['folder']})")
        print(f"  speculum {shown(c.args)}" + {"full": " > /dev/full", "closed": " | (closed)"}.get(c.stdout, "")
              + (" 2> /dev/full" if c.stderr == "full" else ""))
        if line:
            print(f"  {line[:300]}")
    print("\n" + ("no bad runs" if not bad else f"{len(bad)} bad runs"))


if __name__ == "__main__":
    main()
