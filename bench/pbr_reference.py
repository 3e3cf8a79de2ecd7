#!/usr/bin/env python3
"""llvmpipe reference of the `pbr` benchmark scene (docs/bench-scenes.md): the physically based
sphere grid of `scenes/bench/pbr.toml` (7 roughness steps x a metal and a dielectric row of
64 x 32 UV spheres) lit by the studio HDRI's image-based lighting alone, the sky behind it,
at 1280x720.

The numbers come from the scene file itself (camera, spheres, materials, size, the `ibl`
table), read with tomllib; the script refuses any key it does not draw. The IBL comes from
speculum (`speculum ibl --ktx2-format rgba32f` with the scene's `ibl` size, levels and
samples), so both renderers shade with the same texels: the GGX-prefiltered chain
(specular.ktx2, read by the small KTX2 parser below) as one cube map with all its levels,
GL_LINEAR_MIPMAP_LINEAR, seamless; the irradiance cube E/pi (irradiance.ktx2); the DFG
table (dfg.exr) as a 2D texture. The shading is the split sum of glTF 2.0 Appendix B's BRDF
(Karis 2013, "Real Shading in Unreal Engine 4"; docs/ibl.md), per pixel in world space:

    F0    = mix(f0_dielectric, base, metallic)   f0_dielectric = ((ior - 1)/(ior + 1))^2 = 0.04
    c_diff = base (1 - metallic)
    (A, B) = dfg(N.V, roughness)                  texture(lut, vec2(N.V, roughness)).rg
    spec  = textureLod(chain, R, roughness (L - 1)) (F0 A + B) (1 + F0 (1/(A + B) - 1))
    diff  = irradiance(N) c_diff (1 - (F0 A + B))
    colour = diff + spec

with R = normalize(mix(reflect(-V, N), N, alpha^2)) (the lobe's dominant direction, as
Filament's getSpecularDominantDirection), alpha = roughness^2, the irradiance E/pi from the
irradiance cube, N.V clamped to [0, 1], and the multiple-scattering energy
compensation of Fdez-Aguera 2019 as Filament applies it (`energyCompensation`). The sky is the
chain's level 0 (`textureLod(chain, d, 0)`), drawn last at LEQUAL as every benchmark sky.
The frame is an RGBA16F colour buffer; --save writes it as speculum writes a PNG (sRGB
8-bit, clamped), --save-exr as linear float. With --msaa N the frame is drawn into an
N-times multisampled RGBA16F framebuffer and resolved (glBlitFramebuffer) into that one
inside the timed frame; both saves write the resolved frame.

Usage (after ../shared/bench/setup.sh and cargo build --release):
    LP_NUM_THREADS=2 ~/.cache/speculum-bench/venv/bin/python bench/pbr_reference.py \
        --bench-dir ../shared/bench --frames 20 [--msaa 4] [--save out.png] [--save-exr out.exr]
Prints min / median / max ms per frame (the draws [+ resolve] + glFinish; the IBL filtering, the uploads
and the shader compilation are not timed), the last line `median_ms=...`.
"""
import argparse
import ctypes
import json
import os
import statistics
import struct
import subprocess
import sys
import tempfile
import tomllib

from gl_common import add_msaa_option, float_fbo, msaa_fbo, resolve, srgb8, time_frames

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

VK_FORMAT_R16G16B16A16_SFLOAT = 97
VK_FORMAT_R32G32B32A32_SFLOAT = 109
KTX2_IDENTIFIER = b"\xabKTX 20\xbb\r\n\x1a\n"


