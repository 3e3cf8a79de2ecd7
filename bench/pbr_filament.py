#!/usr/bin/env python3
"""Google Filament on the `pbr` benchmark scene (docs/bench-scenes.md), through PyPI `filly`
(a Python wrapper of Filament that renders offscreen through EGL, here on Mesa's llvmpipe):
the sphere grid of `scenes/bench/pbr.toml`, the same meshes (crates/scene's UV sphere, built
by the benchmark kit's `uv_sphere`), camera, materials and size, lit by the same HDR panorama
with Filament's own image-based lighting, the sky visible.

What is the same as speculum and bench/pbr_reference.py: the geometry (vertices, normals,
triangles), the camera (look-at, vertical field of view; Filament's projection has its own
depth mapping, which changes no colour), the glTF metallic-roughness factors, the panorama's
radiance (the environment intensity is set to 1/exposure of the camera, 1.2·2^EV100 lux, so
a radiance of 1 is an output of 1), no tone mapping (filly's default `linear` tone mapper
only clamps to [0, 1], as speculum's PNG does), sRGB 8-bit output, no MSAA, no dithering.

What is Filament's own (docs/bench-scenes.md lists it): the IBL is filtered by filly when the
panorama loads (Filament's GPU prefilter, its own cube size, level count and roughness per
level, looked up at lod = iblRoughnessOneLevel · r(2 − r)); diffuse from Filament's
irradiance with the (1 − E) weight of its shader; its DFG table; its smallest perceptual
roughness (0.045); its skybox. Filament's panorama is centred on +z, speculum's on −z, so the
environment is turned by 180° about y to show the same sky.

Usage (after ../shared/bench/setup.sh, which installs filly):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/pbr_filament.py \
        --bench-dir ../shared/bench --frames 10 [--output-path direct|exact] [--save out.png]
Prints min / median / max ms per frame (renderer.render + renderer.finish, after warm-up
frames that compile the shaders; loading and filtering the panorama are not timed), the last
line `median_ms=...`.
"""
import argparse
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", default=os.path.join(HERE, "..", "..", "shared", "bench"))
    ap.add_argument("--scene", default=os.path.join(REPO, "scenes", "bench", "pbr.toml"),
                    help="the scene file (default scenes/bench/pbr.toml)")
    ap.add_argument("--output-path", choices=("direct", "exact"), default="direct",
                    help="filly's output path: `direct` (default) writes the shader's output to the "
                    "RGBA8 target, the GPU encoding sRGB; `exact` renders into RGBA16F and runs "
                    "filly's encode pass after it (one more full-screen pass)")
    ap.add_argument("--tone-mapping", default="linear",
                    help="filly's tone_mapping (default linear: a clamp to [0, 1]; gltf_viewer "
                    "uses aces_legacy; anything but linear needs --output-path exact)")
    ap.add_argument("--size", help="WIDTHxHEIGHT (default: the scene's)")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--save", help="also write the frame as a PNG (sRGB 8-bit)")
    args = ap.parse_args()
    if args.frames < 1 or args.warmup < 1:
        ap.error("--frames and --warmup must be at least 1 (the first frame compiles the shaders)")
    sys.path.insert(0, HERE)
    sys.path.insert(0, os.path.abspath(args.bench_dir))
    from pbr_reference import Scene  # noqa: E402  (the same reading of the scene file)
    import numpy as np  # noqa: E402
    import gl_reference as ref  # noqa: E402  (uv_sphere only; no GL context is made)
    try:
        import filly  # noqa: E402
    except ImportError:
        raise SystemExit("filly is not installed: run ../shared/bench/setup.sh (PyPI filly)")

    scene = Scene(args.scene)
    w, h = scene.size
    if args.size:
        try:
            w, h = (int(v) for v in args.size.lower().split("x"))
        except ValueError:
            ap.error("--size takes WIDTHxHEIGHT, e.g. 1280x720")
    filly.set_log_level("warning")
    with filly.Renderer() as renderer:
        s = renderer.create_scene()
        env = renderer.load_environment(scene.env_file)
        s.environment = env
        s.environment_visible = True
        s.environment_rotation_deg = 180.0  # Filament centres the panorama on +z, speculum on -z
        cam = renderer.create_camera()
        cam.set_perspective(fov_y_deg=scene.fov_y, near=scene.near, far=scene.far)
        cam.position = scene.eye
        cam.look_at(scene.target, up=scene.up)
        s.camera = cam
        # Filament's output is radiance · intensity · exposure, exposure = 1/(1.2·2^EV100)
        # (Filament's physically based camera; filly reports EV100 as camera.exposure).
        s.environment_intensity = 1.2 * 2.0 ** cam.exposure
        s.tone_mapping = args.tone_mapping
        s.output_path = args.output_path
        s.encoding = "srgb"
        meshes = {}
        for sp in scene.spheres:
            key = (sp["radius"], sp["segments"], sp["rings"])
            if key not in meshes:
                pos, nrm, idx = ref.uv_sphere(*key)
                meshes[key] = (pos, nrm.astype(np.float32), idx.reshape(-1, 3).astype(np.uint32))
            pos, nrm, idx = meshes[key]
            if abs(sp["f0_dielectric"] - 0.04) > 1e-6:
                raise SystemExit("%s: %s: ior other than 1.5 is not passed to filly's create_mesh"
                                 % (scene.path, sp["name"]))
            s.create_mesh((pos + np.asarray(sp["translate"])).astype(np.float32), idx, normals=nrm,
                          base_color=(*sp["base"], 1.0), metallic=sp["metallic"], roughness=sp["roughness"])
        target = renderer.create_render_target(width=w, height=h)
        for _ in range(args.warmup):
            renderer.render(s, target)
            renderer.finish()
        times, submit = [], []
        for _ in range(args.frames):
            t0 = time.perf_counter()
            renderer.render(s, target)
            renderer.finish()
            times.append((time.perf_counter() - t0) * 1e3)
            submit.append(renderer.stats.cpu_submit_ms)
        if args.save:
            from PIL import Image
            Image.fromarray(np.ascontiguousarray(target.read()[..., :3])).save(args.save)
        tris = sum(meshes[(sp["radius"], sp["segments"], sp["rings"])][2].shape[0] for sp in scene.spheres)
        print("filament (filly %s) pbr %dx%d, %d spheres (%d triangles), output path %s, tone mapping %s, "
              "LP_NUM_THREADS=%s: min %.2f ms, median %.2f ms, max %.2f ms per frame (of which CPU "
              "submission median %.2f ms)"
              % (filly.__version__, w, h, len(scene.spheres), tris, args.output_path, args.tone_mapping,
                 os.environ.get("LP_NUM_THREADS", "(unset)"), min(times), statistics.median(times),
                 max(times), statistics.median(submit)))
        print("median_ms=%.3f" % statistics.median(times))


if __name__ == "__main__":
    main()
