#!/usr/bin/env python3
"""The tone mappers of crates/tonemap, transcribed independently from their reference GLSL
into plain Python (float64, no dependencies), printing the table that
crates/tonemap/tests/reference.rs checks the Rust operators against.

Sources (each function below follows its source line by line):
- reinhard: three.js ReinhardToneMapping (per channel x / (1 + x)), Reinhard et al. 2002,
  "Photographic Tone Reproduction for Digital Images", eq. 3 applied to each channel.
- aces: three.js ACESFilmicToneMapping (src/renderers/shaders/ShaderChunk/
  tonemapping_pars_fragment.glsl.js): the input scaled by 1/0.6, Stephen Hill's fit
  (RRTAndODTFit) between the sRGB -> AP1 (RRT_SAT) and ODT_SAT -> sRGB matrices.
- agx: three.js AgXToneMapping (same file): sRGB -> Rec.2020, AgX inset matrix, log2
  encoding over [-12.47393, 4.026069] EV, the 6th-order polynomial sigmoid fit
  (agxDefaultContrastApprox), the outset matrix (inverse of AgXOutsetMatrixInv), 2.2 power,
  Rec.2020 -> sRGB.
- pbr-neutral: KhronosGroup/ToneMapping, PBR_Neutral/pbrNeutral.glsl
  (startCompression = 0.8 - 0.04, desaturation = 0.15).

GLSL's mat3(a, b, c) takes *columns*; the matrices are written here as GLSL gives them and
turned into rows by `cols()`, so a transcription slip in either place shows as a mismatch.

Usage: python3 scripts/tonemap-reference.py   (prints Rust array literals)
"""


def cols(a, b, c):
    """A matrix from three GLSL columns, as a list of rows."""
    return [[a[0], b[0], c[0]], [a[1], b[1], c[1]], [a[2], b[2], c[2]]]


def rows(a, b, c):
    return [list(a), list(b), list(c)]


def mul(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def inverse(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    adj = [
        [e * i - f * h, c * h - b * i, b * f - c * e],
        [f * g - d * i, a * i - c * g, c * d - a * f],
        [d * h - e * g, b * g - a * h, a * e - b * d],
    ]
    return [[x / det for x in r] for r in adj]


def clamp(x, lo, hi):
    return min(max(x, lo), hi)


def none(c):
    return [clamp(x, 0.0, 1.0) for x in c]


def reinhard(c):
    return [clamp(x / (1.0 + x), 0.0, 1.0) for x in c]


ACES_IN = cols((0.59719, 0.07600, 0.02840), (0.35458, 0.90834, 0.13383), (0.04823, 0.01566, 0.83777))
ACES_OUT = cols((1.60475, -0.10208, -0.00327), (-0.53108, 1.10813, -0.07276), (-0.07367, -0.00605, 1.07602))


def rrt_odt_fit(v):
    a = [x * (x + 0.0245786) - 0.000090537 for x in v]
    b = [x * (0.983729 * x + 0.4329510) + 0.238081 for x in v]
    return [p / q for p, q in zip(a, b)]


def aces(c):
    c = [x / 0.6 for x in c]
    c = mul(ACES_IN, c)
    c = rrt_odt_fit(c)
    c = mul(ACES_OUT, c)
    return [clamp(x, 0.0, 1.0) for x in c]


REC2020_TO_SRGB = transpose(cols((1.6605, -0.5876, -0.0728), (-0.1246, 1.1329, -0.0083), (-0.0182, -0.1006, 1.1187)))
SRGB_TO_REC2020 = inverse(REC2020_TO_SRGB)
AGX_INSET = cols(
    (0.856627153315983, 0.137318972929847, 0.11189821299995),
    (0.0951212405381588, 0.761241990602591, 0.0767994186031903),
    (0.0482516061458583, 0.101439036467562, 0.811302368396859),
)
AGX_OUTSET = inverse(
    cols(
        (0.899796955911611, 0.11142098895748, 0.11142098895748),
        (0.0871996192028351, 0.875575586156966, 0.0871996192028349),
        (0.013003424885555, 0.0130034248855548, 0.801379391839686),
    )
)
AGX_MIN_EV = -12.47393
AGX_MAX_EV = 4.026069


def agx_contrast(x):
    x2 = x * x
    x4 = x2 * x2
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232


def agx(c):
    import math

    v = mul(SRGB_TO_REC2020, c)
    v = [max(0.0, x) for x in v]
    v = mul(AGX_INSET, v)
    v = [max(x, 1e-10) for x in v]
    v = [math.log2(x) for x in v]
    v = [(x - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV) for x in v]
    v = [clamp(x, 0.0, 1.0) for x in v]
    v = [agx_contrast(x) for x in v]
    v = mul(AGX_OUTSET, v)
    v = [max(0.0, x) ** 2.2 for x in v]
    v = mul(REC2020_TO_SRGB, v)
    # three.js leaves the clamp to the framebuffer; speculum clamps every operator's output.
    return [clamp(x, 0.0, 1.0) for x in v]


def pbr_neutral(c):
    start = 0.8 - 0.04
    desat = 0.15
    x = min(c)
    offset = x - 6.25 * x * x if x < 0.08 else 0.04
    c = [v - offset for v in c]
    peak = max(c)
    if peak < start:
        return [clamp(v, 0.0, 1.0) for v in c]
    d = 1.0 - start
    new_peak = 1.0 - d * d / (peak + d - start)
    c = [v * new_peak / peak for v in c]
    g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0)
    c = [v * (1.0 - g) + new_peak * g for v in c]
    return [clamp(v, 0.0, 1.0) for v in c]


INPUTS = [
    (0.0, 0.0, 0.0),
    (0.01, 0.01, 0.01),
    (0.05, 0.05, 0.05),
    (0.18, 0.18, 0.18),
    (0.5, 0.5, 0.5),
    (0.76, 0.76, 0.76),
    (1.0, 1.0, 1.0),
    (2.0, 2.0, 2.0),
    (4.0, 4.0, 4.0),
    (16.0, 16.0, 16.0),
    (100.0, 100.0, 100.0),
    (0.8, 0.2, 0.05),
    (2.0, 0.5, 0.1),
    (0.1, 0.4, 1.5),
    (0.03, 0.06, 0.02),
    (10.0, 1.0, 0.1),
    (0.3, 0.7, 0.2),
]

OPERATORS = [("none", none), ("reinhard", reinhard), ("aces", aces), ("agx", agx), ("pbr-neutral", pbr_neutral)]


def main():
    print("// Generated by scripts/tonemap-reference.py: (operator, input, output).")
    print("const REFERENCE: &[(&str, [f32; 3], [f32; 3])] = &[")
    for name, op in OPERATORS:
        for c in INPUTS:
            out = op(list(c))
            fmt = lambda v: "[" + ", ".join(f"{x:.9}" if x != int(x) else f"{x:.1f}" for x in v) + "]"
            print(f'    ("{name}", {fmt(c)}, {fmt(out)}),')
    print("];")


if __name__ == "__main__":
    main()