# ---------------------------------------------------------------------------------------------
# Inputs: the scene file, speculum's IBL
# ---------------------------------------------------------------------------------------------
class Scene:
    """What pbr_reference draws of a scene file: the camera, the environment file and its
    `ibl` table, the pbr UV spheres, the size. Every other key is refused by name."""

    def __init__(self, path):
        self.path = path
        try:
            with open(path, "rb") as fh:
                doc = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise SystemExit("%s: %s" % (path, e))
        self._known(doc, "", {"camera", "environment", "object", "settings"})
        cam = doc.get("camera", {})
        self._known(cam, "[camera]", {"eye", "target", "up", "fov_y", "near", "far"})
        self.eye = self._vec(cam, "eye", (0.0, 1.0, 5.0), "[camera]")
        self.target = self._vec(cam, "target", (0.0, 0.0, 0.0), "[camera]")
        self.up = self._vec(cam, "up", (0.0, 1.0, 0.0), "[camera]")
        self.fov_y = float(cam.get("fov_y", 45.0))
        self.near = float(cam.get("near", 0.1))
        self.far = float(cam.get("far", 100.0))
        env = doc.get("environment")
        if env is None or "file" not in env:
            raise SystemExit("%s: [environment] needs `file` (an HDR panorama) for the IBL" % path)
        self._known(env, "[environment]", {"file", "layout", "ibl"})
        self.env_file = os.path.join(os.path.dirname(os.path.abspath(path)), env["file"])
        self.env_layout = env.get("layout")
        ibl = env.get("ibl")
        if ibl is None:
            raise SystemExit("%s: [environment] has no `ibl` table: the pbr spheres need it" % path)
        self._known(ibl, "[environment] ibl", {"size", "levels", "samples"})
        self.ibl_size = int(ibl.get("size", 256))
        self.ibl_levels = int(ibl.get("levels", self.ibl_size.bit_length()))
        self.ibl_samples = int(ibl.get("samples", 1024))
        self.spheres = []
        for k, obj in enumerate(doc.get("object", []), 1):
            where = "[[object]] #%d" % k
            self._known(obj, where, {"name", "mesh", "translate", "material"})
            mesh, mat = obj.get("mesh", {}), obj.get("material", {})
            if mesh.get("primitive") != "uv-sphere":
                raise SystemExit("%s: %s: only `primitive = \"uv-sphere\"` is drawn" % (path, where))
            self._known(mesh, where + " mesh", {"primitive", "radius", "segments", "rings"})
            if mat.get("type") != "pbr":
                raise SystemExit("%s: %s: only `type = \"pbr\"` materials are drawn" % (path, where))
            self._known(mat, where + " material", {"type", "base_color", "metallic", "roughness", "ior"})
            ior = float(mat.get("ior", 1.5))
            self.spheres.append(dict(
                name=obj.get("name", where),
                radius=float(mesh.get("radius", 1.0)),
                segments=int(mesh.get("segments", 64)),
                rings=int(mesh.get("rings", 32)),
                translate=self._vec(obj, "translate", (0.0, 0.0, 0.0), where),
                base=self._vec(mat, "base_color", (1.0, 1.0, 1.0), where),
                metallic=float(mat.get("metallic", 0.0)),
                roughness=float(mat.get("roughness", 0.5)),
                f0_dielectric=((ior - 1.0) / (ior + 1.0)) ** 2,
            ))
        if not self.spheres:
            raise SystemExit("%s: no [[object]] to draw" % path)
        settings = doc.get("settings", {})
        self._known(settings, "[settings]", {"background", "size", "projection_size", "tonemap"})
        if settings.get("tonemap", "none") != "none":
            raise SystemExit("%s: [settings] tonemap = %r is not drawn (the frame stays linear: "
                             "use \"none\")" % (path, settings["tonemap"]))
        if not settings.get("background", True):
            raise SystemExit("%s: [settings] background = false is not drawn (the sky is)" % path)
        self.size = tuple(int(v) for v in settings.get("size", (1280, 720)))

    def _known(self, table, where, keys):
        extra = sorted(set(table) - keys)
        if extra:
            raise SystemExit("%s: %s: pbr_reference.py does not draw %s (it knows %s)"
                             % (self.path, where or "top level", ", ".join(extra), ", ".join(sorted(keys))))

    def _vec(self, table, key, default, where):
        v = table.get(key, default)
        if len(v) != 3:
            raise SystemExit("%s: %s: `%s` must have three numbers" % (self.path, where, key))
        return tuple(float(x) for x in v)


