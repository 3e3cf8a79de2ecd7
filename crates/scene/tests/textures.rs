//! Material textures against hand-computed oracles: GL's wrap modes and filters (texel
//! values worked out by hand), the level of detail against the GL 4.6 formula (§8.14), the
//! mip chain's sizes and means, the sRGB EOTF, the 4-lane lookups bit for bit against the
//! scalar ones, `KHR_texture_transform`, and MikkTSpace tangents against dP/du.
#![allow(clippy::needless_range_loop)] // lane k of several arrays side by side

use std::f32::consts::FRAC_PI_2;
use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};
use scene::Mesh;
use scene::texture::{
    MagFilter, MinFilter, TexCoords, TexCoords4, Texture, TextureRef, TextureSampler,
    TextureTransform, Wrap, srgb_to_linear,
};

fn sampler(wrap: Wrap, mag: MagFilter, min: MinFilter) -> TextureSampler {
    TextureSampler {
        wrap_s: wrap,
        wrap_t: wrap,
        mag,
        min,
    }
}

/// A `w` x `h` texture whose texel (i, j) holds `f(i, j)` in every channel.
fn texture(w: u32, h: u32, s: TextureSampler, f: impl Fn(u32, u32) -> f32) -> Texture {
    let texels = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| Vec4::splat(f(i, j)))
        .collect();
    Texture::new("test", w, h, texels, s).expect("valid texture")
}

const MIN_FILTERS: [MinFilter; 6] = [
    MinFilter::Nearest,
    MinFilter::Linear,
    MinFilter::NearestMipmapNearest,
    MinFilter::LinearMipmapNearest,
    MinFilter::NearestMipmapLinear,
    MinFilter::LinearMipmapLinear,
];
const WRAPS: [Wrap; 3] = [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat];

#[test]
fn nearest_wraps_as_gl_table_8_20() {
    // A 4x1 row 0 1 2 3. u · 4 = x; nearest reads wrap(⌊x⌋). Mirrored repeat reads the row
    // as … 3 2 1 0 | 0 1 2 3 | 3 2 1 0 | 0 1 2 3 …
    let cases: [(f32, [f32; 3]); 7] = [
        // u       repeat, clamp, mirrored
        (0.3, [1.0, 1.0, 1.0]),   // x 1.2 → 1
        (-0.1, [3.0, 0.0, 0.0]),  // x −0.4 → −1
        (-0.3, [2.0, 0.0, 1.0]),  // x −1.2 → −2
        (1.1, [0.0, 3.0, 3.0]),   // x 4.4 → 4
        (1.6, [2.0, 3.0, 1.0]),   // x 6.4 → 6
        (2.1, [0.0, 3.0, 0.0]),   // x 8.4 → 8
        (-1.05, [3.0, 0.0, 3.0]), // x −4.2 → −5
    ];
    for (k, wrap) in WRAPS.into_iter().enumerate() {
        let t = texture(
            4,
            1,
            sampler(wrap, MagFilter::Nearest, MinFilter::Nearest),
            |i, _| i as f32,
        );
        for (u, want) in cases {
            let got = t.sample(Vec2::new(u, 0.5)).x;
            assert_eq!(got, want[k], "{wrap:?} u = {u}");
        }
    }
}

