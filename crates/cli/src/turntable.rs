//! `speculum render --turntable N`: N frames orbiting the camera's target, a full turn, as
//! numbered PNGs in a folder or one animated GIF. Frames are independent, so `--frames A..B`
//! renders a slice of them (names keep the global frame index) and a large job can be split
//! across machines.

use crate::out::outln;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail, ensure};
use render::{FrameOptions, Renderer};

use crate::common::{Size, duration, ensure_dir, is_finished, ms};
use crate::progress::{Bar, Units};

/// A `--frames` slice of the turntable's frame indices: `A..B` (half-open: A, A+1, ..,
/// B−1), `A..=B` (inclusive), `A..` (A to the end) or `..B` (from 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameSlice {
    /// First frame (0 when omitted).
    pub start: Option<u32>,
    /// One past the last frame (the frame count when omitted).
    pub end: Option<u32>,
}

impl std::str::FromStr for FrameSlice {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "expected a frame range A..B (half-open), A..=B, A.. or ..B, e.g. 0..30, got {s:?}"
            )
        };
        let (a, b) = s.trim().split_once("..").ok_or_else(bad)?;
        let (b, inclusive) = match b.strip_prefix('=') {
            Some(b) => (b, true),
            None => (b, false),
        };
        let num = |v: &str| -> Result<Option<u32>, String> {
            let v = v.trim();
            if v.is_empty() {
                return Ok(None);
            }
            v.parse::<u32>()
                .map(Some)
                .map_err(|_| format!("frame {v:?} in {s:?} is not a whole number >= 0"))
        };
        let start = num(a)?;
        let end = match num(b)? {
            Some(e) if inclusive => Some(
                e.checked_add(1)
                    .ok_or_else(|| format!("frame range {s:?} is too large"))?,
            ),
            Some(e) => Some(e),
            None if inclusive => return Err(bad()),
            None => None,
        };
        Ok(FrameSlice { start, end })
    }
}

impl FrameSlice {
    /// The half-open index range of a turntable of `n` frames, checked: `A < B <= n`.
    pub fn resolve(&self, n: u32) -> Result<Range<u32>> {
        let start = self.start.unwrap_or(0);
        let end = self.end.unwrap_or(n);
        ensure!(
            end <= n,
            "--frames {start}..{end}: the turntable has {n} frames (0..{n}), so the end can be at most {n}"
        );
        ensure!(
            start < end,
            "--frames {start}..{end} is empty: the start must be below the end (half-open A..B renders A to B-1)"
        );
        Ok(start..end)
    }
}

/// Where a turntable goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Output {
    /// Numbered PNGs in this folder.
    Folder(PathBuf),
    /// One animated GIF.
    Gif(PathBuf),
}

impl Output {
    /// A `.gif` path is an animation; a path with another image extension is a mistake;
    /// anything else is a folder (made if missing).
    pub fn from_path(path: &Path) -> Result<Output> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("gif") => Ok(Output::Gif(path.to_path_buf())),
            Some("png" | "jpg" | "jpeg" | "exr" | "hdr") => bail!(
                "-o {}: with --turntable, -o names a folder for numbered PNGs (e.g. frames/) or an animated GIF (e.g. anim.gif)",
                path.display()
            ),
            _ => Ok(Output::Folder(path.to_path_buf())),
        }
    }
}

/// The file name of frame `i` of `n`: `frame_0007.png`, zero-padded to at least 4 digits
/// (more when `n` needs them), so names sort in frame order.
pub fn frame_name(i: u32, n: u32) -> String {
    let digits = (n.saturating_sub(1).max(1).ilog10() + 1).max(4) as usize;
    format!("frame_{i:0digits$}.png")
}

/// A turntable job.
pub struct Job {
    /// Frames in a full turn.
    pub frames: u32,
    /// The slice rendered.
    pub range: Range<u32>,
    /// Where it goes.
    pub output: Output,
    /// Image size.
    pub size: Size,
    /// GIF frame delay in milliseconds (GIF stores hundredths of a second).
    pub delay_ms: u32,
    /// Exposure and tone mapper of the frames.
    pub look: tonemap::Look,
    /// No progress bar, no summary.
    pub quiet: bool,
    /// Leave frames (or the GIF) already written in place and render only the missing ones.
    pub skip_existing: bool,
}

/// GIF quantization speed (image's 1 ..= 30, NeuQuant sampling every n-th pixel): 10 is the
/// gif crate's own default, a fraction of the frame time at 720p.
const GIF_SPEED: i32 = 10;

