"""What speculum's own OpenGL references share: the float framebuffer they draw into (and
its multisampled twin with the resolve blit, for `--msaa N`), the
timing loop (draw + glFinish only), and the sRGB encoding of what they save. Imported by the
scripts beside it (each puts this folder on sys.path first, as Python does for a script)."""

import time


def float_fbo(GL, w, h):
    """RGBA16F colour + DEPTH24_STENCIL8: the frame keeps values above 1, as speculum's f32
    framebuffer does, and nothing is encoded while timing."""
    fbo = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    color, ds = GL.glGenRenderbuffers(2)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, color)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA16F, w, h)
    GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, color)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, ds)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH24_STENCIL8, w, h)
    GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_STENCIL_ATTACHMENT, GL.GL_RENDERBUFFER, ds)
    status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
    if status != GL.GL_FRAMEBUFFER_COMPLETE:
        raise SystemExit("RGBA16F FBO incomplete: 0x%x" % status)
    return fbo


def time_frames(GL, frame, warmup, frames):
    """Milliseconds of each of `frames` calls of `frame()` + glFinish, after `warmup`
    untimed ones."""
    for _ in range(warmup):
        frame()
        GL.glFinish()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        frame()
        GL.glFinish()
        times.append((time.perf_counter() - t0) * 1e3)
    return times


def srgb8(linear, np):
    """Linear -> sRGB bytes (IEC 61966-2-1), clamped to [0, 1] and rounded to nearest, as
    speculum writes PNG (envmap::io::srgb::encode_u8)."""
    l = np.clip(np.nan_to_num(linear.astype(np.float64), nan=0.0), 0.0, 1.0)
    s = np.where(l <= 0.0031308, 12.92 * l, 1.055 * np.power(l, 1.0 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


def add_msaa_option(ap):
    """The `--msaa N` option every reference takes (1, the default, draws single-sampled as
    before)."""
    ap.add_argument("--msaa", type=int, default=1, metavar="N",
                    help="samples per pixel: draw into an N-times multisampled framebuffer and "
                         "resolve it every frame, inside the timed loop (default 1: no multisampling)")


def max_samples(GL):
    """GL_MAX_SAMPLES: the most samples a multisampled renderbuffer may have here."""
    return int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))


def msaa_fbo(GL, w, h, samples, color_format=None):
    """A `samples`-times multisampled colour (RGBA16F unless `color_format` says otherwise:
    the single-sampled frame's own format, so that only the sample count changes) +
    DEPTH24_STENCIL8 framebuffer, by glRenderbufferStorageMultisample. Refuses a count above
    GL_MAX_SAMPLES, and one the driver would round to another (the comparison with speculum
    needs the count asked for)."""
    top = max_samples(GL)
    if samples < 1:
        raise SystemExit("--msaa %d: the sample count must be at least 1" % samples)
    if samples > top:
        raise SystemExit("--msaa %d is above this GL's GL_MAX_SAMPLES (%d): ask for %d or fewer"
                         % (samples, top, top))
    fmt = GL.GL_RGBA16F if color_format is None else color_format
    fbo = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    color, ds = GL.glGenRenderbuffers(2)
    for rb, internal, attachment in ((color, fmt, GL.GL_COLOR_ATTACHMENT0),
                                     (ds, GL.GL_DEPTH24_STENCIL8, GL.GL_DEPTH_STENCIL_ATTACHMENT)):
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
        GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, internal, w, h)
        got = int(GL.glGetRenderbufferParameteriv(GL.GL_RENDERBUFFER, GL.GL_RENDERBUFFER_SAMPLES))
        if got != samples:
            raise SystemExit("--msaa %d: this GL made a renderbuffer of %d samples instead; "
                             "ask for a count it supports (GL_MAX_SAMPLES is %d)" % (samples, got, top))
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, rb)
    status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
    if status != GL.GL_FRAMEBUFFER_COMPLETE:
        raise SystemExit("%dx multisampled FBO incomplete: 0x%x" % (samples, status))
    return fbo


def resolve(GL, src_fbo, dst_fbo, w, h):
    """Resolves the multisampled `src_fbo` into the single-sampled `dst_fbo` of the same
    colour format (glBlitFramebuffer, GL_COLOR_BUFFER_BIT, GL_NEAREST: each pixel the mean of
    its samples, a box filter as speculum's resolve). Part of the timed frame: a multisampled
    frame is not shown or read before it."""
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, src_fbo)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, dst_fbo)
    GL.glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL.GL_COLOR_BUFFER_BIT, GL.GL_NEAREST)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, dst_fbo)


def add_frame_options(ap, save_help):
    """The options every reference that times one frame takes: the size, `--frames`,
    `--warmup`, `--save` (what it writes: `save_help`) and `--msaa`."""
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--save", help=save_help)
    add_msaa_option(ap)


def kit_reference_args(ap):
    """The options of the references drawn with the kit's renderer (`--bench-dir`, the size,
    `--frames`, `--warmup`, `--save`, `--msaa`), parsed, the kit put on sys.path; returns the
    arguments and the kit's `gl_reference` module."""
    import os
    import sys
    ap.add_argument("--bench-dir", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "bench"))
    add_frame_options(ap, "also write the frame as a PNG (linear RGBA8, as the reference does; "
                          "the resolved frame with --msaa)")
    args = ap.parse_args()
    if args.msaa < 1:
        ap.error("--msaa must be at least 1")
    sys.path.insert(0, os.path.abspath(args.bench_dir))
    import gl_reference  # noqa: E402
    return args, gl_reference


def kit_report(r, single, args, times, what):
    """Reads back the resolved frame (`single`, the kit renderer's own framebuffer) into
    `--save`, and prints `what`'s min / median / max ms per frame, the last line
    `median_ms=...`."""
    import os
    import statistics
    r.fbo = single  # read_rgba reads r.fbo: the resolved frame
    if args.save:
        from PIL import Image
        Image.fromarray(r.read_rgba()).save(args.save)
    print("%s %dx%d, %dx MSAA, LP_NUM_THREADS=%s: min %.2f ms, median %.2f ms, max %.2f ms per frame"
          % (what, args.width, args.height, args.msaa, os.environ.get("LP_NUM_THREADS", "(unset)"),
             min(times), statistics.median(times), max(times)))
    print("median_ms=%.3f" % statistics.median(times))