#[test]
fn linear_weights_the_four_texels_around_u_minus_a_half() {
    // Row 0 1 2 3: at x = 1.25, x − ½ = 0.75 → texels 0 and 1, α = 0.75 → 0.75.
    // At u = 0 (x − ½ = −½): texels −1 and 0 at α = ½: repeat (3 + 0)/2, clamp 0,
    // mirrored (0 + 0)/2. At u = 1 (x − ½ = 3.5): texels 3 and 4: repeat (3 + 0)/2,
    // clamp 3, mirrored (3 + 3)/2.
    let want = [(1.5, 1.5), (0.0, 3.0), (0.0, 3.0)];
    for (k, wrap) in WRAPS.into_iter().enumerate() {
        let t = texture(
            4,
            1,
            sampler(wrap, MagFilter::Linear, MinFilter::Linear),
            |i, _| i as f32,
        );
        assert_eq!(t.sample(Vec2::new(1.25 / 4.0, 0.5)).x, 0.75, "{wrap:?}");
        assert_eq!(t.sample(Vec2::new(0.0, 0.5)).x, want[k].0, "{wrap:?} u 0");
        assert_eq!(t.sample(Vec2::new(1.0, 0.5)).x, want[k].1, "{wrap:?} u 1");
    }
    // 2D, clamped: texels 0 1 / 2 3 (row 0 on top, v = 0). At the centre all four weigh
    // ¼ → 1.5; at (0.375, 0.625): x − ½ = 0.25, y − ½ = 0.75 →
    // 0·0.75·0.25 + 1·0.25·0.25 + 2·0.75·0.75 + 3·0.25·0.75 = 0.0625 + 1.125 + 0.5625 = 1.75.
    let t = texture(
        2,
        2,
        sampler(Wrap::ClampToEdge, MagFilter::Linear, MinFilter::Linear),
        |i, j| (i + 2 * j) as f32,
    );
    assert_eq!(t.sample(Vec2::new(0.5, 0.5)).x, 1.5);
    assert!((t.sample(Vec2::new(0.375, 0.625)).x - 1.75).abs() < 1e-6);
    // Row 0 is v = 0: the top-left texel at small v, the bottom row at large v.
    let n = texture(
        2,
        2,
        sampler(Wrap::ClampToEdge, MagFilter::Nearest, MinFilter::Nearest),
        |i, j| (i + 2 * j) as f32,
    );
    assert_eq!(n.sample(Vec2::new(0.1, 0.1)).x, 0.0);
    assert_eq!(n.sample(Vec2::new(0.9, 0.9)).x, 3.0);
    assert_eq!(n.sample(Vec2::new(0.1, 0.9)).x, 2.0);
}

#[test]
fn mip_sizes_follow_gl_and_every_level_keeps_the_mean() {
    // A checker of 8-texel squares, 0.2 and 0.8: every level's mean is 0.5, and levels
    // down to 8x8 texels are still exact two-value checkers averaged to 0.5 below.
    let s = sampler(
        Wrap::Repeat,
        MagFilter::Linear,
        MinFilter::LinearMipmapLinear,
    );
    let t = texture(
        64,
        64,
        s,
        |i, j| {
            if (i / 8 + j / 8) % 2 == 0 { 0.2 } else { 0.8 }
        },
    );
    assert_eq!(t.level_count(), 7, "64 → 32 → … → 1");
    for d in 0..t.level_count() {
        let (w, h, texels) = t.level(d);
        assert_eq!((w, h), (64 >> d, 64 >> d));
        let mean: f32 = texels.iter().map(|t| t.x).sum::<f32>() / texels.len() as f32;
        assert!((mean - 0.5).abs() < 1e-6, "level {d}: mean {mean}");
    }
    // Level 3 (8x8) is the checker one texel per square; level 4 (4x4) averages 2x2
    // squares, two of each value: 0.5 everywhere.
    let (_, _, l3) = t.level(3);
    assert!((l3[0].x - 0.2).abs() < 1e-6 && (l3[1].x - 0.8).abs() < 1e-6);
    let (_, _, l4) = t.level(4);
    assert!(l4.iter().all(|t| (t.x - 0.5).abs() < 1e-6));
    // Odd, non-square sizes: 37x23 → 18x11 → 9x5 → 4x2 → 2x1 → 1x1, each max(1, n >> 1),
    // and the box filter keeps the mean of arbitrary texels.
    let odd = texture(37, 23, s, |i, j| ((i * 7 + j * 13) % 17) as f32 / 16.0);
    let sizes: Vec<(u32, u32)> = (0..odd.level_count())
        .map(|d| (odd.level(d).0, odd.level(d).1))
        .collect();
    assert_eq!(sizes, [(37, 23), (18, 11), (9, 5), (4, 2), (2, 1), (1, 1)]);
    let mean0: f64 = odd.texels.iter().map(|t| t.x as f64).sum::<f64>() / (37.0 * 23.0);
    for d in 1..odd.level_count() {
        let (_, _, texels) = odd.level(d);
        let mean: f64 = texels.iter().map(|t| t.x as f64).sum::<f64>() / texels.len() as f64;
        assert!((mean - mean0).abs() < 2e-6, "level {d}: {mean} vs {mean0}");
    }
    // A filter without mips builds none.
    let flat = texture(
        16,
        16,
        sampler(Wrap::Repeat, MagFilter::Linear, MinFilter::Linear),
        |_, _| 1.0,
    );
    assert!(flat.mips.is_empty());
}

