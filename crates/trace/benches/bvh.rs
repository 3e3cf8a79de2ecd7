//! Our binned-SAH BVH against the `bvh` crate (svenstaro/bvh, SAH, the best-known Rust BVH),
//! on the real meshes: build time, and nearest-hit traversal of one primary ray per pixel
//! (single-threaded, so the figures are per core). Each side uses the same Möller–Trumbore
//! test (`trace::intersect::ray_triangle`), so only the hierarchies differ.
//!
//! `cargo bench -p trace --bench bvh` measures ours; with `--features bvh-crate` the `bvh`
//! crate too (it is an optional dependency, so normal builds do not compile it and
//! nalgebra).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use trace::bvh::Bvh;
use trace::intersect::ray_triangle;
use trace::{CameraRays, Ray};

/// World-space triangles of every object of a scene.
fn triangles(scene: &scene::Scene) -> Vec<[Vec3; 3]> {
    let mut out = Vec::new();
    for o in &scene.objects {
        for t in &o.mesh.triangles {
            out.push(t.map(|i| o.transform.transform_point3(o.mesh.positions[i as usize])));
        }
    }
    out
}

fn primary_rays(scene: &scene::Scene, w: u32, h: u32) -> Vec<Ray> {
    let cam = CameraRays::new(&scene.camera, w, h);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| cam.pixel_center(x, y))
        .collect()
}

/// Ours: the BVH over the triangles' boxes, triangles reordered into tree order.
struct Ours {
    bvh: Bvh,
    tris: Vec<(Vec3, Vec3, Vec3)>,
}

impl Ours {
    fn build(tris: &[[Vec3; 3]]) -> Ours {
        let boxes: Vec<(Vec3, Vec3)> = tris
            .iter()
            .map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2])))
            .collect();
        let bvh = Bvh::build(&boxes);
        let tris = bvh
            .order()
            .iter()
            .map(|&i| {
                let t = tris[i as usize];
                (t[0], t[1] - t[0], t[2] - t[0])
            })
            .collect();
        Ours { bvh, tris }
    }

    fn nearest(&self, ray: &Ray) -> Option<f32> {
        self.bvh.closest(ray, |k, t_max| {
            let (a, e1, e2) = self.tris[k];
            ray_triangle(&Ray { t_max, ..*ray }, a, e1, e2).map(|h| h.t)
        })
    }
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let scenes = [
        (
            "bunny",
            scene::load(root.join("bunny.toml")).expect("bunny scene"),
        ),
        ("default", scene::default_scene()),
    ];
    for (name, scene) in &scenes {
        let tris = triangles(scene);
        let rays = primary_rays(scene, 320, 180);
        let mut group = c.benchmark_group(format!("{name} ({} triangles)", tris.len()));
        group.sample_size(10);
        group.bench_function("ours: build", |b| b.iter(|| Ours::build(&tris)));
        let ours = Ours::build(&tris);
        let reference: Vec<Option<f32>> = rays.iter().map(|r| ours.nearest(r)).collect();
        group.bench_function("ours: 320x180 primary rays", |b| {
            b.iter(|| rays.iter().filter(|r| ours.nearest(r).is_some()).count())
        });
        #[cfg(feature = "bvh-crate")]
        crate_bvh::bench(&mut group, &tris, &rays, &reference);
        let _ = reference;
        group.finish();
    }
}

#[cfg(feature = "bvh-crate")]
mod crate_bvh {
    use bvh::aabb::{Aabb, Bounded};
    use bvh::bounding_hierarchy::BHShape;
    use criterion::BenchmarkGroup;
    use criterion::measurement::WallTime;
    use glam::Vec3;
    use nalgebra::{Point3, Vector3};
    use trace::Ray;
    use trace::intersect::{ray_aabb, ray_triangle};

    pub struct Tri {
        a: Vec3,
        e1: Vec3,
        e2: Vec3,
        min: Vec3,
        max: Vec3,
        node: usize,
    }

    impl Bounded<f32, 3> for Tri {
        fn aabb(&self) -> Aabb<f32, 3> {
            let p = |v: Vec3| Point3::new(v.x, v.y, v.z);
            Aabb::with_bounds(p(self.min), p(self.max))
        }
    }

