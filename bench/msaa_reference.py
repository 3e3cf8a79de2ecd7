#!/usr/bin/env python3
"""The shared llvmpipe reference's scenes (../shared/bench/gl_reference.py: envsphere,
spheremap, refract, mirror, mirrors2) multisampled: its renderer unchanged, but drawing into an
N-times multisampled framebuffer of its own format (RGBA8 + DEPTH24_STENCIL8), resolved by
glBlitFramebuffer into its single-sampled one at the end of every frame, inside the timed
loop. speculum renders the same frames with `speculum bench --msaa N`.

Usage (after ../shared/bench/setup.sh):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/msaa_reference.py \
        --bench-dir ../shared/bench --scene envsphere --msaa 4 --frames 20 [--save DIR]
--msaa 1 is the shared reference as it is (its own framebuffer, no resolve). --save writes
<scene>.png into DIR as the shared reference does (its RGBA8 framebuffer's bytes, here the
resolved frame). Prints min / median / max ms per frame (draw + resolve + glFinish) and, for
each scene, a last line `median_ms=...`.
"""
import argparse
import os
import statistics
import sys

from gl_common import add_msaa_option, msaa_fbo, resolve, time_frames


def multisampled(ref, samples):
    """gl_reference's Renderer class, made to draw into a `samples`-times multisampled
    framebuffer and to resolve it into its own one after each frame."""

    class MsaaRenderer(ref.Renderer):
        def _make_fbo(self):
            super()._make_fbo()  # the reference's RGBA8 FBO: the resolve target
            self.resolved = self.fbo
            # begin_frame binds self.fbo: every draw lands in the multisampled one (msaa_fbo
            # refuses a count above GL_MAX_SAMPLES).
            self.fbo = msaa_fbo(ref.GL, self.w, self.h, samples, ref.GL.GL_RGBA8)

        def render(self, scene):
            super().render(scene)
            resolve(ref.GL, self.fbo, self.resolved, self.w, self.h)

        def read_rgba(self):
            drawn, self.fbo = self.fbo, self.resolved
            try:
                return super().read_rgba()
            finally:
                self.fbo = drawn

    return MsaaRenderer


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "bench"))
    ap.add_argument("--scene", default="all", help="all, or a comma list of the shared reference's scenes")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--save", metavar="DIR", help="also write <scene>.png (the resolved frame) into DIR")
    add_msaa_option(ap)
    args = ap.parse_args()
    if args.msaa < 1:
        ap.error("--msaa must be at least 1")
    if args.frames < 1 or args.warmup < 0:
        ap.error("--frames must be at least 1 and --warmup at least 0")
    sys.path.insert(0, os.path.abspath(args.bench_dir))
    import gl_reference as ref  # noqa: E402

    known = list(ref.SCENES)  # boxes is lit_boxes_reference.py's, unless the shared one has it
    scenes = known if args.scene == "all" else args.scene.split(",")
    unknown = [s for s in scenes if s not in known]
    if unknown:
        ap.error("unknown scene %s: the shared reference has %s" % (", ".join(unknown), ", ".join(known)))

    cls = ref.Renderer if args.msaa == 1 else multisampled(ref, args.msaa)
    r = cls(args.width, args.height)
    GL = ref.GL
    for s in scenes:
        times = time_frames(GL, lambda: r.render(s), args.warmup, args.frames)
        err = GL.glGetError()
        if err != GL.GL_NO_ERROR:
            raise SystemExit("GL error 0x%x while drawing %s" % (err, s))
        if args.save:
            from PIL import Image
            os.makedirs(args.save, exist_ok=True)
            Image.fromarray(r.read_rgba()).save(os.path.join(args.save, s + ".png"))
        print("%s %dx%d, %dx MSAA, LP_NUM_THREADS=%s: min %.2f ms, median %.2f ms, max %.2f ms per frame"
              % (s, args.width, args.height, args.msaa, os.environ.get("LP_NUM_THREADS", "(unset)"),
                 min(times), statistics.median(times), max(times)))
        print("median_ms=%.3f" % statistics.median(times))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