#[test]
fn level_of_detail_is_gl_formula() {
    let s = sampler(
        Wrap::Repeat,
        MagFilter::Linear,
        MinFilter::LinearMipmapLinear,
    );
    let t = texture(64, 32, s, |i, j| ((i * 5 + j * 3) % 11) as f32);
    // The GL formula in f64 on known and pseudo-random derivatives.
    let mut x = 0x1234_5678u32;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        (x as f32 / u32::MAX as f32 - 0.5) * 0.2
    };
    for _ in 0..200 {
        let (dx, dy) = (Vec2::new(rnd(), rnd()), Vec2::new(rnd(), rnd()));
        let (w, h) = (64.0f64, 32.0f64);
        let rx = ((dx.x as f64 * w).powi(2) + (dx.y as f64 * h).powi(2)).sqrt();
        let ry = ((dy.x as f64 * w).powi(2) + (dy.y as f64 * h).powi(2)).sqrt();
        let want = rx.max(ry).log2();
        let got = t.lod(dx, dy) as f64;
        assert!((got - want).abs() < 1e-5, "{dx} {dy}: {got} vs {want}");
    }
    // A 2x minification is level 1 exactly: the lookup is level 1's bilinear value.
    let dx = Vec2::new(2.0 / 64.0, 0.0);
    let dy = Vec2::new(0.0, 1.0 / 32.0);
    assert_eq!(t.lod(dx, dy), 1.0);
    let (w1, h1, l1) = t.level(1);
    assert_eq!((w1, h1), (32, 16));
    // At the centre of level-1 texel (5, 3) the bilinear weights are 1 on it.
    let uv = Vec2::new(5.5 / 32.0, 3.5 / 16.0);
    assert_eq!(t.sample_grad(uv, dx, dy), l1[3 * 32 + 5]);
    // 2^1.5 minification: trilinear halfway between levels 1 and 2.
    let k = 2f32.powf(1.5);
    let dx = Vec2::new(k / 64.0, 0.0);
    assert!((t.lod(dx, dy) - 1.5).abs() < 1e-6);
    let uv = Vec2::new(0.3, 0.6);
    let halfway = 0.5 * (t.sample_lod(uv, 1.0) + t.sample_lod(uv, 2.0));
    let got = t.sample_grad(uv, dx, dy);
    assert!(
        (got - halfway).abs().max_element() < 1e-4,
        "{got} vs {halfway}"
    );
    // Magnification (λ ≤ 0) reads level 0 with the mag filter, as `sample` does.
    let tiny = Vec2::new(0.1 / 64.0, 0.0);
    assert_eq!(t.sample_grad(uv, tiny, tiny), t.sample(uv));
    // Beyond the chain: the 1x1 level, the image's mean.
    let (_, _, last) = t.level(t.level_count() - 1);
    assert_eq!(t.sample_grad(uv, Vec2::new(100.0, 0.0), dy), last[0]);
}

