#!/usr/bin/env python3
"""llvmpipe timing of `scenes/bench/mirror-shadows.toml`: benchmark scene d (`mirror`: the
floor mirror, the three Phong boxes, the env-mapped sphere, stencil, depth 1) with the sun
casting shadows through a 1024² shadow map and speculum's `pcf3` lookup, drawn with the kit's
renderer (its mirror passes, unchanged) and a Phong program that looks the map up.

The map is what speculum draws (docs/conventions.md, "Shadow maps"):
- an orthographic view along the light, `look_at(0, −L, up)`, fitted to the scene's bounds
  (the objects' and the mirror's), square texels, the filter's reach of 2 texels outside, the
  centre snapped to the texel grid, the depth range the whole scene plus 1 %, NDC depth in
  [0, 1]; every object and the mirror drawn, no culling;
- each lit fragment compares the 4×4 texels around its point, weighted `[1 − f, 1, 1, f]/3`
  along each axis, with the depth its receiver plane (its face normal, from the derivatives of
  its real-world position) has under each texel's centre, less one texel of bias; a fragment
  of a reflected world is looked up at its real point `X⁻¹p`.

The scene does not change, so the map is drawn once, before the timed frames, as speculum
draws it once and reuses it; `--redraw-map` draws it in every timed frame instead.

Usage (after ../shared/bench/setup.sh):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/mirror_shadows_reference.py \
        --bench-dir ../shared/bench --frames 20 [--redraw-map] [--msaa 4] [--save out.png]
Prints min / median / max ms per frame (glFinish included), the last line `median_ms=...`.
"""
import argparse

from gl_common import kit_report, kit_reference_args, msaa_fbo, resolve, time_frames

MAP_SIZE, REACH, BIAS, MAX_SLOPE = 1024, 2, 1.0, 16.0

VS_DEPTH = """
#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_clip_from_object;
out float v_depth;
void main() {
    vec4 c = u_clip_from_object * vec4(a_pos, 1.0);
    v_depth = c.z / c.w;   // NDC depth in [0, 1] (orthographic: w = 1, linear)
    gl_Position = c;
}
"""

FS_DEPTH = """
#version 330 core
in float v_depth;
out float o_depth;
void main() { o_depth = v_depth; }
"""

FS_BODY = """
uniform vec3 u_kd;
uniform vec3 u_light;
uniform int u_checker;
uniform vec3 u_check0;
uniform vec3 u_check1;
uniform mat4 u_real_from_drawn;   // X^-1
uniform mat4 u_shadow;            // real world -> the light's clip space
uniform mat4 u_plane_to_clip;     // (u_shadow^-1)^T: a world plane into clip space
uniform sampler2D u_map;          // NDC depth, row 0 at NDC y = -1
uniform float u_size;
uniform float u_unit;             // NDC depth of one texel along the light (texel / range)
uniform float u_bias;             // in texels

float visibility(vec3 p, vec3 n) {
    vec4 c = u_shadow * vec4(p, 1.0);
    if (c.w <= 0.0) return 1.0;
    vec3 ndc = c.xyz / c.w;
    if (ndc.z < 0.0 || ndc.z > 1.0) return 1.0;
    float u = (ndc.x + 1.0) * 0.5 * u_size;
    float w = (ndc.y + 1.0) * 0.5 * u_size;
    if (u < 0.0 || u >= u_size || w < 0.0 || w >= u_size) return 1.0;
    vec4 q = u_plane_to_clip * vec4(n, -dot(n, p));
    float mx = MAX_SLOPE * u_unit;
    float gu = 0.0, gw = 0.0;
    if (abs(q.z) > 1e-30) {
        float per_texel = 2.0 / u_size;
        gu = clamp(-q.x / q.z * per_texel, -mx, mx);
        gw = clamp(-q.y / q.z * per_texel, -mx, mx);
    }
    float receiver = ndc.z - u_bias * u_unit;
    float bu = floor(u - 0.5), bw = floor(w - 0.5);
    float fu = u - 0.5 - bu, fw = w - 0.5 - bw;
    int i0 = int(bu) - 1, j0 = int(bw) - 1;
    float wx[4] = float[4](1.0 - fu, 1.0, 1.0, fu);
    float wy[4] = float[4](1.0 - fw, 1.0, 1.0, fw);
    float r0 = receiver + gu * (float(i0) + 0.5 - u) + gw * (float(j0) + 0.5 - w);
    int size = int(u_size);
    float sum = 0.0;
    for (int b = 0; b < 4; b++) {
        for (int a = 0; a < 4; a++) {
            int i = i0 + a, j = j0 + b;
            bool lit = i < 0 || j < 0 || i >= size || j >= size
                || texelFetch(u_map, ivec2(i, j), 0).r >= min(r0 + gu * float(a) + gw * float(b), 1.0);
            sum += lit ? wx[a] * wy[b] : 0.0;
        }
    }
    return sum / 9.0;
}

void main() {
    vec3 kd = u_kd;
    if (u_checker == 1)
        kd = (mod(floor(v_opos.x) + floor(v_opos.z), 2.0) == 0.0) ? u_check0 : u_check1;
    vec3 N = normalize(v_wnrm);
    vec3 V = normalize(u_eye - v_wpos);
    float diff = max(dot(N, u_light), 0.0);
    float spec = 0.0;
    float seen = 1.0;
    if (diff > 0.0) {
        spec = pow(max(dot(reflect(-u_light, N), V), 0.0), 32.0);
        vec3 p = (u_real_from_drawn * vec4(v_wpos, 1.0)).xyz;
        seen = visibility(p, cross(dFdx(p), dFdy(p)));
    }
    o_color = vec4(kd * (0.15 + diff * seen) + vec3(0.35 * spec * seen), 1.0);
}
"""


