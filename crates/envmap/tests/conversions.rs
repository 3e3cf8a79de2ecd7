//! Conversions between every layout, checked against analytic environments.

use envmap::io::{FaceNames, Format, SaveOptions, load_envmap, write_envmap};
use envmap::metrics::fibonacci_direction;
use envmap::procedural::{BenchChecker, DirectionColor};
use envmap::{
    ConvertOptions, CountProgress, CubeMap, Environment, Equirect, Layout, Projection, Sampling,
    SphereMap, convert, view_rotation,
};
use glam::{Mat3, Vec3};

/// The sizes every layout is written at: about 64-texel cube faces' resolution.
fn size_of(layout: Layout) -> u32 {
    envmap::equivalent_size(64, layout.projection())
}

fn file_name(layout: Layout) -> String {
    match layout {
        Layout::Faces => "faces".to_string(),
        l => format!("{}.exr", l.name()),
    }
}

/// Directions a map made for `view` resolves: all but a 40° cone around a sphere map's
/// singular rim direction, where its resolution goes to nothing (lecture 9: "the resolution
/// near the boundary of the sphere is quite low").
fn usable(d: Vec3, sphere_view: Option<Mat3>) -> bool {
    match sphere_view {
        Some(v) => (v * d).z > -(40.0f32.to_radians().cos()),
        None => true,
    }
}

/// Max and RMS error of `env` against the analytic field over evenly spread directions.
fn error(env: &dyn Environment, sphere_view: Option<Mat3>) -> (f32, f32) {
    let (mut worst, mut sq, mut count) = (0.0f32, 0.0f64, 0usize);
    for k in 0..8000 {
        let d = fibonacci_direction(k, 8000);
        if !usable(d, sphere_view) {
            continue;
        }
        let e = (env.sample(d) - DirectionColor.sample(d)).abs();
        worst = worst.max(e.max_element());
        sq += e.length_squared() as f64 / 3.0;
        count += 1;
    }
    (worst, (sq / count as f64).sqrt() as f32)
}