#[test]
fn mipmap_nearest_picks_ceil_lambda_plus_half_minus_one_and_c_is_half() {
    // Each level filled with its index (built by hand: the chain of a constant image is
    // constant, so overwrite each level).
    let check = |min: MinFilter, mag: MagFilter, lambda: f32| {
        let mut t = texture(16, 16, sampler(Wrap::Repeat, mag, min), |_, _| 0.0);
        for (d, m) in t.mips.iter_mut().enumerate() {
            m.texels.fill(Vec4::splat((d + 1) as f32));
        }
        let rho = 2f32.powf(lambda);
        t.sample_grad(Vec2::splat(0.3), Vec2::new(rho / 16.0, 0.0), Vec2::ZERO)
            .x
    };
    // d = ⌈λ + ½⌉ − 1: λ 1.4 → 1, 1.6 → 2, 0.6 → 1, 9 → 4 (the last level).
    for (lambda, want) in [(1.4, 1.0), (1.6, 2.0), (0.6, 1.0), (9.0, 4.0)] {
        let got = check(MinFilter::NearestMipmapNearest, MagFilter::Nearest, lambda);
        assert_eq!(got, want, "λ {lambda}");
    }
    // *_MIPMAP_LINEAR: ⌊λ⌋ and ⌊λ⌋ + 1 by frac(λ): λ 1.25 → 1.25.
    let got = check(MinFilter::NearestMipmapLinear, MagFilter::Nearest, 1.25);
    assert!((got - 1.25).abs() < 1e-5, "{got}");
    // c = 0.5 for LINEAR magnification with a NEAREST_MIPMAP_* minification: λ 0.4 is
    // still magnification (level 0); with NEAREST magnification c = 0, so λ 0.4 is
    // minification with d = ⌈0.9⌉ − 1 = 0, and λ 0.6 reads level 1 in both.
    assert_eq!(
        check(MinFilter::NearestMipmapNearest, MagFilter::Linear, 0.4),
        0.0
    );
    assert_eq!(
        check(MinFilter::NearestMipmapNearest, MagFilter::Nearest, 0.4),
        0.0
    );
    assert_eq!(
        check(MinFilter::NearestMipmapNearest, MagFilter::Linear, 0.6),
        1.0
    );
    assert_eq!(
        TextureSampler {
            mag: MagFilter::Linear,
            min: MinFilter::NearestMipmapLinear,
            ..TextureSampler::default()
        }
        .mag_threshold(),
        0.5
    );
    assert_eq!(TextureSampler::default().mag_threshold(), 0.0);
}

#[test]
fn srgb_decodes_with_the_exact_eotf() {
    // IEC 61966-2-1: 0.5 coded is ((0.5 + 0.055)/1.055)^2.4 = 0.21404.
    assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-6);
    assert_eq!(srgb_to_linear(0.0), 0.0);
    assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-7);
    // The linear segment below 0.04045: c / 12.92.
    assert!((srgb_to_linear(0.04) - 0.04 / 12.92).abs() < 1e-9);
    let s = sampler(Wrap::Repeat, MagFilter::Nearest, MinFilter::Nearest);
    let bytes = [128u8, 255, 0, 128, 10, 64, 200, 255];
    let t = Texture::from_rgba8("t", 2, 1, &bytes, true, s).unwrap();
    // Byte 128 is 0.50196 coded: 0.21586; alpha stays linear, 128/255.
    assert!((t.texels[0].x - 0.215_861).abs() < 1e-6, "{}", t.texels[0]);
    assert_eq!(t.texels[0].y, 1.0);
    assert_eq!(t.texels[0].w, 128.0 / 255.0);
    for (k, &b) in bytes[4..7].iter().enumerate() {
        let want = srgb_to_linear(b as f32 / 255.0);
        assert_eq!(t.texels[1][k], want);
    }
    let lin = Texture::from_rgba8("t", 2, 1, &bytes, false, s).unwrap();
    assert_eq!(lin.texels[0].x, 128.0 / 255.0);
    // Wrong sizes are errors, not panics.
    assert!(Texture::from_rgba8("t", 3, 1, &bytes, true, s).is_err());
    assert!(Texture::from_rgba8("t", 0, 1, &[], true, s).is_err());
    assert!(Texture::new("t", 1, 1, vec![Vec4::NAN], s).is_err());
}

