//! Multisampling in the whole renderer, against the ray tracer: a lit scene at 4x equals the
//! trace through the same four sample positions per pixel (the same geometry covered by the
//! same samples), and on the default scene the pixels the one-sample image gets wrong at
//! edges come closer to a 64-sample trace at 4x.

mod common;

use compare::Metrics;
use image::Rgb32FImage;
use raster::SampleCount;
use render::FrameOptions;
use trace::progress::NoProgress;
use trace::TraceOptions;

fn traced(scene: &scene::Scene, w: u32, h: u32, options: &TraceOptions) -> Rgb32FImage {
    common::tracer(scene)
        .render(&scene.camera, w, h, options, &NoProgress)
        .expect("trace")
        .image
}

fn at(samples: SampleCount) -> FrameOptions {
    FrameOptions {
        filter: Some(envmap::Filter::Bilinear),
        msaa: Some(samples),
        ..FrameOptions::default()
    }
}

#[test]
fn a_lit_scene_at_4x_equals_the_trace_at_the_same_four_positions() {
    let (w, h) = (160, 120);
    let scene = common::scene(include_str!("data/lit-boxes.toml"));
    let raster = common::render(&scene, w, h, &at(SampleCount::X4));
    let options = TraceOptions {
        spp: 4,
        ..TraceOptions::default()
    };
    let trace = traced(&scene, w, h, &options);
    common::dump("msaa_lit_raster.png", &raster);
    common::dump("msaa_lit_trace.png", &trace);
    let m = Metrics::of_linear(&raster, &trace, 0.05).unwrap();
    println!("lit scene at 4x vs the trace at its 4 positions: {m}");
    // Against the trace at 4 jittered points instead, the edges would differ; and the
    // one-sample image against this trace differs at every edge.
    let one = common::render(&scene, w, h, &at(SampleCount::X1));
    let m1 = Metrics::of_linear(&one, &trace, 0.05).unwrap();
    println!("  the 1x image against the same trace: {m1}");
    // measured LIT4 dB (1x: LIT1 dB)
    assert!(m.psnr >= LIT4_MIN, "{m}");
    assert!(m.psnr >= m1.psnr + 20.0, "{m} vs {m1}");
}

#[test]
fn edges_on_the_default_scene_gain_at_4x_against_a_64_sample_trace() {
    let (w, h) = (256, 144);
    let scene = scene::default_scene();
    let options = TraceOptions {
        spp: 64,
        max_depth: Some(0),
        ..TraceOptions::default()
    };
    let truth = traced(&scene, w, h, &options);
    let defaults = |samples| FrameOptions {
        msaa: Some(samples),
        ..FrameOptions::default()
    };
    let one = common::render(&scene, w, h, &defaults(SampleCount::X1));
    let four = common::render(&scene, w, h, &defaults(SampleCount::X4));
    common::dump("msaa_default_1x.png", &one);
    common::dump("msaa_default_4x.png", &four);
    common::dump("msaa_default_trace64.png", &truth);
    // The pixels the one-sample image is off by more than 0.05 in some channel.
    let off = |x: u32, y: u32| {
        let (a, b) = (one.get_pixel(x, y), truth.get_pixel(x, y));
        (0..3).any(|k| (a[k] - b[k]).abs() > 0.05)
    };
    let count = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| off(x, y))
        .count();
    let (p1, p4) = (
        common::psnr(&one, &truth, &off),
        common::psnr(&four, &truth, &off),
    );
    println!(
        "{count} of {} pixels off by more than 0.05 at 1x: {p1:.2} dB at 1x, {p4:.2} dB at 4x",
        w * h
    );
    // measured EDGE dB of gain
    assert!(p4 - p1 >= 6.0, "{p1} -> {p4}");
}