    impl BHShape<f32, 3> for Tri {
        fn set_bh_node_index(&mut self, i: usize) {
            self.node = i;
        }
        fn bh_node_index(&self) -> usize {
            self.node
        }
    }

    fn shapes(tris: &[[Vec3; 3]]) -> Vec<Tri> {
        tris.iter()
            .map(|t| Tri {
                a: t[0],
                e1: t[1] - t[0],
                e2: t[2] - t[0],
                min: t[0].min(t[1]).min(t[2]),
                max: t[0].max(t[1]).max(t[2]),
                node: 0,
            })
            .collect()
    }

    fn to_ray(r: &Ray) -> bvh::ray::Ray<f32, 3> {
        bvh::ray::Ray::new(
            Point3::new(r.origin.x, r.origin.y, r.origin.z),
            Vector3::new(r.dir.x, r.dir.y, r.dir.z),
        )
    }

    /// Every candidate whose box the ray meets, all tested: the crate's `traverse`.
    fn nearest_all(bvh: &bvh::bvh::Bvh<f32, 3>, shapes: &[Tri], r: &Ray) -> Option<f32> {
        let q = to_ray(r);
        let mut best: Option<f32> = None;
        for t in bvh.traverse(&q, shapes) {
            let rr = Ray {
                t_max: best.unwrap_or(r.t_max),
                ..*r
            };
            if let Some(h) = ray_triangle(&rr, t.a, t.e1, t.e2) {
                best = Some(h.t);
            }
        }
        best
    }

    /// Candidates nearest box first, stopping once a box starts beyond the best hit: the
    /// crate's `nearest_traverse_iterator`.
    fn nearest_ordered(bvh: &bvh::bvh::Bvh<f32, 3>, shapes: &[Tri], r: &Ray) -> Option<f32> {
        let q = to_ray(r);
        let inv = r.dir.recip();
        let mut best: Option<f32> = None;
        for t in bvh.nearest_traverse_iterator(&q, shapes) {
            let limit = best.unwrap_or(r.t_max);
            match ray_aabb(r.origin, inv, t.min, t.max, r.t_min, limit) {
                Some(_) => {}
                None if best.is_some() => {
                    // Boxes come nearest first: once one starts beyond the best hit, so do
                    // the rest (unless it merely missed; keep going then).
                    if ray_aabb(r.origin, inv, t.min, t.max, r.t_min, f32::INFINITY)
                        .is_some_and(|(t0, _)| t0 > limit)
                    {
                        break;
                    }
                    continue;
                }
                None => continue,
            }
            let rr = Ray { t_max: limit, ..*r };
            if let Some(h) = ray_triangle(&rr, t.a, t.e1, t.e2) {
                best = Some(h.t);
            }
        }
        best
    }

    pub fn bench(
        group: &mut BenchmarkGroup<'_, WallTime>,
        tris: &[[Vec3; 3]],
        rays: &[Ray],
        reference: &[Option<f32>],
    ) {
        group.bench_function("bvh crate: build", |b| {
            b.iter(|| {
                let mut s = shapes(tris);
                bvh::bvh::Bvh::build(&mut s)
            })
        });
        let mut s = shapes(tris);
        let tree = bvh::bvh::Bvh::build(&mut s);
        // Same answers as ours (up to which of two equally near triangles is found).
        let agree = rays
            .iter()
            .zip(reference)
            .filter(|(r, t)| {
                let a = nearest_all(&tree, &s, r);
                let b = nearest_ordered(&tree, &s, r);
                a.is_some() == t.is_some() && b.is_some() == t.is_some()
            })
            .count();
        assert!(
            agree * 1000 >= rays.len() * 999,
            "{agree} of {}",
            rays.len()
        );
        group.bench_function("bvh crate: 320x180 primary rays (traverse)", |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|r| nearest_all(&tree, &s, r).is_some())
                    .count()
            })
        });
        group.bench_function(
            "bvh crate: 320x180 primary rays (nearest_traverse_iterator)",
            |b| {
                b.iter(|| {
                    rays.iter()
                        .filter(|r| nearest_ordered(&tree, &s, r).is_some())
                        .count()
                })
            },
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