/// Pseudo-random numbers in [−r, r].
struct Rng(u32);
impl Rng {
    fn next(&mut self, r: f32) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 as f32 / u32::MAX as f32 * 2.0 - 1.0) * r
    }
    fn vec4(&mut self, r: f32) -> Vec4 {
        Vec4::new(self.next(r), self.next(r), self.next(r), self.next(r))
    }
}

#[test]
fn four_lanes_are_bit_identical_to_one_lookup() {
    let mut rng = Rng(0x9e37_79b9);
    for wrap in WRAPS {
        for mag in [MagFilter::Nearest, MagFilter::Linear] {
            for min in MIN_FILTERS {
                let t = texture(23, 16, sampler(wrap, mag, min), |i, j| {
                    ((i * 31 + j * 17) % 13) as f32 / 12.0
                });
                for _ in 0..300 {
                    let (u, v) = (rng.vec4(3.0), rng.vec4(3.0));
                    // Footprints from magnified to far beyond the chain.
                    let scale = 2f32.powf(rng.next(6.0)) / 16.0;
                    let d: [Vec4; 4] = std::array::from_fn(|_| rng.vec4(scale));
                    let lanes = t.sample4_grad(u, v, d[0], d[1], d[2], d[3]);
                    for k in 0..4 {
                        let one = t.sample_grad(
                            Vec2::new(u[k], v[k]),
                            Vec2::new(d[0][k], d[1][k]),
                            Vec2::new(d[2][k], d[3][k]),
                        );
                        assert_eq!(
                            lanes[k].to_array().map(f32::to_bits),
                            one.to_array().map(f32::to_bits),
                            "{wrap:?} {mag:?} {min:?} lane {k}"
                        );
                    }
                }
                // Hostile input: NaN and huge coordinates, zero and infinite derivatives.
                let bad = Vec4::new(f32::NAN, 1e30, -f32::INFINITY, 0.5);
                let zero = Vec4::ZERO;
                let inf = Vec4::splat(f32::INFINITY);
                for (dx, dy) in [(zero, zero), (inf, zero), (bad, bad)] {
                    let lanes = t.sample4_grad(bad, bad, dx, dy, dx, dy);
                    for k in 0..4 {
                        let one = t.sample_grad(
                            Vec2::splat(bad[k]),
                            Vec2::new(dx[k], dy[k]),
                            Vec2::new(dx[k], dy[k]),
                        );
                        assert_eq!(
                            lanes[k].to_array().map(f32::to_bits),
                            one.to_array().map(f32::to_bits)
                        );
                        assert!(one.is_finite());
                    }
                }
            }
        }
    }
}