#[test]
fn every_layout_to_every_layout_matches_the_analytic_environment() {
    let dir = tempfile::tempdir().unwrap();
    let view = view_rotation(Vec3::new(0.3, 0.2, -1.0), Vec3::Y).unwrap();
    let conv = ConvertOptions {
        view,
        ..ConvertOptions::default()
    };
    let save = SaveOptions {
        face_format: Format::Exr,
        ..SaveOptions::default()
    };
    // First generation: every layout straight from the analytic field.
    for layout in Layout::ALL {
        let path = dir.path().join(format!("src_{}", file_name(layout)));
        write_envmap(
            &DirectionColor,
            &path,
            layout,
            size_of(layout),
            &conv,
            &save,
        )
        .unwrap();
    }
    let mut report = String::new();
    let mut worst_all = 0.0f32;
    for from in Layout::ALL {
        let src_path = dir.path().join(format!("src_{}", file_name(from)));
        let mut src = load_envmap(&src_path, None, Some(view)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(src.map.projection(), from.projection(), "{from} read back");
        src.map.build_mips();
        for to in Layout::ALL {
            let path = dir
                .path()
                .join(format!("{}_to_{}", from.name(), file_name(to)));
            write_envmap(src.map.as_env(), &path, to, size_of(to), &conv, &save)
                .unwrap_or_else(|e| panic!("{from} -> {to}: {e}"));
            let out = load_envmap(&path, Some(to), Some(view)).unwrap();
            // Directions the sphere maps on the way do not resolve are left out.
            let sphere = (from == Layout::Sphere || to == Layout::Sphere).then_some(view);
            let (max, rms) = error(out.map.as_env(), sphere);
            report.push_str(&format!(
                "{from:>10} -> {to:<10} max {max:.4} rms {rms:.5}\n"
            ));
            worst_all = worst_all.max(max);
            // Two resamplings of 0.5 + 0.5 d at ~64-texel faces: bilinear interpolation of a
            // unit vector's components errs by ~(texel angle)²/8 ≈ 1e-4 per step, plus the
            // area filter's averaging where texels are coarser (octahedral edges, paraboloid
            // rims, the sphere map's outer ring). The error is the destination's: the bounds
            // allow about 1.3x the worst max and rms measured into each (0.0014 / 0.00015
            // into a GL cube, 0.0013 / 0.00014 into OpenEXR's, 0.0020 / 0.00014 into a
            // panorama, 0.0025 / 0.00015 into OpenEXR's latlong, up to 0.0062 / 0.00017 into
            // the paraboloid).
            let (max_bound, rms_bound) = match to {
                Layout::Faces
                | Layout::HCross
                | Layout::VCross
                | Layout::HStrip
                | Layout::VStrip
                | Layout::OpenExrCube => (0.0018, 2e-4),
                Layout::Equirect => (0.0027, 2e-4),
                Layout::OpenExrLatLong => (0.0033, 2e-4),
                Layout::Sphere => (0.0025, 3.4e-4),
                Layout::Octahedral => (0.006, 3.1e-4),
                Layout::Paraboloid => (0.008, 2.2e-4),
            };
            assert!(
                max < max_bound && rms < rms_bound,
                "{from} -> {to}: max {max}, rms {rms}\n{report}"
            );
        }
    }
    eprintln!("{report}worst max error {worst_all:.4}");
}

#[test]
fn every_projection_round_trips_texel_directions() {
    let view = view_rotation(Vec3::new(-0.5, 0.1, -1.0), Vec3::Y).unwrap();
    let cube = CubeMap::new(32).unwrap();
    let eq = Equirect::new(128, 64).unwrap();
    let sph = SphereMap::from_env(&DirectionColor, 64, view).unwrap();
    let oct = envmap::Octahedral::from_env(&DirectionColor, 64).unwrap();
    let par = envmap::DualParaboloid::from_env(&DirectionColor, 64).unwrap();
    let mut worst = [0.0f32; 5];
    for k in 0..10_000 {
        let d = fibonacci_direction(k, 10_000);
        let (f, x, y) = cube.direction_to_texel(d);
        worst[0] = worst[0].max((cube.texel_direction(f, x, y) - d).length());
        let (x, y) = eq.direction_to_texel(d);
        worst[1] = worst[1].max((eq.texel_direction(x, y) - d).length());
        if (view * d).z > -0.999 {
            let (x, y) = sph.direction_to_texel(d);
            worst[2] = worst[2].max((sph.texel_direction(x, y) - d).length());
        }
        let (x, y) = oct.direction_to_texel(d);
        worst[3] = worst[3].max((oct.texel_direction(x, y) - d).length());
        let (x, y) = par.direction_to_texel(d);
        worst[4] = worst[4].max((par.texel_direction(x, y) - d).length());
    }
    eprintln!(
        "direction -> texel -> direction, max error (cube, equirect, sphere, octahedral, paraboloid): {worst:?}"
    );
    // measured 1.5e-7, 5.6e-7, 1.07e-5, 3.9e-7 and 3.8e-7: each bound allows about 1.4x
    for (w, tol) in worst.iter().zip([2e-7, 8e-7, 1.5e-5, 5.5e-7, 5.5e-7]) {
        assert!(*w < tol, "{worst:?}");
    }
}

#[test]
fn sphere_map_centre_is_back_at_the_viewer_and_the_rim_is_behind() {
    let m = SphereMap::from_env(&DirectionColor, 128, Mat3::IDENTITY).unwrap();
    let (x, y) = m.direction_to_texel(Vec3::Z);
    assert!(
        (x - 64.0).abs() < 1e-4 && (y - 64.0).abs() < 1e-4,
        "({x}, {y})"
    );
    for k in 0..16 {
        let a = k as f32 / 16.0 * std::f32::consts::TAU;
        let d = Vec3::new(0.01 * a.cos(), 0.01 * a.sin(), -1.0);
        let (x, y) = m.direction_to_texel(d);
        let r = ((x - 64.0).powi(2) + (y - 64.0).powi(2)).sqrt();
        assert!((r - 64.0).abs() < 0.5, "radius {r} at angle {a}");
    }
    // A view along +x: R = -x (back at that viewer) is the centre.
    let v = view_rotation(Vec3::X, Vec3::Y).unwrap();
    let m = SphereMap::from_env(&DirectionColor, 128, v).unwrap();
    let (x, y) = m.direction_to_texel(Vec3::NEG_X);
    assert!(
        (x - 64.0).abs() < 1e-3 && (y - 64.0).abs() < 1e-3,
        "({x}, {y})"
    );
    let c = m.sample(Vec3::NEG_X);
    assert!((c - DirectionColor.sample(Vec3::NEG_X)).abs().max_element() < 5e-3);
}

#[test]
fn area_filtering_removes_aliasing_when_downsizing() {
    // The benchmark checker baked at 4096x2048 and taken down to 16² faces: a single lookup
    // per texel picks one side of each checker edge; the area filter averages the texel's
    // footprint, so it is closer to the box-filtered truth.
    let mut eq = Equirect::from_fn(2048, 1024, |d| BenchChecker.sample(d)).unwrap();
    eq.build_mips();
    let n = 16;
    let bilinear = CubeMap::from_env_with(&eq, n, &ConvertOptions::bilinear()).unwrap();
    let area = CubeMap::from_env_with(&eq, n, &ConvertOptions::default()).unwrap();
    // Truth: the mean of env over each texel, by 32x32 supersampling of the analytic field.
    let mut err = [0.0f64; 2];
    for face in envmap::Face::ALL {
        for j in 0..n {
            for i in 0..n {
                let mut m = Vec3::ZERO;
                for b in 0..32 {
                    for a in 0..32 {
                        let d = face.direction(
                            (i as f32 + (a as f32 + 0.5) / 32.0) / n as f32,
                            (j as f32 + (b as f32 + 0.5) / 32.0) / n as f32,
                        );
                        m += BenchChecker.sample(d);
                    }
                }
                m /= 1024.0;
                err[0] += (bilinear.texel(face, i, j) - m).length_squared() as f64;
                err[1] += (area.texel(face, i, j) - m).length_squared() as f64;
            }
        }
    }
    let rms = err.map(|e| (e / (6 * n * n) as f64).sqrt());
    eprintln!(
        "16² faces from a 2048x1024 checker: rms error vs box-filtered truth: single lookup {:.4}, area {:.4}",
        rms[0], rms[1]
    );
    // measured 0.0043 (area) against 0.0676; 0.006 allows 1.4x today's area error
    assert!(rms[1] < 0.5 * rms[0] && rms[1] < 0.006, "{rms:?}");
}

#[test]
fn conversion_reports_progress_for_every_texel() {
    let p = CountProgress::default();
    let opts = ConvertOptions {
        progress: &p,
        sampling: Sampling::Bilinear,
        ..ConvertOptions::default()
    };
    convert(&DirectionColor, Projection::Cube, 20, &opts).unwrap();
    convert(&DirectionColor, Projection::Equirect, 40, &opts).unwrap();
    let total = p.total.load(std::sync::atomic::Ordering::Relaxed);
    let done = p.done.load(std::sync::atomic::Ordering::Relaxed);
    assert_eq!(total, 6 * 400 + 40 * 20);
    assert_eq!(done, total);
}

#[test]
fn face_folders_in_every_naming_scheme_read_back_as_the_same_gl_faces() {
    let dir = tempfile::tempdir().unwrap();
    let cube = CubeMap::from_fn(8, |d| DirectionColor.sample(d)).unwrap();
    let map = envmap::EnvMapImage::Cube(cube.clone());
    for names in FaceNames::ALL {
        let folder = dir.path().join(format!("{names:?}"));
        let opts = SaveOptions {
            face_names: names,
            face_format: Format::Exr,
            ..SaveOptions::default()
        };
        let w = envmap::io::save_envmap(&folder, &map, Layout::Faces, &opts).unwrap();
        assert_eq!(w.files.len(), 6);
        // right = +X ... back = -Z, files unflipped.
        let first = w.files[0]
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        assert!(first.starts_with(names.stems()[0]), "{first}");
        let back = envmap::io::read_faces(&folder).unwrap();
        for face in envmap::Face::ALL {
            assert_eq!(
                back[face.index()],
                cube.face_image(face),
                "{names:?} {face:?}"
            );
        }
    }
    let right = dir.path().join("Words").join("right.exr");
    assert!(right.exists(), "{}", right.display());
}

#[test]
fn layout_image_sizes_are_what_is_written_and_invert() {
    let dir = tempfile::tempdir().unwrap();
    for layout in Layout::ALL {
        for n in [1, 7, 12] {
            let path = dir.path().join(format!("{}-{n}.png", layout.name()));
            let opts = ConvertOptions {
                sampling: Sampling::Nearest,
                ..ConvertOptions::default()
            };
            let written = write_envmap(
                &DirectionColor,
                &path,
                layout,
                n,
                &opts,
                &SaveOptions::default(),
            )
            .unwrap();
            let (w, h) = layout.image_size(n);
            assert_eq!((written.width, written.height), (w, h), "{layout} {n}");
            assert_eq!(layout.size_for_image(w, h), Some(n), "{layout} {n}");
            assert_eq!(layout.size_for_image(w, h + 1), None, "{layout} {n}");
        }
    }
}

/// Counts units and remembers the phases announced.
#[derive(Default)]
struct Phases {
    count: CountProgress,
    phases: std::sync::Mutex<Vec<String>>,
}

impl envmap::Progress for Phases {
    fn start(&self, total: u64) {
        self.count.start(total);
    }
    fn advance(&self, n: u64) {
        self.count.advance(n);
    }
    fn phase(&self, what: &str) {
        self.phases.lock().unwrap().push(what.to_string());
    }
}

#[test]
fn writing_reports_every_texel_then_the_write() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["pano.exr", "pano.hdr"] {
        let p = Phases::default();
        let opts = ConvertOptions {
            progress: &p,
            sampling: Sampling::Bilinear,
            ..ConvertOptions::default()
        };
        let path = dir.path().join(name);
        write_envmap(
            &DirectionColor,
            &path,
            Layout::Equirect,
            64,
            &opts,
            &SaveOptions::default(),
        )
        .unwrap();
        let total = p.count.total.load(std::sync::atomic::Ordering::Relaxed);
        let done = p.count.done.load(std::sync::atomic::Ordering::Relaxed);
        assert_eq!((total, done), (64 * 32, 64 * 32), "{name}");
        let phases = p.phases.lock().unwrap();
        assert_eq!(
            *phases,
            vec![format!("writing {}", path.display())],
            "{name}"
        );
    }
}