def read_ktx2_cube(path, np):
    """The levels of a KTX2 cube map (KTX 2.0 specification: header, level index, level
    data; no supercompression) in RGBA16F or RGBA32F, as float32 arrays [6, n, n, 4], faces
    +X -X +Y -Y +Z -Z, each with its first row in memory first (the row glTexImage2D takes
    first), level 0 the largest; and the key/value data."""
    with open(path, "rb") as fh:
        data = fh.read()
    if data[:12] != KTX2_IDENTIFIER:
        raise SystemExit("%s: not a KTX2 file" % path)
    (vk, type_size, w, h, depth, layers, faces, levels, scheme) = struct.unpack_from("<9I", data, 12)
    dfd_off, dfd_len, kvd_off, kvd_len = struct.unpack_from("<4I", data, 48)
    dtype = {VK_FORMAT_R16G16B16A16_SFLOAT: np.float16, VK_FORMAT_R32G32B32A32_SFLOAT: np.float32}.get(vk)
    if dtype is None:
        raise SystemExit("%s: vkFormat %d, only R16G16B16A16_SFLOAT (97) and R32G32B32A32_SFLOAT "
                         "(109) are read" % (path, vk))
    if faces != 6 or w != h or depth not in (0, 1) or layers not in (0, 1) or scheme != 0:
        raise SystemExit("%s: not a plain cube map (faces %d, %dx%d, depth %d, layers %d, "
                         "supercompression %d)" % (path, faces, w, h, depth, layers, scheme))
    kv = {}
    pos = kvd_off
    while pos < kvd_off + kvd_len:
        (n,) = struct.unpack_from("<I", data, pos)
        key, _, value = data[pos + 4:pos + 4 + n].partition(b"\0")
        kv[key.decode()] = value.rstrip(b"\0").decode(errors="replace")
        pos += 4 + n + (-n % 4)
    out = []
    for i in range(max(levels, 1)):
        off, length, _ = struct.unpack_from("<3Q", data, 80 + 24 * i)
        n = max(w >> i, 1)
        if length != 6 * n * n * 4 * np.dtype(dtype).itemsize:
            raise SystemExit("%s: level %d holds %d bytes, %d expected" % (path, i, length, 6 * n * n * 4 * np.dtype(dtype).itemsize))
        level = np.frombuffer(data, dtype, 6 * n * n * 4, off).reshape(6, n, n, 4)
        out.append(level.astype(np.float32))
    return out, kv


def read_exr_rgb(path, np):
    """An OpenEXR image as float32 [H, W, 3], row 0 at the top (the OpenEXR binding)."""
    import OpenEXR

    ch = OpenEXR.File(path).channels()
    if "RGB" in ch:
        return np.ascontiguousarray(ch["RGB"].pixels[..., :3].astype(np.float32))
    return np.ascontiguousarray(np.stack([ch[c].pixels for c in "RGB"], -1).astype(np.float32))


def speculum_ibl(speculum, scene, out):
    """`speculum ibl` with the scene's parameters, RGBA32F (what speculum holds in memory)."""
    cmd = [speculum, "ibl", scene.env_file, "-o", out, "--face-size", str(scene.ibl_size),
           "--levels", str(scene.ibl_levels), "--samples", str(scene.ibl_samples),
           "--ktx2-format", "rgba32f", "-q"]
    if scene.env_layout:
        cmd += ["--from", scene.env_layout]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit("`%s` failed (%d): %s" % (" ".join(cmd), run.returncode, run.stderr.strip()))


# ---------------------------------------------------------------------------------------------
# GL
# ---------------------------------------------------------------------------------------------
VS_MESH = """
#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
uniform vec3 u_translate;
uniform mat4 u_viewproj;
out vec3 v_wpos;
out vec3 v_wnrm;
void main() {
    vec3 w = a_pos + u_translate;   // model = T(translate): the normals are unchanged
    v_wpos = w;
    v_wnrm = a_nrm;
    gl_Position = u_viewproj * vec4(w, 1.0);
}
"""

