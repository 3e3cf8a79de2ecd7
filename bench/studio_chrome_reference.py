#!/usr/bin/env python3
"""llvmpipe reference of the `studio-chrome` benchmark scene: the geometry of `envsphere`
(docs/bench-scenes.md, scenes a-c: the 128 x 64 chrome UV sphere of radius 1 at the origin,
R = reflect(I, N) per pixel, the cube-map sky behind it, the same camera) under the studio
HDRI `data/hdri/studio.hdr`, held as a float cube map with its full mip chain and sampled
trilinear (GL_LINEAR_MIPMAP_LINEAR, seamless) by the sphere and the sky alike. speculum
renders the same frame from `scenes/bench/studio-chrome.toml`.

The cube's faces come from speculum itself (`speculum convert --to vstrip`), so both renderers
start from the same level-0 texels; the mip levels are GL's own (glGenerateMipmap). The frame
is an RGBA16F colour buffer, so the HDRI's highlights are kept as speculum's f32 framebuffer
keeps them; `--save` encodes it to sRGB 8-bit, clamped, as speculum writes a PNG.

speculum filters anisotropically (up to 16 lookups) wherever the footprint is stretched;
`--anisotropy 16` asks llvmpipe for the same. Mesa 22.3's llvmpipe then writes wrong texels
(white or black dots) along the cube-face seams on the sphere, about 0.1% of the pixels: time
it, but compare images at `--anisotropy 1`.

Usage (after ../shared/bench/setup.sh and cargo build --release):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/studio_chrome_reference.py \
        --bench-dir ../shared/bench --frames 20 [--anisotropy 16] [--msaa 4] [--save out.png]
With --msaa N the frame is drawn into an N-times multisampled RGBA16F framebuffer and resolved
(glBlitFramebuffer) into the single-sampled one inside the timed frame.
Prints what llvmpipe offers for anisotropic filtering, then min / median / max ms per frame
(draw [+ resolve] + glFinish; the upload and the mip generation are not timed), the last line
`median_ms=...`.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile

from gl_common import add_frame_options, float_fbo, msaa_fbo, resolve, srgb8, time_frames

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

# GL 4.6 core / ARB_texture_filter_anisotropic / EXT_texture_filter_anisotropic share these
# enums (PyOpenGL's 4.5 namespace may lack the core names).
GL_TEXTURE_MAX_ANISOTROPY = 0x84FE
GL_MAX_TEXTURE_MAX_ANISOTROPY = 0x84FF
ANISOTROPY_EXTENSIONS = ("GL_ARB_texture_filter_anisotropic", "GL_EXT_texture_filter_anisotropic")


def read_rgbe(path, np):
    """Decodes a Radiance RGBE file (`-Y H +X W` scanlines, flat or new-style run-length
    encoded; Greg Ward, "Real Pixels", Graphics Gems II, and the Radiance file format notes)
    into float32 [H, W, 3], row 0 at the top. Texel value m * 2^(e - 136), 0 where e = 0: the
    decoding of the `image` crate speculum reads and writes `.hdr` with, so the values are
    bit for bit the ones speculum holds."""
    with open(path, "rb") as fh:
        data = fh.read()
    pos = 0
    fmt = None
    while True:  # header lines up to the first empty one
        end = data.find(b"\n", pos)
        if end < 0:
            raise SystemExit("%s: no end of the Radiance header (is it a .hdr file?)" % path)
        line = data[pos:end].strip()
        pos = end + 1
        if not line:
            break
        if line.startswith(b"FORMAT="):
            fmt = line[7:]
    if fmt not in (None, b"32-bit_rle_rgbe"):
        raise SystemExit("%s: FORMAT=%s, only 32-bit_rle_rgbe is read" % (path, fmt.decode(errors="replace")))
    end = data.find(b"\n", pos)
    res = data[pos:end].split()
    pos = end + 1
    if len(res) != 4 or res[0] != b"-Y" or res[2] != b"+X":
        raise SystemExit("%s: resolution line %r, only `-Y H +X W` is read" % (path, data[pos:end]))
    h, w = int(res[1]), int(res[3])
    buf = np.frombuffer(data, np.uint8)
    out = np.empty((h, w, 4), np.uint8)
    for y in range(h):
        head = buf[pos:pos + 4]
        rle = 8 <= w < 32768 and len(head) == 4 and head[0] == 2 and head[1] == 2 and not head[2] & 0x80
        if not rle:  # flat scanline: w RGBE quadruples
            row = buf[pos:pos + 4 * w]
            if row.size != 4 * w:
                raise SystemExit("%s: truncated at scanline %d" % (path, y))
            out[y] = row.reshape(w, 4)
            pos += 4 * w
            continue
        if (int(head[2]) << 8 | int(head[3])) != w:
            raise SystemExit("%s: scanline %d says width %d, the header %d"
                             % (path, y, int(head[2]) << 8 | int(head[3]), w))
        pos += 4
        for c in range(4):  # each channel in turn: runs (count > 128) and literal spans
            x = 0
            while x < w:
                if pos >= buf.size:
                    raise SystemExit("%s: truncated at scanline %d" % (path, y))
                n = int(buf[pos])
                if n > 128:
                    n -= 128
                    if x + n > w or pos + 1 >= buf.size:
                        raise SystemExit("%s: bad run in scanline %d" % (path, y))
                    out[y, x:x + n, c] = buf[pos + 1]
                    pos += 2
                else:
                    if n == 0 or x + n > w or pos + 1 + n > buf.size:
                        raise SystemExit("%s: bad literal span in scanline %d" % (path, y))
                    out[y, x:x + n, c] = buf[pos + 1:pos + 1 + n]
                    pos += 1 + n
                x += n
    e = out[..., 3].astype(np.int32)
    rgb = np.ldexp(out[..., :3].astype(np.float32), (e - 136)[..., None])
    rgb[e == 0] = 0.0
    return rgb.astype(np.float32)


def cube_faces_from_speculum(speculum, hdri, face, np):
    """Six float32 [face, face, 3] faces in GL order (+X -X +Y -Y +Z -Z), row 0 at t = 0, by
    `speculum convert --to vstrip` (docs/conventions.md: the vstrip stacks the GL faces in
    that order, unrotated, each with row 0 at t = 0, which is the row glTexImage2D takes
    first)."""
    with tempfile.TemporaryDirectory(prefix="studio-chrome-") as tmp:
        cube = os.path.join(tmp, "cube.hdr")
        cmd = [speculum, "convert", hdri, cube, "--to", "vstrip", "--size", "%dx%d" % (face, 6 * face), "-q"]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            raise SystemExit("`%s` failed (%d): %s" % (" ".join(cmd), run.returncode, run.stderr.strip()))
        strip = read_rgbe(cube, np)
    if strip.shape[:2] != (6 * face, face):
        raise SystemExit("speculum convert wrote %dx%d, expected %dx%d"
                         % (strip.shape[1], strip.shape[0], face, 6 * face))
    return [np.ascontiguousarray(strip[k * face:(k + 1) * face]) for k in range(6)]


def anisotropy_support(GL):
    """(supported, max) of anisotropic filtering: core in GL 4.6, else one of the extensions."""
    version = GL.glGetString(GL.GL_VERSION).decode().split()[0]
    major, minor = (int(v) for v in version.split(".")[:2])
    n = GL.glGetIntegerv(GL.GL_NUM_EXTENSIONS)
    exts = {GL.glGetStringi(GL.GL_EXTENSIONS, i).decode() for i in range(n)}
    names = [e for e in ANISOTROPY_EXTENSIONS if e in exts]
    if (major, minor) < (4, 6) and not names:
        return False, 1.0, "not offered (GL %s, no %s)" % (version, " / ".join(ANISOTROPY_EXTENSIONS))
    top = float(GL.glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY))
    how = "core (GL %s)" % version if (major, minor) >= (4, 6) else ", ".join(names)
    return True, top, how


def upload_cube(GL, np, faces, anisotropy):
    """The float cube map with its full mip chain: RGBA16F level 0, glGenerateMipmap,
    trilinear and seamless, clamp to edge, on texture unit 0 where the reference's programs
    look (u_env = 0)."""
    n = faces[0].shape[0]
    levels = n.bit_length()  # log2(n) + 1 for a power of two; GL's floor(log2(n)) + 1
    tex = GL.glGenTextures(1)
    GL.glActiveTexture(GL.GL_TEXTURE0)
    GL.glBindTexture(GL.GL_TEXTURE_CUBE_MAP, tex)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    for k, f in enumerate(faces):
        GL.glTexImage2D(GL.GL_TEXTURE_CUBE_MAP_POSITIVE_X + k, 0, GL.GL_RGBA16F, n, n, 0,
                        GL.GL_RGB, GL.GL_FLOAT, f)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_BASE_LEVEL, 0)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_MAX_LEVEL, levels - 1)
    GL.glGenerateMipmap(GL.GL_TEXTURE_CUBE_MAP)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR_MIPMAP_LINEAR)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    for wrap in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T, GL.GL_TEXTURE_WRAP_R):
        GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, wrap, GL.GL_CLAMP_TO_EDGE)
    if anisotropy > 1:
        GL.glTexParameterf(GL.GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_ANISOTROPY, float(anisotropy))
    GL.glEnable(GL.GL_TEXTURE_CUBE_MAP_SEAMLESS)
    GL.glFinish()
    err = GL.glGetError()
    if err != GL.GL_NO_ERROR:
        raise SystemExit("GL error 0x%x while uploading the cube map" % err)
    return tex, levels






def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", default=os.path.join(HERE, "..", "..", "shared", "bench"))
    ap.add_argument("--speculum", default=os.path.join(REPO, "target", "release", "speculum"),
                    help="the speculum binary that converts the HDRI (default target/release/speculum)")
    ap.add_argument("--hdri", default=os.path.join(REPO, "data", "hdri", "studio.hdr"))
    ap.add_argument("--face-size", type=int, default=512, help="cube face edge in texels (default 512)")
    ap.add_argument("--anisotropy", type=float, default=1.0,
                    help="GL_TEXTURE_MAX_ANISOTROPY (default 1: off)")
    add_frame_options(ap, "also write the frame as a PNG (sRGB 8-bit, clamped, as speculum writes; "
                          "the resolved frame with --msaa)")
    args = ap.parse_args()
    if args.face_size < 1 or args.face_size > 8192:
        ap.error("--face-size must be 1..8192")
    if args.anisotropy < 1:
        ap.error("--anisotropy must be at least 1 (1 is off)")
    if args.frames < 1 or args.warmup < 0:
        ap.error("--frames must be at least 1 and --warmup at least 0")
    if args.msaa < 1:
        ap.error("--msaa must be at least 1")
    if not os.access(args.speculum, os.X_OK):
        ap.error("%s is not an executable: run `cargo build --release` or pass --speculum PATH" % args.speculum)
    sys.path.insert(0, os.path.abspath(args.bench_dir))
    import gl_reference as ref  # noqa: E402
    np = ref.np

    faces = cube_faces_from_speculum(args.speculum, args.hdri, args.face_size, np)
    r = ref.Renderer(args.width, args.height)
    GL = ref.GL
    supported, top, how = anisotropy_support(GL)
    print("anisotropic filtering: supported (%s), max %.0f" % (how, top) if supported
          else "anisotropic filtering: not supported, " + how)
    if args.anisotropy > 1 and not supported:
        raise SystemExit("--anisotropy %g asked for, but this GL offers none: run with --anisotropy 1"
                         % args.anisotropy)
    if args.anisotropy > top:
        raise SystemExit("--anisotropy %g is above this GL's maximum %.0f" % (args.anisotropy, top))
    single = float_fbo(GL, r.w, r.h)
    # begin_frame binds r.fbo: the multisampled RGBA16F one with --msaa, resolved into `single`.
    r.fbo = msaa_fbo(GL, r.w, r.h, args.msaa) if args.msaa > 1 else single
    _, levels = upload_cube(GL, np, faces, args.anisotropy)

    def frame():
        r.begin_frame()
        r.scene_sphere("envsphere")  # the sphere (reflect), then the sky at LEQUAL
        if args.msaa > 1:
            resolve(GL, r.fbo, single, r.w, r.h)

    times = time_frames(GL, frame, args.warmup, args.frames)
    if args.save:
        from PIL import Image
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, single)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 4)
        buf = GL.glReadPixels(0, 0, r.w, r.h, GL.GL_RGB, GL.GL_FLOAT)
        rgb = np.frombuffer(buf, np.float32).reshape(r.h, r.w, 3)[::-1]  # GL rows run bottom-up
        Image.fromarray(srgb8(rgb, np)).save(args.save)
    print("studio chrome %dx%d, %dx MSAA, cube %d² x %d levels RGBA16F trilinear, anisotropy %g, LP_NUM_THREADS=%s: "
          "min %.2f ms, median %.2f ms, max %.2f ms per frame"
          % (args.width, args.height, args.msaa, args.face_size, levels, args.anisotropy,
             os.environ.get("LP_NUM_THREADS", "(unset)"), min(times), statistics.median(times), max(times)))
    print("median_ms=%.3f" % statistics.median(times))


if __name__ == "__main__":
    main()