#[test]
fn every_layout_written_at_a_few_texels_reads_back() {
    // Found by fuzzing: a panorama written at an odd width under 99 (3x2, 1x1) was refused
    // on reading as not 2:1. Every size the writer accepts must read back in its layout,
    // with the mean colour of the source (a constant environment: no resampling error).
    let dir = tempfile::tempdir().unwrap();
    let colour = Vec3::new(0.25, 0.5, 0.125);
    let src = envmap::procedural::Constant(colour);
    for layout in Layout::ALL {
        for size in 1..=5 {
            let path = match layout {
                Layout::Faces => dir.path().join(format!("faces{size}")),
                l => dir.path().join(format!("{}{size}.hdr", l.name())),
            };
            let written = write_envmap(
                &src,
                &path,
                layout,
                size,
                &ConvertOptions::default(),
                &SaveOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{layout} at {size}: {e}"));
            let back = load_envmap(&path, Some(layout), None).unwrap_or_else(|e| {
                panic!(
                    "{layout} at {size} ({}x{}): {e}",
                    written.width, written.height
                )
            });
            let got = back
                .map
                .as_env()
                .sample(Vec3::new(0.3, 0.2, -0.9).normalize());
            // Radiance HDR keeps 8 bits of mantissa: 1 % relative.
            assert!(
                (got - colour).abs().max_element() <= 0.01 * colour.max_element(),
                "{layout} at {size}: {got} for {colour}"
            );
        }
    }
}
