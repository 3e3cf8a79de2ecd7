"""What speculum's own OpenGL references share: the float framebuffer they draw into, the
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