FS_PBR = """
#version 330 core
in vec3 v_wpos;
in vec3 v_wnrm;
uniform vec3 u_eye;
uniform samplerCube u_spec;      // the prefiltered chain, level i for roughness i/(L-1)
uniform samplerCube u_irr;       // E/pi
uniform sampler2D u_dfg;         // (A, B) at (N.V, roughness)
uniform float u_max_lod;         // L - 1
uniform vec3 u_base;
uniform float u_metallic;
uniform float u_roughness;
uniform float u_f0_dielectric;
uniform int u_diffuse_sh;        // 1: E/pi from the 9 SH coefficients instead of the cube
uniform vec3 u_sh[9];
uniform float u_diffuse_fresnel; // 1: diffuse weighted by (1 - E), as Filament's shader does
out vec4 o_color;

// sh.json's basis (docs/ibl.md: three.js's SphericalHarmonics3 order and constants).
vec3 irradiance_sh(vec3 n) {
    return u_sh[0] * 0.282095
         + u_sh[1] * (0.488603 * n.y) + u_sh[2] * (0.488603 * n.z) + u_sh[3] * (0.488603 * n.x)
         + u_sh[4] * (1.092548 * n.x * n.y) + u_sh[5] * (1.092548 * n.y * n.z)
         + u_sh[6] * (0.315392 * (3.0 * n.z * n.z - 1.0)) + u_sh[7] * (1.092548 * n.x * n.z)
         + u_sh[8] * (0.546274 * (n.x * n.x - n.y * n.y));
}
void main() {
    vec3 N = normalize(v_wnrm);
    vec3 V = normalize(u_eye - v_wpos);
    float NdotV = clamp(dot(N, V), 0.0, 1.0);
    // The GGX lobe's dominant direction, mix(R, N, alpha^2) (Filament's
    // getSpecularDominantDirection), as speculum's shader.
    float alpha = u_roughness * u_roughness;
    vec3 R = normalize(mix(reflect(-V, N), N, alpha * alpha));
    vec3 f0 = mix(vec3(u_f0_dielectric), u_base, u_metallic);
    vec3 c_diff = u_base * (1.0 - u_metallic);
    vec2 ab = texture(u_dfg, vec2(NdotV, u_roughness)).rg;
    vec3 E = f0 * ab.x + ab.y;
    vec3 energy = 1.0 + f0 * (1.0 / (ab.x + ab.y) - 1.0);
    vec3 spec = textureLod(u_spec, R, u_roughness * u_max_lod).rgb * E * energy;
    vec3 irr = u_diffuse_sh == 1 ? max(irradiance_sh(N), 0.0) : texture(u_irr, N).rgb;
    vec3 diff = irr * c_diff * mix(vec3(1.0), 1.0 - E, u_diffuse_fresnel);
    o_color = vec4(diff + spec, 1.0);
}
"""

VS_FULLSCREEN = """
#version 330 core
out vec2 v_ndc;
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    v_ndc = p;
    gl_Position = vec4(p, 1.0, 1.0);
}
"""

FS_SKY = """
#version 330 core
in vec2 v_ndc;
uniform mat4 u_inv_viewproj;
uniform vec3 u_eye;
uniform samplerCube u_spec;
out vec4 o_color;
void main() {
    vec4 p = u_inv_viewproj * vec4(v_ndc, 1.0, 1.0);
    vec3 d = normalize(p.xyz / p.w - u_eye);
    o_color = vec4(textureLod(u_spec, d, 0.0).rgb, 1.0);
}
"""