#[test]
fn texture_transform_picks_the_set_and_transforms_points_and_derivatives() {
    let t = Arc::new(texture(
        4,
        4,
        sampler(
            Wrap::Repeat,
            MagFilter::Linear,
            MinFilter::LinearMipmapLinear,
        ),
        |i, j| (i + 4 * j) as f32,
    ));
    let rotate = TextureTransform {
        rotation: FRAC_PI_2,
        ..TextureTransform::default()
    };
    // Counter-clockwise in uv space with v down: u' = cos·u + sin·v, v' = −sin·u + cos·v,
    // so (1, 0) → (0, −1) and (0, 1) → (1, 0).
    assert!((rotate.apply(Vec2::X) - Vec2::new(0.0, -1.0)).length() < 1e-6);
    assert!((rotate.apply(Vec2::Y) - Vec2::X).length() < 1e-6);
    // T · R · S: scale first, then rotate, then offset; the matrix says the same.
    let full = TextureTransform {
        offset: Vec2::new(0.25, 0.5),
        rotation: FRAC_PI_2,
        scale: Vec2::new(2.0, 3.0),
    };
    let p = Vec2::new(0.1, 0.2);
    let want = Vec2::new(3.0 * 0.2, -2.0 * 0.1) + Vec2::new(0.25, 0.5);
    assert!((full.apply(p) - want).length() < 1e-6);
    assert!((full.matrix().transform_point2(p) - want).length() < 1e-6);
    // Derivatives: the linear part only (no offset).
    assert!((full.apply_vector(p) - Vec2::new(0.6, -0.2)).length() < 1e-6);
    // The set: tex_coord 1 reads uv1.
    let r = TextureRef {
        texture: t.clone(),
        tex_coord: 1,
        transform: Some(full),
    };
    let (uv0, uv1) = (Vec2::new(0.9, 0.9), p);
    assert_eq!(r.uv(uv0, uv1), full.apply(uv1));
    assert_eq!(r.duv(Vec2::X), full.apply_vector(Vec2::X));
    let plain = TextureRef {
        texture: t.clone(),
        tex_coord: 0,
        transform: None,
    };
    assert_eq!(plain.uv(uv0, uv1), uv0);
    // The lane versions, bit for bit.
    let mut rng = Rng(7);
    for _ in 0..100 {
        let tc4 = TexCoords4 {
            u: [rng.vec4(2.0), rng.vec4(2.0)],
            v: [rng.vec4(2.0), rng.vec4(2.0)],
            dudx: [rng.vec4(0.3), rng.vec4(0.3)],
            dvdx: [rng.vec4(0.3), rng.vec4(0.3)],
            dudy: [rng.vec4(0.3), rng.vec4(0.3)],
            dvdy: [rng.vec4(0.3), rng.vec4(0.3)],
        };
        for tr in [&r, &plain] {
            let lanes = tr.sample4(&tc4);
            for k in 0..4 {
                let tc = TexCoords {
                    uv: [0, 1].map(|s| Vec2::new(tc4.u[s][k], tc4.v[s][k])),
                    duv_dx: [0, 1].map(|s| Vec2::new(tc4.dudx[s][k], tc4.dvdx[s][k])),
                    duv_dy: [0, 1].map(|s| Vec2::new(tc4.dudy[s][k], tc4.dvdy[s][k])),
                };
                assert_eq!(
                    lanes[k].to_array().map(f32::to_bits),
                    tr.sample(&tc).to_array().map(f32::to_bits)
                );
            }
        }
    }
}

#[test]
fn mikktspace_tangents_are_dp_du() {
    // A planar patch P(u, v) = u a + v b (a, b not orthogonal): dP/du = a exactly, and the
    // bitangent w · (n × t) points toward decreasing v (glTF's image up), −b's side:
    // w = −1 here, +1 with v mirrored.
    let a = Vec3::new(2.0, 1.0, 0.0);
    let b = Vec3::new(-0.5, 1.5, 0.0);
    for mirrored in [false, true] {
        let uvs = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let positions: Vec<Vec3> = uvs
            .iter()
            .map(|uv| uv.x * a + if mirrored { -uv.y } else { uv.y } * b)
            .collect();
        let tris = if mirrored {
            vec![[0, 2, 1], [0, 3, 2]]
        } else {
            vec![[0, 1, 2], [0, 2, 3]]
        };
        let mut m = Mesh::with_smooth_normals(positions, Some(uvs), tris).unwrap();
        m.generate_tangents().unwrap();
        let t = m.tangents.as_ref().unwrap();
        assert_eq!(t.len(), 4, "a flat patch needs no split vertex");
        for (k, tk) in t.iter().enumerate() {
            assert!(
                (tk.truncate() - a.normalize()).length() < 1e-5,
                "{mirrored}: tangent {k} {tk}"
            );
            assert_eq!(tk.w, if mirrored { 1.0 } else { -1.0 }, "{mirrored}");
        }
    }
    // The UV sphere: u = j / segments runs along φ, so the tangent is ∂P/∂φ normalized,
    // (cos φ, 0, −sin φ), at every vertex but the poles' rings (whose corners average in
    // the pole triangles, where u is degenerate) and the seam's (whose triangles lie on one
    // side only, so their chords lean by half a segment); v runs south, so the bitangent
    // points north, along n × t: w = +1.
    let mut s = scene::mesh::primitives::uv_sphere(1.0, 32, 16);
    s.generate_tangents().unwrap();
    s.validate().unwrap();
    let t = s.tangents.as_ref().unwrap();
    let mut checked = 0;
    for (p, tk) in s.positions.iter().zip(t) {
        if p.y.abs() > 0.95 || (p.x.abs() < 1e-4 && p.z > 0.0) {
            continue;
        }
        assert_eq!(tk.w, 1.0, "{p}");
        let phi = p.x.atan2(p.z);
        let want = Vec3::new(phi.cos(), 0.0, -phi.sin());
        assert!(
            (tk.truncate() - want).length() < 0.02,
            "{p}: {tk} vs {want}"
        );
        checked += 1;
    }
    assert!(checked > 400, "{checked}");
    // No uvs: an error, not a panic.
    let mut bare =
        Mesh::with_smooth_normals(vec![Vec3::ZERO, Vec3::X, Vec3::Y], None, vec![[0, 1, 2]])
            .unwrap();
    assert!(bare.generate_tangents().is_err());
}