/// Renders the job's frames, with a progress bar (on a terminal) over frames.
pub fn render(renderer: &Renderer<'_>, options: &FrameOptions, job: &Job) -> Result<()> {
    let start = Instant::now();
    // The frames to render: the slice, less those --skip-existing leaves in place.
    let (todo, median) = match &job.output {
        Output::Folder(dir) => {
            ensure_dir(dir)?;
            // Frames are written as they are rendered (each atomically): a long turntable
            // keeps what it finished, and slices fill one folder. Every destination is
            // checked first, so a folder or device among them fails before the first frame.
            let (todo, paths): (Vec<u32>, Vec<PathBuf>) = job
                .range
                .clone()
                .map(|i| (i, dir.join(frame_name(i, job.frames))))
                .filter(|(_, path)| !(job.skip_existing && is_finished(path)))
                .unzip();
            crate::common::check_outputs(&paths)?;
            let save = envmap::io::SaveOptions {
                exposure: job.look.exposure,
                tone_map: job.look.tone_map,
                ..envmap::io::SaveOptions::default()
            };
            let skipped = job.range.len() - todo.len();
            if skipped > 0 && !job.quiet {
                outln!(
                    "--skip-existing: {skipped} of the {} frames {}..{} are already in {}{}",
                    job.range.len(),
                    job.range.start,
                    job.range.end,
                    dir.display(),
                    if todo.is_empty() {
                        "; nothing to render"
                    } else {
                        ""
                    }
                )?;
            }
            if todo.is_empty() {
                return Ok(());
            }
            let median = render_frames(renderer, options, job, &todo, |i, img| {
                let path = dir.join(frame_name(i, job.frames));
                Ok(envmap::io::save_image_with(&path, img, &save)?)
            })?;
            (todo, median)
        }
        Output::Gif(path) if job.skip_existing && is_finished(path) => {
            outln!("--skip-existing: {} is already written", path.display())?;
            return Ok(());
        }
        Output::Gif(path) => {
            envmap::io::check_destination(path)?;
            // Encoded in memory (only the small encoded file is kept), then written
            // atomically.
            let mut gif = GifWriter::new(job)?;
            let all: Vec<u32> = job.range.clone().collect();
            let median = render_frames(renderer, options, job, &all, |i, img| gif.push(i, img))?;
            let bytes = gif.finish()?;
            envmap::io::write_file_atomic(path, &bytes)?;
            (all, median)
        }
    };
    if job.quiet {
        return Ok(());
    }
    let what = match (&job.output, todo.as_slice()) {
        (Output::Folder(dir), [one]) => {
            format!("{} in {}", frame_name(*one, job.frames), dir.display())
        }
        (Output::Folder(dir), [first, .., last]) => format!(
            "{} .. {} in {}",
            frame_name(*first, job.frames),
            frame_name(*last, job.frames),
            dir.display()
        ),
        (Output::Folder(dir), []) => dir.display().to_string(),
        (Output::Gif(path), _) => path.display().to_string(),
    };
    outln!(
        "wrote {} ({}..{} of {}, {}) to {what} in {} (median frame {})",
        match todo.len() {
            1 => "1 frame".to_string(),
            n => format!("{n} frames"),
        },
        job.range.start,
        job.range.end,
        job.frames,
        job.size,
        duration(start.elapsed()),
        ms(median)
    )?;
    Ok(())
}

/// An animated GIF being encoded: frames are collected in small batches, each batch's
/// palettes (NeuQuant, the costly part: several times a frame's render time at 640x360) are
/// computed in parallel, and the frames written in order.
struct GifWriter {
    encoder: gif::Encoder<Vec<u8>>,
    width: u16,
    height: u16,
    /// Hundredths of a second.
    delay: u16,
    /// Exposure and tone mapper.
    look: tonemap::Look,
    batch: Vec<(u32, image::RgbImage)>,
    batch_len: usize,
}

impl GifWriter {
    fn new(job: &Job) -> Result<Self> {
        let dim = |v: u32, what: &str| {
            u16::try_from(v).map_err(|_| {
                anyhow::anyhow!("a GIF is at most 65535 pixels {what}; got {v} (use PNG frames)")
            })
        };
        let (width, height) = (dim(job.size.width, "wide")?, dim(job.size.height, "high")?);
        let mut encoder =
            gif::Encoder::new(Vec::new(), width, height, &[]).context("cannot start the GIF")?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .context("cannot start the GIF")?;
        Ok(GifWriter {
            encoder,
            width,
            height,
            delay: u16::try_from(job.delay_ms / 10).unwrap_or(u16::MAX),
            look: job.look,
            batch: Vec::new(),
            batch_len: 2 * rayon::current_num_threads(),
        })
    }

