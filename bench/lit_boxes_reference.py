#!/usr/bin/env python3
"""llvmpipe timing of the lit-geometry workload: the three Phong boxes of the benchmark's
`mirror` scene (docs/bench-scenes.md, scene d) and the cube-map sky behind them, without the
mirror and without the env-mapped sphere, drawn exactly as the reference renderer draws its
worlds. speculum renders the same frame from `scenes/bench/boxes.toml`.

Usage (after ../shared/bench/setup.sh):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/lit_boxes_reference.py \
        --bench-dir ../shared/bench --frames 20 [--msaa 4] [--save out.png]
With --msaa N the frame is drawn into an N-times multisampled RGBA8 framebuffer (the
reference's own format) and resolved into the single-sampled one inside the timed frame.
Prints min / median / max ms per frame (glFinish included), the last line `median_ms=...`.
"""
import argparse

from gl_common import kit_report, kit_reference_args, msaa_fbo, resolve, time_frames


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    args, ref = kit_reference_args(ap)
    r = ref.Renderer(args.width, args.height)
    boxes = [o for o in ref.MIRROR_OBJECTS if o[0] == "box"]
    GL = ref.GL
    single = r.fbo
    if args.msaa > 1:
        r.fbo = msaa_fbo(GL, r.w, r.h, args.msaa, GL.GL_RGBA8)  # begin_frame binds r.fbo

    def frame():
        r.begin_frame()
        view, viewproj, eye = r._camera(ref.MIRROR_CAM)
        r.draw_world(boxes, ref.np.eye(4), viewproj, eye, (0.0, 0.0, 0.0, 1.0))
        if args.msaa > 1:
            resolve(GL, r.fbo, single, r.w, r.h)

    times = time_frames(GL, frame, args.warmup, args.frames)
    kit_report(r, single, args, times, "lit boxes")


if __name__ == "__main__":
    main()
