#!/usr/bin/env python3
"""llvmpipe timing of the dense-geometry workload: the lit icosphere of 1,310,720 triangles of
`scenes/bench/dense.toml` (the icosahedron subdivided 8 times, radius 1.2, one Phong
material, the benchmark's light, no sky), drawn with the reference renderer's Phong program.
The mesh is built here as speculum builds it (scene::mesh::primitives::icosphere: midpoints
pushed onto the sphere, four triangles per triangle, counter-clockwise from outside), and
uploaded before the timed loop.

Usage (after ../shared/bench/setup.sh):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/dense_reference.py \
        --bench-dir ../shared/bench --frames 20 [--msaa 4] [--save out.png]
Prints min / median / max ms per frame (glFinish included), the last line `median_ms=...`.
"""
import argparse

from gl_common import kit_report, kit_reference_args, msaa_fbo, resolve, time_frames

CAMERA = dict(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fovy=50.0)
RADIUS, SUBDIVISIONS = 1.2, 8
KD = (0.85, 0.55, 0.25)


def icosphere(np, radius, subdivisions):
    """Positions, normals and indices of speculum's icosphere (same vertex order)."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    verts = [np.array(v, np.float64) for v in [
        (-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
        (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]]
    verts = [v / np.linalg.norm(v) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        midpoint = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            i = midpoint.get(key)
            if i is None:
                m = (verts[a] + verts[b]) * 0.5
                verts.append(m / np.linalg.norm(m))
                i = midpoint[key] = len(verts) - 1
            return i

        nxt = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nxt += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = nxt
    unit = np.array(verts, np.float64)
    return (unit * radius).astype(np.float32), unit.astype(np.float32), np.array(faces, np.uint32).ravel()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    args, ref = kit_reference_args(ap)
    np = ref.np
    r = ref.Renderer(args.width, args.height)
    GL = ref.GL
    r.mesh["dense"] = r._mesh(*icosphere(np, RADIUS, SUBDIVISIONS))
    single = r.fbo
    if args.msaa > 1:
        r.fbo = msaa_fbo(GL, r.w, r.h, args.msaa, GL.GL_RGBA8)  # begin_frame binds r.fbo

    def frame():
        r.begin_frame()
        view, viewproj, eye = r._camera(CAMERA)
        p = r._use("phong")
        r._common(p, np.eye(4), np.eye(4), viewproj, eye, (0.0, 0.0, 0.0, 1.0))
        r._set(p, "u_light", ref.LIGHT_DIR)
        r._set(p, "u_checker", 0)
        r._set(p, "u_kd", KD)
        r._draw_mesh("dense")
        if args.msaa > 1:
            resolve(GL, r.fbo, single, r.w, r.h)

    times = time_frames(GL, frame, args.warmup, args.frames)
    kit_report(r, single, args, times, "dense, %d triangles," % (r.mesh["dense"][1] // 3))


if __name__ == "__main__":
    main()