def upload_cube(GL, levels, internal, unit, mipmapped):
    """A cube map from float32 levels [6, n, n, 4] on texture unit `unit`: every level given
    (no glGenerateMipmap), seamless, clamp to edge, trilinear where `mipmapped`."""
    tex = GL.glGenTextures(1)
    GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
    GL.glBindTexture(GL.GL_TEXTURE_CUBE_MAP, tex)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    for i, level in enumerate(levels):
        n = level.shape[1]
        for k in range(6):
            GL.glTexImage2D(GL.GL_TEXTURE_CUBE_MAP_POSITIVE_X + k, i, internal, n, n, 0,
                            GL.GL_RGBA, GL.GL_FLOAT, level[k].copy())
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_BASE_LEVEL, 0)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_MAX_LEVEL, len(levels) - 1)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_MIN_FILTER,
                       GL.GL_LINEAR_MIPMAP_LINEAR if mipmapped else GL.GL_LINEAR)
    GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    for wrap in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T, GL.GL_TEXTURE_WRAP_R):
        GL.glTexParameteri(GL.GL_TEXTURE_CUBE_MAP, wrap, GL.GL_CLAMP_TO_EDGE)
    return tex


def upload_dfg(GL, dfg, unit):
    """The DFG table as an RG32F 2D texture: the file's row 0 (roughness (0.5)/size) is the
    first row GL takes, t = 0, so `texture(lut, vec2(N.V, roughness))` reads it as the glTF
    Sample Viewer does. Bilinear, clamp to edge."""
    h, w = dfg.shape[:2]
    tex = GL.glGenTextures(1)
    GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
    GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RG32F, w, h, 0, GL.GL_RG, GL.GL_FLOAT,
                    dfg[..., :2].copy())
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAX_LEVEL, 0)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    for wrap in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, wrap, GL.GL_CLAMP_TO_EDGE)
    return tex


def sphere_vao(GL, np, ref, radius, segments, rings):
    """The UV sphere of crates/scene/src/mesh/primitives.rs (`uv_sphere`, the kit's numbers:
    angles in f64, positions r·n rounded once to f32, the pole triangles dropped)."""
    pos, nrm, idx = ref.uv_sphere(radius, segments, rings)
    vao = GL.glGenVertexArrays(1)
    GL.glBindVertexArray(vao)
    vbo, ibo = GL.glGenBuffers(2)
    data = np.hstack([pos, nrm]).astype(np.float32)
    GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
    GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
    GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, ibo)
    GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx, GL.GL_STATIC_DRAW)
    for loc, off in ((0, 0), (1, 12)):
        GL.glEnableVertexAttribArray(loc)
        GL.glVertexAttribPointer(loc, 3, GL.GL_FLOAT, GL.GL_FALSE, 24, ctypes.c_void_p(off))
    GL.glBindVertexArray(0)
    return vao, idx.size