def light_view_proj(ref, np):
    """The light's world-to-clip matrix, texel size and depth range, as speculum fits them."""
    L = np.asarray(ref.LIGHT_DIR, np.float64)
    up = np.array([0.0, 1.0, 0.0]) if abs(L[1]) < 0.99 else np.array([0.0, 0.0, 1.0])
    view = ref.look_at((0.0, 0.0, 0.0), -L, up)
    # The scene's world bounds: every object's transformed mesh, and the mirror's corners.
    box, _, _ = ref.unit_box()
    sphere, _, _ = ref.uv_sphere(1.0, 128, 64)
    points = []
    for kind, model, _ in ref.MIRROR_OBJECTS:
        mesh = sphere if kind == "envsphere" else box
        points.append((model[:3, :3] @ mesh.T).T + model[:3, 3])
    points.append(ref.quad(*ref.MIRROR_FLOOR)[0])
    pts = np.vstack(points)
    lo_w, hi_w = pts.min(0), pts.max(0)
    corners = np.array([[(lo_w, hi_w)[i & 1][0], (lo_w, hi_w)[i >> 1 & 1][1], (lo_w, hi_w)[i >> 2 & 1][2]]
                        for i in range(8)])
    q = (view[:3, :3] @ corners.T).T + view[:3, 3]
    lo, hi = q.min(0), q.max(0)
    margin = 0.01 * (hi[2] - lo[2]) + 1e-3
    near, far = -hi[2] - margin, -lo[2] + margin
    extent = max(hi[0] - lo[0], hi[1] - lo[1], 1e-4)
    texel = extent / (MAP_SIZE - 2 * REACH)
    half = 0.5 * texel * MAP_SIZE
    cx = round(0.5 * (lo[0] + hi[0]) / texel) * texel
    cy = round(0.5 * (lo[1] + hi[1]) / texel) * texel
    l, r, b, t = cx - half, cx + half, cy - half, cy + half
    # Right-handed, depth in [0, 1] (glam's orthographic_rh, the DirectX depth range).
    proj = np.array([
        [2.0 / (r - l), 0.0, 0.0, -(r + l) / (r - l)],
        [0.0, 2.0 / (t - b), 0.0, -(t + b) / (t - b)],
        [0.0, 0.0, 1.0 / (near - far), near / (near - far)],
        [0.0, 0.0, 0.0, 1.0],
    ])
    return proj @ view, texel, far - near


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--redraw-map", action="store_true", help="draw the shadow map in every timed frame")
    args, ref = kit_reference_args(ap)
    np = ref.np
    r = ref.Renderer(args.width, args.height)
    GL = ref.GL
    shadow, texel, depth_range = light_view_proj(ref, np)

    # The map: an R32F colour target holding NDC depth, with a depth buffer for the test.
    map_tex = GL.glGenTextures(1)
    GL.glActiveTexture(GL.GL_TEXTURE1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, map_tex)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_R32F, MAP_SIZE, MAP_SIZE, 0, GL.GL_RED, GL.GL_FLOAT, None)
    for p in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, p, GL.GL_NEAREST)
    GL.glActiveTexture(GL.GL_TEXTURE0)
    map_fbo = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, map_fbo)
    GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D, map_tex, 0)
    depth_rb = GL.glGenRenderbuffers(1)
    GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth_rb)
    GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT32F, MAP_SIZE, MAP_SIZE)
    GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, depth_rb)
    if GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER) != GL.GL_FRAMEBUFFER_COMPLETE:
        raise SystemExit("shadow map FBO incomplete")
    depth_prog = r._compile(VS_DEPTH, FS_DEPTH)
    clip_loc = GL.glGetUniformLocation(depth_prog, "u_clip_from_object")

    def draw_map():
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, map_fbo)
        GL.glViewport(0, 0, MAP_SIZE, MAP_SIZE)
        GL.glClearColor(1.0, 1.0, 1.0, 1.0)
        GL.glClearDepth(1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glDisable(GL.GL_STENCIL_TEST)
        GL.glDisable(GL.GL_CLIP_DISTANCE0)
        GL.glUseProgram(depth_prog)
        for kind, model, _ in ref.MIRROR_OBJECTS:
            m = (shadow @ model).astype(np.float32)
            GL.glUniformMatrix4fv(clip_loc, 1, GL.GL_TRUE, m)
            r._draw_mesh("sphere" if kind == "envsphere" else "box")
        GL.glUniformMatrix4fv(clip_loc, 1, GL.GL_TRUE, shadow.astype(np.float32))
        r._draw_mesh("mirror_floor")
        GL.glEnable(GL.GL_CULL_FACE)

    # The kit's Phong program, replaced by the one that looks the map up.
    fs = ref.FS_HEADER + FS_BODY.replace("MAX_SLOPE", "%.1f" % MAX_SLOPE)
    r.prog["phong"] = r._compile(ref.VS_MESH, fs)
    p = r.prog["phong"]
    GL.glUseProgram(p)
    r._set(p, "u_shadow", shadow)
    r._set(p, "u_plane_to_clip", np.linalg.inv(shadow).T)
    r._set(p, "u_map", 1)
    for name, value in (("u_size", float(MAP_SIZE)), ("u_unit", texel / depth_range), ("u_bias", BIAS)):
        GL.glUniform1f(GL.glGetUniformLocation(p, name), value)  # the kit's _set takes no scalars
    kit_draw_world = r.draw_world

    def draw_world(objects, xf, viewproj, eye, clip, floor_mesh=None):
        r._set(r._use("phong"), "u_real_from_drawn", np.linalg.inv(xf))
        kit_draw_world(objects, xf, viewproj, eye, clip, floor_mesh)

    r.draw_world = draw_world
    GL.glActiveTexture(GL.GL_TEXTURE1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, map_tex)
    GL.glActiveTexture(GL.GL_TEXTURE0)

    single = r.fbo
    if args.msaa > 1:
        r.fbo = msaa_fbo(GL, r.w, r.h, args.msaa, GL.GL_RGBA8)  # begin_frame binds r.fbo
    draw_map()

    def frame():
        if args.redraw_map:
            draw_map()
        r.render("mirror")
        if args.msaa > 1:
            resolve(GL, r.fbo, single, r.w, r.h)

    times = time_frames(GL, frame, args.warmup, args.frames)
    kit_report(r, single, args, times,
               "mirror-shadows (map %s)" % ("redrawn every frame" if args.redraw_map else "drawn once"))


if __name__ == "__main__":
    main()
