//! Maps made by the equirect <-> cube fast paths take over the texel buffers of dropped maps
//! of the same size and texel format, and nothing of what those held survives. The pool and
//! the reuse count are the process's, shared with the other tests of this binary running in
//! parallel: none of them makes a map for overwriting (the fast paths; a change of texel
//! format and a copy of a map take fresh memory), so none takes a kept buffer or moves the
//! count. Their drops do fill the pool, which keeps 256 MiB of each format and frees the
//! oldest first: another test would have to drop about 200 MB of large maps between this
//! test's drop and its conversion (a few milliseconds) to evict a buffer it expects.

use envmap::metrics::fibonacci_direction;
use envmap::procedural::BenchChecker;
use envmap::{CubeMap, Environment, Equirect, Texels, reused_texel_buffers};
use glam::Vec3;

#[test]
fn conversions_reuse_dropped_buffers_and_leave_no_trace_of_them() {
    // Large enough that dropped images are kept (at least 4 MiB each: a face of 512² in
    // f32, of 1024² in half floats).
    let src = Equirect::from_fn(1024, 512, |d| BenchChecker.sample(d)).unwrap();
    for (texels, n) in [(Texels::F32, 512), (Texels::F16, 1024)] {
        let first = CubeMap::from_equirect_in(&src, n, texels).unwrap();
        let first_back = Equirect::from_cube_in(&first, 1024, 512, texels).unwrap();
        for round in 0..2 {
            // Maps of the same sizes and format, every texel (borders too) 7, dropped: kept
            // for reuse, each format in its own pool.
            let mut cube7 = CubeMap::from_fn(n, |_| Vec3::splat(7.0)).unwrap();
            cube7.set_texels(texels);
            let mut pano7 = Equirect::from_fn(1024, 512, |_| Vec3::splat(7.0)).unwrap();
            pano7.set_texels(texels);
            drop((cube7, pano7));
            let before = reused_texel_buffers();
            let cube = CubeMap::from_equirect_in(&src, n, texels).unwrap();
            let back = Equirect::from_cube_in(&cube, 1024, 512, texels).unwrap();
            // Six faces and one panorama, each in a dropped map's buffer.
            let reused = reused_texel_buffers() - before;
            assert_eq!(
                reused, 7,
                "{texels}, round {round}: {reused} of 7 buffers reused"
            );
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
                        "{texels}, round {round}, at {d}"
                    );
                }
            }
        }
    }
}