def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", default=os.path.join(HERE, "..", "..", "shared", "bench"))
    ap.add_argument("--scene", default=os.path.join(REPO, "scenes", "bench", "pbr.toml"),
                    help="the scene file (default scenes/bench/pbr.toml)")
    ap.add_argument("--speculum", default=os.path.join(REPO, "target", "release", "speculum"),
                    help="the speculum binary that filters the IBL (default target/release/speculum)")
    ap.add_argument("--ibl-dir", help="read `speculum ibl --ktx2-format rgba32f` output from this "
                    "folder instead of filtering afresh (it must have the scene's size, levels, samples)")
    ap.add_argument("--texture-format", choices=("rgba16f", "rgba32f"), default="rgba16f",
                    help="internal format of the two cube maps (default rgba16f, as a GPU holds them)")
    ap.add_argument("--diffuse", choices=("cube", "sh"), default="cube",
                    help="E/pi from the irradiance cube (default, as speculum) or from sh.json's 9 "
                    "coefficients (as Filament lights diffuse), to tell the two apart")
    ap.add_argument("--no-diffuse-fresnel", dest="diffuse_fresnel", action="store_false",
                    help="leave the diffuse term unweighted, c_diff x irradiance (default: weighted by "
                    "(1 - E), E = F0 A + B, as speculum's and Filament's shaders do)")
    ap.add_argument("--size", help="WIDTHxHEIGHT (default: the scene's)")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--save", help="also write the frame as a PNG (sRGB 8-bit, clamped, as speculum writes; "
                                   "the resolved frame with --msaa)")
    add_msaa_option(ap)
    ap.add_argument("--save-exr", help="also write the frame as a linear float OpenEXR")
    args = ap.parse_args()
    if args.frames < 1 or args.warmup < 0:
        ap.error("--frames must be at least 1 and --warmup at least 0")
    if args.msaa < 1:
        ap.error("--msaa must be at least 1")
    scene = Scene(args.scene)
    w, h = scene.size
    if args.size:
        try:
            w, h = (int(v) for v in args.size.lower().split("x"))
        except ValueError:
            ap.error("--size takes WIDTHxHEIGHT, e.g. 1280x720")
    sys.path.insert(0, os.path.abspath(args.bench_dir))
    import gl_reference as ref  # noqa: E402
    np = ref.np

    with tempfile.TemporaryDirectory(prefix="pbr-ibl-") as tmp:
        ibl = args.ibl_dir
        if ibl is None:
            if not os.access(args.speculum, os.X_OK):
                ap.error("%s is not an executable: run `cargo build --release`, pass --speculum "
                         "PATH or --ibl-dir DIR" % args.speculum)
            speculum_ibl(args.speculum, scene, tmp)
            ibl = tmp
        chain, kv = read_ktx2_cube(os.path.join(ibl, "specular.ktx2"), np)
        irradiance, _ = read_ktx2_cube(os.path.join(ibl, "irradiance.ktx2"), np)
        dfg = read_exr_rgb(os.path.join(ibl, "dfg.exr"), np)
        with open(os.path.join(ibl, "sh.json")) as fh:
            sh = np.array([c["rgb"] for c in json.load(fh)["coefficients"]], np.float32)
    if chain[0].shape[1] != scene.ibl_size or len(chain) != scene.ibl_levels:
        raise SystemExit("the IBL chain has %d levels from %d², the scene asks for %d from %d²"
                         % (len(chain), chain[0].shape[1], scene.ibl_levels, scene.ibl_size))
    if "speculum.ibl.roughness" not in kv:
        raise SystemExit("specular.ktx2 states no roughness convention: not speculum's chain?")

    r = ref.Renderer(w, h)  # the EGL context, llvmpipe checked
    GL = ref.GL
    fbo = float_fbo(GL, w, h)
    # With --msaa the frame is drawn multisampled (RGBA16F too) and resolved into `fbo`.
    draw_fbo = msaa_fbo(GL, w, h, args.msaa) if args.msaa > 1 else fbo
    internal = GL.GL_RGBA16F if args.texture_format == "rgba16f" else GL.GL_RGBA32F
    upload_cube(GL, chain, internal, 0, mipmapped=True)
    upload_cube(GL, irradiance, internal, 1, mipmapped=len(irradiance) > 1)
    upload_dfg(GL, dfg, 2)
    GL.glEnable(GL.GL_TEXTURE_CUBE_MAP_SEAMLESS)
    prog = r._compile(VS_MESH, FS_PBR)
    sky = r._compile(VS_FULLSCREEN, FS_SKY)
    meshes = {}
    for s in scene.spheres:
        key = (s["radius"], s["segments"], s["rings"])
        if key not in meshes:
            meshes[key] = sphere_vao(GL, np, ref, *key)
    empty_vao = GL.glGenVertexArrays(1)

    view = ref.look_at(scene.eye, scene.target, scene.up)
    viewproj = ref.perspective(scene.fov_y, w / h, scene.near, scene.far) @ view
    loc = lambda p, name: GL.glGetUniformLocation(p, name)  # noqa: E731
    GL.glUseProgram(prog)
    GL.glUniformMatrix4fv(loc(prog, "u_viewproj"), 1, GL.GL_TRUE, viewproj.astype(np.float32))
    GL.glUniform3f(loc(prog, "u_eye"), *scene.eye)
    GL.glUniform1i(loc(prog, "u_spec"), 0)
    GL.glUniform1i(loc(prog, "u_irr"), 1)
    GL.glUniform1i(loc(prog, "u_dfg"), 2)
    GL.glUniform1f(loc(prog, "u_max_lod"), float(len(chain) - 1))
    GL.glUniform1i(loc(prog, "u_diffuse_sh"), int(args.diffuse == "sh"))
    GL.glUniform3fv(loc(prog, "u_sh"), 9, sh)
    GL.glUniform1f(loc(prog, "u_diffuse_fresnel"), float(args.diffuse_fresnel))
    u_translate, u_base = loc(prog, "u_translate"), loc(prog, "u_base")
    u_metallic, u_rough, u_f0 = loc(prog, "u_metallic"), loc(prog, "u_roughness"), loc(prog, "u_f0_dielectric")
    GL.glUseProgram(sky)
    GL.glUniformMatrix4fv(loc(sky, "u_inv_viewproj"), 1, GL.GL_TRUE, np.linalg.inv(viewproj).astype(np.float32))
    GL.glUniform3f(loc(sky, "u_eye"), *scene.eye)
    GL.glUniform1i(loc(sky, "u_spec"), 0)
    GL.glFinish()
    err = GL.glGetError()
    if err != GL.GL_NO_ERROR:
        raise SystemExit("GL error 0x%x while setting up" % err)

    def frame():
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, draw_fbo)
        GL.glViewport(0, 0, w, h)
        GL.glClearColor(0.0, 0.0, 0.0, 1.0)
        GL.glClearDepth(1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT | GL.GL_STENCIL_BUFFER_BIT)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glCullFace(GL.GL_BACK)
        GL.glFrontFace(GL.GL_CCW)
        GL.glUseProgram(prog)
        for s in scene.spheres:
            GL.glUniform3f(u_translate, *s["translate"])
            GL.glUniform3f(u_base, *s["base"])
            GL.glUniform1f(u_metallic, s["metallic"])
            GL.glUniform1f(u_rough, s["roughness"])
            GL.glUniform1f(u_f0, s["f0_dielectric"])
            vao, count = meshes[(s["radius"], s["segments"], s["rings"])]
            GL.glBindVertexArray(vao)
            GL.glDrawElements(GL.GL_TRIANGLES, count, GL.GL_UNSIGNED_INT, None)
        GL.glUseProgram(sky)  # the sky last, at the far plane, where nothing was drawn
        GL.glDepthFunc(GL.GL_LEQUAL)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glBindVertexArray(empty_vao)
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, 3)
        if args.msaa > 1:
            resolve(GL, draw_fbo, fbo, w, h)

    times = time_frames(GL, frame, args.warmup, args.frames)
    err = GL.glGetError()
    if err != GL.GL_NO_ERROR:
        raise SystemExit("GL error 0x%x while drawing" % err)
    if args.save or args.save_exr:
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, fbo)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 4)
        buf = GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_FLOAT)
        rgb = np.frombuffer(buf, np.float32).reshape(h, w, 3)[::-1]  # GL rows run bottom-up
        if args.save:
            from PIL import Image
            Image.fromarray(srgb8(rgb, np)).save(args.save)
        if args.save_exr:
            import OpenEXR
            header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
            OpenEXR.File(header, {"RGB": np.ascontiguousarray(rgb)}).write(args.save_exr)
    tris = sum(meshes[(s["radius"], s["segments"], s["rings"])][1] // 3 for s in scene.spheres)
    print("pbr %dx%d, %dx MSAA, %d spheres (%d triangles), chain %d² x %d levels %s, diffuse %s%s, LP_NUM_THREADS=%s: "
          "min %.2f ms, median %.2f ms, max %.2f ms per frame"
          % (w, h, args.msaa, len(scene.spheres), tris, chain[0].shape[1], len(chain), args.texture_format.upper(),
             args.diffuse, " x (1 - E)" if args.diffuse_fresnel else "", os.environ.get("LP_NUM_THREADS", "(unset)"), min(times), statistics.median(times), max(times)))
    print("median_ms=%.3f" % statistics.median(times))


if __name__ == "__main__":
    main()
