//! Maps made by the equirect <-> cube fast paths take over the texel buffers of dropped maps
//! of the same size, and nothing of what those held survives. This is the only test in its
//! file, so its process has the buffer pool to itself: no test running in parallel takes or
//! evicts the buffers it drops, and the reuse count is its own.

use envmap::metrics::fibonacci_direction;
use envmap::procedural::BenchChecker;
use envmap::{CubeMap, Environment, Equirect, reused_texel_buffers};
use glam::Vec3;

#[test]
fn conversions_reuse_dropped_buffers_and_leave_no_trace_of_them() {
    // Large enough that dropped images are kept (at least 2^18 texels each).
    let src = Equirect::from_fn(1024, 512, |d| BenchChecker.sample(d)).unwrap();
    let first = CubeMap::from_equirect(&src, 512).unwrap();
    let first_back = Equirect::from_cube(&first, 1024, 512).unwrap();
    for round in 0..2 {
        // Maps of the same sizes, every texel (borders too) 7, dropped: kept for reuse.
        drop(CubeMap::from_fn(512, |_| Vec3::splat(7.0)).unwrap());
        drop(Equirect::from_fn(1024, 512, |_| Vec3::splat(7.0)).unwrap());
        let before = reused_texel_buffers();
        let cube = CubeMap::from_equirect(&src, 512).unwrap();
        let back = Equirect::from_cube(&cube, 1024, 512).unwrap();
        // Six faces and one panorama, each in a dropped map's buffer.
        let reused = reused_texel_buffers() - before;
        assert_eq!(reused, 7, "round {round}: {reused} of 7 buffers reused");
        // Every texel, borders included, comes from the new source: the lookups through
        // every face, edge and corner region and the poles equal those of the first maps.
        for k in 0..20_000 {
            let d = fibonacci_direction(k, 20_000);
            for (a, b) in [
                (cube.sample(d), first.sample(d)),
                (back.sample(d), first_back.sample(d)),
            ] {
                assert_eq!(
                    a.to_array().map(f32::to_bits),
                    b.to_array().map(f32::to_bits),
                    "round {round}, at {d}"
                );
            }
        }
    }
}
