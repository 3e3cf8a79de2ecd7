#!/usr/bin/env python3
"""Google Filament on a textured glTF scene (default scenes/textured.toml: the tiled cube and
sphere of scenes/models/textured/tiles.gltf), through PyPI `filly`, for a by-eye comparison
with speculum's glTF PBR material.

filly loads the glTF file with Filament's own gltfio (cgltf + its ubershaders): baseColor,
metallicRoughness, normal and emissive textures, the file's samplers, KHR_texture_transform
and KHR_materials_emissive_strength are all read by Filament, not by this script. This script
only reads the scene file (tomllib) for what Filament needs around the model:

- the camera: `eye`, `target`, `up`, vertical `fov_y` (look-at, as bench/pbr_filament.py);
- the environment: `builtin = "studio"` / `"sunset"` becomes data/hdri/<name>.hdr (the 1024x512
  Radiance file that speculum's built-in 512x256 EXR was made from), `file = ...` is passed as
  it is (filly loads .hdr); turned by 180° about y because Filament centres the panorama on +z,
  speculum on -z; intensity 1.2·2^EV100 so a radiance of 1 comes out 1 (see pbr_filament.py);
- each `directional` light: Filament's direction is where the light travels, speculum's points
  toward the light, so it is negated; speculum's `color · intensity` is irradiance (lux), which
  Filament's directional intensity is too, scaled like the environment (× 1.2·2^EV100) so that
  irradiance 1 on white Lambertian comes out 1/π on both; no shadows (filly's default);
- each object whose mesh is a glTF `file`: loaded, `translate` / `rotate` / `scale` applied (the
  rotation only as Euler [x, y, z] degrees, filly's `rotation_euler_deg`, which agrees with
  speculum's when one angle is non-zero). Other objects (primitives such as the floor plane,
  with speculum's own materials) are skipped: filly has no checker Phong material. Render
  speculum on a copy of the scene without them (`--speculum BIN` does that for you).

Tone mapping: `--tonemap pbr-neutral` (default; speculum's default for pbr scenes; Filament's
PBRNeutralToneMapper, rendered through filly's `exact` output path) or `none` (filly's
`linear`, a clamp, through the `direct` path); sRGB 8-bit output, no MSAA, no dithering.

Usage (from the repository root, filly installed by ../shared/bench/setup.sh):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/gltf_filament.py \
        [--scene scenes/textured.toml] [--size 1280x720] [--tonemap pbr-neutral|none] \
        [-o /tmp/gltf-compare/filament.png] [--speculum target/release/speculum]
With `--speculum BIN` it also writes the scene without its skipped objects next to the output
(<out>-scene.toml), renders it with `BIN render ... --tonemap same`, and writes the two side by
side (speculum left, Filament right) as <out>-side.png.
"""
import argparse
import math
import os
import subprocess
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def norm(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=os.path.join(REPO, "scenes", "textured.toml"))
    ap.add_argument("--size", default="1280x720", help="WIDTHxHEIGHT (default 1280x720)")
    ap.add_argument("--tonemap", choices=("pbr-neutral", "none"), default="pbr-neutral")
    ap.add_argument("-o", "--output", default="/tmp/gltf-compare/filament.png")
    ap.add_argument("--speculum", help="a speculum binary: also render the scene (without the "
                    "objects Filament skips) and write both side by side")
    args = ap.parse_args()
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        ap.error("--size takes WIDTHxHEIGHT, e.g. 1280x720")
    try:
        import filly
    except ImportError:
        raise SystemExit("filly is not installed: run ../shared/bench/setup.sh (PyPI filly)")
    import numpy as np
    from PIL import Image

    scene_path = os.path.abspath(args.scene)
    scene_dir = os.path.dirname(scene_path)
    try:
        with open(scene_path, "rb") as f:
            doc = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SystemExit("%s: %s" % (scene_path, e))
    cam_doc = doc.get("camera", {})
    env_doc = doc.get("environment", {})
    if "builtin" in env_doc:
        env_file = os.path.join(REPO, "data", "hdri", env_doc["builtin"] + ".hdr")
    elif "file" in env_doc:
        env_file = os.path.join(scene_dir, env_doc["file"])
    else:
        raise SystemExit("%s: [environment] needs `builtin` or `file` for Filament's IBL" % scene_path)
    if "rotate" in env_doc:
        raise SystemExit("%s: [environment] rotate is not passed to filly (only its y turn could be)" % scene_path)
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)

    filly.set_log_level("warning")
    kept, skipped = [], []
    with filly.Renderer() as renderer:
        s = renderer.create_scene()
        s.environment = renderer.load_environment(env_file)
        s.environment_visible = True
        s.environment_rotation_deg = 180.0  # Filament centres the panorama on +z, speculum on -z
        cam = renderer.create_camera()
        cam.set_perspective(fov_y_deg=float(cam_doc.get("fov_y", 45)), near=0.05, far=100.0)
        cam.position = [float(c) for c in cam_doc.get("eye", [0, 0, 5])]
        cam.look_at([float(c) for c in cam_doc.get("target", [0, 0, 0])],
                    up=[float(c) for c in cam_doc.get("up", [0, 1, 0])])
        s.camera = cam
        scale = 1.2 * 2.0 ** cam.exposure  # 1/exposure of Filament's physical camera
        s.environment_intensity = scale
        for i, light in enumerate(doc.get("light", [])):
            if light.get("type") != "directional":
                raise SystemExit("%s: [[light]] #%d: only directional lights are passed to filly" % (scene_path, i + 1))
            color = [float(c) for c in light.get("color", [1, 1, 1])]
            lux = float(light.get("intensity", 1.0)) * max(color)
            tint = [c / max(color) for c in color] if max(color) > 0 else [1, 1, 1]
            s.add_directional_light(direction=[-c for c in norm(light["direction"])],
                                    intensity=lux * scale, color=tint)
        for i, obj in enumerate(doc.get("object", [])):
            mesh = obj.get("mesh", {})
            if not isinstance(mesh, dict) or "file" not in mesh:
                skipped.append(i)
                continue
            model = s.load(os.path.join(scene_dir, mesh["file"]))
            if "translate" in obj:
                model.position = [float(c) for c in obj["translate"]]
            if "rotate" in obj:
                if not isinstance(obj["rotate"], list):
                    raise SystemExit("%s: object %r: only rotate = [x, y, z] is passed to filly"
                                     % (scene_path, obj.get("name")))
                model.rotation_euler_deg = [float(c) for c in obj["rotate"]]
            if "scale" in obj:
                sc = obj["scale"]
                model.scale = [float(sc)] * 3 if not isinstance(sc, list) else [float(c) for c in sc]
            kept.append(i)
            print("loaded %s: materials %s" % (mesh["file"], model.material_names()
                                                  if callable(model.material_names) else model.material_names))
        if args.tonemap == "pbr-neutral":
            s.tone_mapping, s.output_path = "pbr_neutral", "exact"
        else:
            s.tone_mapping, s.output_path = "linear", "direct"
        s.encoding = "srgb"
        target = renderer.create_render_target(width=w, height=h)
        for _ in range(2):  # the first frame compiles the shaders
            renderer.render(s, target)
            renderer.finish()
        Image.fromarray(np.ascontiguousarray(target.read()[..., :3])).save(args.output)
    print("filament (filly %s): wrote %s (%dx%d, tone mapping %s, skipped objects %s)"
          % (filly.__version__, args.output, w, h, args.tonemap, [i + 1 for i in skipped]))

    if args.speculum:
        stem = os.path.splitext(os.path.abspath(args.output))[0]
        copy = dict(doc)
        copy["object"] = []
        for i in kept:
            o = dict(doc["object"][i])
            o["mesh"] = dict(o["mesh"], file=os.path.join(scene_dir, o["mesh"]["file"]))
            copy["object"].append(o)
        if "file" in env_doc:
            copy["environment"] = dict(env_doc, file=env_file)
        scene_copy = stem + "-scene.toml"
        with open(scene_copy, "w") as f:
            f.write(to_toml(copy))
        spec_png = stem + "-speculum.png"
        subprocess.run([args.speculum, "render", scene_copy, "-o", spec_png, "--size", "%dx%d" % (w, h),
                        "--tonemap", args.tonemap], check=True)
        a, b = Image.open(spec_png).convert("RGB"), Image.open(args.output).convert("RGB")
        side = Image.new("RGB", (a.width + b.width, max(a.height, b.height)))
        side.paste(a, (0, 0))
        side.paste(b, (a.width, 0))
        side.save(stem + "-side.png")
        print("speculum: wrote %s; side by side (speculum left, Filament right): %s-side.png" % (spec_png, stem))


def to_toml(doc):
    """Writes the few value kinds a scene file uses (tables, arrays of tables, inline tables,
    numbers, strings, arrays); enough for the copy above, not a general TOML writer."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return '"%s"' % v.replace("\\", "\\\\").replace('"', '\\"')
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join("%s = %s" % (k, val(x)) for k, x in v.items()) + " }"
        raise TypeError(type(v))
    out = []
    for k, v in doc.items():
        if isinstance(v, dict):
            out.append("[%s]" % k)
            out += ["%s = %s" % (kk, val(vv)) for kk, vv in v.items()]
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                out.append("[[%s]]" % k)
                out += ["%s = %s" % (kk, val(vv)) for kk, vv in x.items()]
        else:
            out.insert(0, "%s = %s" % (k, val(v)))
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