#[test]
fn tangents_are_validated_like_normals() {
    let mut m = scene::mesh::primitives::unit_box();
    m.generate_tangents().unwrap();
    m.validate().unwrap();
    let good = m.clone();
    m.tangents.as_mut().unwrap()[3].w = 0.5;
    assert!(m.validate().unwrap_err().to_string().contains("tangent 3"));
    let mut m = good.clone();
    m.tangents.as_mut().unwrap()[1] = Vec4::new(2.0, 0.0, 0.0, 1.0);
    assert!(m.validate().is_err());
    let mut m = good.clone();
    m.tangents.as_mut().unwrap().pop();
    assert!(m.validate().is_err());
    let mut m = good.clone();
    m.uvs1 = Some(vec![Vec2::NAN; m.positions.len()]);
    assert!(m.validate().is_err());
    // A mirroring transform keeps the bitangent: w flips with the winding.
    let mut m = good.clone();
    m.transform(glam::Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
    m.validate().unwrap();
    for (a, b) in m
        .tangents
        .as_ref()
        .unwrap()
        .iter()
        .zip(good.tangents.as_ref().unwrap())
    {
        assert_eq!(a.w, -b.w);
    }
}

/// A 1x1 texture of `c` (coded), nearest, no mips.
fn constant(c: Vec4) -> TextureRef {
    TextureRef {
        texture: Arc::new(
            Texture::new(
                "c",
                1,
                1,
                vec![c],
                sampler(Wrap::Repeat, MagFilter::Nearest, MinFilter::Nearest),
            )
            .unwrap(),
        ),
        tex_coord: 0,
        transform: None,
    }
}

#[test]
fn pbr_textures_multiply_their_factors_and_the_normal_map_tilts_in_the_tangent_frame() {
    use scene::Pbr;
    let mut m = Pbr {
        base_color: Vec3::new(0.8, 0.5, 1.0),
        metallic: 0.5,
        roughness: 0.6,
        emissive: Vec3::new(2.0, 1.0, 0.0),
        occlusion_strength: 0.5,
        transmission: 0.4,
        normal_scale: 1.0,
        ..Pbr::default()
    };
    let tc = TexCoords::default();
    // Without textures: the factors.
    let p = m.sample_at(&tc);
    assert_eq!(p.sample.base_color, m.base_color);
    assert_eq!((p.occlusion, p.transmission), (1.0, 0.4));
    m.textures.base_color = Some(constant(Vec4::new(0.5, 0.5, 0.25, 1.0)));
    m.textures.metallic_roughness = Some(constant(Vec4::new(0.0, 0.5, 0.25, 1.0)));
    m.textures.occlusion = Some(constant(Vec4::new(0.2, 0.0, 0.0, 1.0)));
    m.textures.emissive = Some(constant(Vec4::new(0.5, 1.0, 1.0, 1.0)));
    m.textures.transmission = Some(constant(Vec4::new(0.5, 0.0, 0.0, 1.0)));
    let p = m.sample_at(&tc);
    assert_eq!(p.sample.base_color, Vec3::new(0.4, 0.25, 0.25));
    assert_eq!((p.sample.roughness, p.sample.metallic), (0.3, 0.125));
    // 1 + 0.5 (0.2 − 1) = 0.6.
    assert!((p.occlusion - 0.6).abs() < 1e-6);
    assert_eq!(p.emissive, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(p.transmission, 0.2);
    // The normal map: (0.5, 0.5, 1) is the unperturbed normal; (1, 0.5, 0.5) is +t;
    // (0.5, 1, 0.5) is +b = w (n × t).
    let n = Vec3::Z;
    let tangent = Vec4::new(1.0, 0.0, 0.0, -1.0);
    assert_eq!(m.shading_normal(n, tangent, &tc), n, "no normal texture");
    for (c, want) in [
        (Vec4::new(0.5, 0.5, 1.0, 1.0), n),
        (Vec4::new(1.0, 0.5, 0.5, 1.0), Vec3::X),
        (Vec4::new(0.5, 1.0, 0.5, 1.0), -Vec3::Y), // w = −1: b = −(z × x)
    ] {
        m.textures.normal = Some(constant(c));
        let got = m.shading_normal(n, tangent, &tc);
        assert!((got - want).length() < 1e-6, "{c}: {got}");
    }
    // A 45° tilt toward +t, halved by normal_scale 0.5: atan(0.5).
    m.textures.normal = Some(constant(Vec4::new(1.0, 0.5, 1.0, 1.0)));
    m.normal_scale = 0.5;
    let got = m.shading_normal(n, tangent, &tc);
    assert!((got - Vec3::new(0.5, 0.0, 1.0).normalize()).length() < 1e-6);
    // Four lanes, bit for bit.
    m.textures.normal = Some(TextureRef {
        texture: Arc::new(texture(8, 8, TextureSampler::default(), |i, j| {
            (i * 8 + j) as f32 / 64.0
        })),
        tex_coord: 0,
        transform: None,
    });
    let mut rng = Rng(99);
    for _ in 0..50 {
        let tc4 = TexCoords4 {
            u: [rng.vec4(1.0), rng.vec4(1.0)],
            v: [rng.vec4(1.0), rng.vec4(1.0)],
            dudx: [rng.vec4(0.2); 2],
            dvdx: [rng.vec4(0.2); 2],
            dudy: [rng.vec4(0.2); 2],
            dvdy: [rng.vec4(0.2); 2],
        };
        let ns = [0, 1, 2, 3].map(|_| Vec3::new(rng.next(1.0), rng.next(1.0), 1.0).normalize());
        let ts = [0, 1, 2, 3].map(|_| Vec4::new(1.0, rng.next(0.3), 0.0, 1.0));
        let lanes = m.sample_at4(&tc4);
        let normals = m.shading_normal4(ns, ts, &tc4);
        for k in 0..4 {
            let tc = TexCoords {
                uv: [0, 1].map(|s| Vec2::new(tc4.u[s][k], tc4.v[s][k])),
                duv_dx: [0, 1].map(|s| Vec2::new(tc4.dudx[s][k], tc4.dvdx[s][k])),
                duv_dy: [0, 1].map(|s| Vec2::new(tc4.dudy[s][k], tc4.dvdy[s][k])),
            };
            assert_eq!(lanes[k], m.sample_at(&tc));
            let one = m.shading_normal(ns[k], ts[k], &tc);
            assert_eq!(
                normals[k].to_array().map(f32::to_bits),
                one.to_array().map(f32::to_bits)
            );
        }
    }
}