    /// Adds frame `i` (linear colour).
    fn push(&mut self, i: u32, img: &image::Rgb32FImage) -> Result<()> {
        self.batch
            .push((i, envmap::io::encode_srgb8_look(img, self.look)));
        if self.batch.len() >= self.batch_len {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        use rayon::prelude::*;
        let (w, h, delay) = (self.width, self.height, self.delay);
        let frames: Vec<(u32, gif::Frame<'static>)> = self
            .batch
            .par_iter()
            .map(|(i, rgb)| {
                let mut f = gif::Frame::from_rgb_speed(w, h, rgb.as_raw(), GIF_SPEED);
                f.delay = delay;
                (*i, f)
            })
            .collect();
        self.batch.clear();
        for (i, f) in &frames {
            self.encoder
                .write_frame(f)
                .with_context(|| format!("frame {i}: cannot encode GIF"))?;
        }
        Ok(())
    }

    /// The whole file, trailer included.
    fn finish(mut self) -> Result<Vec<u8>> {
        self.flush()?;
        self.encoder.into_inner().context("cannot finish the GIF")
    }
}

/// Renders frames `todo` (of the job's turn) and hands each to `emit`; returns the median
/// render time.
fn render_frames(
    renderer: &Renderer<'_>,
    options: &FrameOptions,
    job: &Job,
    todo: &[u32],
    mut emit: impl FnMut(u32, &image::Rgb32FImage) -> Result<()>,
) -> Result<Duration> {
    let camera = &renderer.scene().camera;
    let mut fb =
        options.framebuffer(&renderer.scene().settings, job.size.width, job.size.height)?;
    let bar = Bar::new(job.quiet, "rendering", Units::Counted("frames"));
    envmap::Progress::start(&bar, todo.len() as u64);
    let mut times = Vec::with_capacity(todo.len());
    for &i in todo {
        let t = Instant::now();
        renderer.render(&mut fb, &camera.turntable_frame(i, job.frames), options)?;
        times.push(t.elapsed());
        emit(i, &render::color_image(&fb))?;
        envmap::Progress::advance(&bar, 1);
    }
    bar.finish();
    times.sort();
    Ok(times.get(times.len() / 2).copied().unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn slice(s: &str) -> FrameSlice {
        s.parse().unwrap()
    }

    #[test]
    fn frame_ranges_parse_half_open_inclusive_and_open_ended() {
        assert_eq!(slice("2..5").resolve(10).unwrap(), 2..5);
        assert_eq!(slice("2..=5").resolve(10).unwrap(), 2..6);
        assert_eq!(slice("7..").resolve(10).unwrap(), 7..10);
        assert_eq!(slice("..3").resolve(10).unwrap(), 0..3);
        assert_eq!(slice(" 0 .. 10 ").resolve(10).unwrap(), 0..10);
        assert_eq!(slice("9..=9").resolve(10).unwrap(), 9..10);
    }

    #[test]
    fn bad_frame_ranges_are_clear_errors() {
        for s in ["5", "a..b", "-1..3", "1..=", "3...4", ""] {
            let e = s.parse::<FrameSlice>().unwrap_err();
            assert!(e.contains("frame"), "{s:?}: {e}");
        }
        let e = slice("3..3").resolve(10).unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = slice("5..2").resolve(10).unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = slice("0..11").resolve(10).unwrap_err().to_string();
        assert!(e.contains("has 10 frames"), "{e}");
        let e = slice("10..").resolve(10).unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        assert!("0..=4294967295".parse::<FrameSlice>().is_err());
    }

    #[test]
    fn frame_names_are_zero_padded_and_sort_in_order() {
        assert_eq!(frame_name(0, 1), "frame_0000.png");
        assert_eq!(frame_name(7, 24), "frame_0007.png");
        assert_eq!(frame_name(9999, 10_000), "frame_9999.png");
        assert_eq!(frame_name(42, 10_001), "frame_00042.png");
        let names: Vec<String> = (0..12_000).map(|i| frame_name(i, 12_000)).collect();
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(names, sorted);
    }

    #[test]
    fn outputs_are_a_folder_or_a_gif() {
        assert_eq!(
            Output::from_path(Path::new("anim.GIF")).unwrap(),
            Output::Gif("anim.GIF".into())
        );
        assert_eq!(
            Output::from_path(Path::new("frames/")).unwrap(),
            Output::Folder("frames/".into())
        );
        let e = Output::from_path(Path::new("x.png"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("folder"), "{e}");
    }

    #[test]
    fn first_frame_is_the_scene_camera_and_last_is_one_step_short_of_a_turn() {
        let cam = scene::default_scene().camera;
        let n = 24;
        assert_eq!(cam.turntable_frame(0, n), cam);
        // The last frame: the eye turned by 2 pi (n-1)/n about the vertical through the
        // target, computed here independently of Camera::orbit.
        let a = std::f32::consts::TAU * (n - 1) as f32 / n as f32;
        let o = cam.eye - cam.target;
        let expect = cam.target
            + Vec3::new(
                o.x * a.cos() + o.z * a.sin(),
                o.y,
                -o.x * a.sin() + o.z * a.cos(),
            );
        let last = cam.turntable_frame(n - 1, n);
        assert!(
            (last.eye - expect).abs().max_element() < 1e-5,
            "{:?} vs {expect:?}",
            last.eye
        );
        assert_eq!(last.target, cam.target);
        assert_eq!(last.up, cam.up);
        // One more step would close the turn.
        let full = cam.turntable_frame(n, n);
        assert!((full.eye - cam.eye).abs().max_element() < 1e-5);
        // Every frame keeps the distance to the target and the height.
        for i in 0..n {
            let c = cam.turntable_frame(i, n);
            assert!(((c.eye - c.target).length() - o.length()).abs() < 1e-5);
            assert!((c.eye.y - cam.eye.y).abs() < 1e-5);
        }
    }
}
