//! The analysis behind `speculum compare`: per visible surface, how far the rasterized image
//! is from the trace; per env-mapped object, what its traced reflection or refraction holds
//! that an environment map cannot. Measured here, printed by the command line.

use std::fmt::{self, Write as _};

use image::RgbImage;
use scene::{Interfaces, Material, MirrorAlgorithm, MirrorShading, ObjectEnvironment, Scene};
use trace::{Census, Surface};

use crate::{CompareError, ErrorMap, Metrics};

/// The comparison of a rasterized and a traced image of one scene, surface by surface (the
/// pixels whose centre sees the surface first in the trace).
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceReport {
    /// One row per object, then per planar mirror, then the environment (background).
    pub surfaces: Vec<SurfaceRow>,
    /// Per env-mapped object (chrome, glass), in scene order.
    pub env_mapped: Vec<EnvMapped>,
    /// The scene's planar mirrors, when it has any.
    pub mirrors: Option<MirrorNote>,
    /// The threshold the rows' `over_threshold` was counted with.
    pub threshold: f64,
    /// The trace's maximum chrome and glass bounces: what the explanation may say the trace
    /// shows depends on it (at 0 the trace env-maps too).
    pub trace_depth: u32,
    /// Per physically based object, in scene order.
    pub pbr: Vec<PbrRow>,
    /// The trace's Monte Carlo samples per pixel centre (1 unless
    /// [`SurfaceReport::with_trace_spp`] says otherwise): its noise is in the pbr figures.
    pub trace_spp: u32,
}

/// A physically based object's pixels compared: what the rasterizer's split-sum
/// image-based lighting (and the prefiltering of its environment) costs against the
/// trace's Monte Carlo integral.
#[derive(Clone, Debug, PartialEq)]
pub struct PbrRow {
    /// The object's name.
    pub name: String,
    /// Its perceptual roughness factor.
    pub roughness: f32,
    /// Its metalness factor.
    pub metallic: f32,
    /// Which surface.
    pub surface: Surface,
    /// The metrics over its pixels; `None` when no pixel centre sees it.
    pub metrics: Option<Metrics>,
}

/// One surface's pixels compared.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceRow {
    /// Its name and kind: `ball (chrome)`, `left (planar mirror)`, `environment (background)`.
    pub label: String,
    /// Which surface.
    pub surface: Surface,
    /// The metrics over its pixels; `None` when no pixel centre sees it.
    pub metrics: Option<Metrics>,
    /// The mean per-pixel error ([`ErrorMap::mean`]) over its pixels (0 when not visible).
    pub mean_error: f64,
}

/// What an env-mapped object's traced pixels show that its environment map cannot.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMapped {
    /// The object's name.
    pub name: String,
    /// How many pixel centres see it first (0: not visible, the rest is empty).
    pub pixels: usize,
    /// How it is env-mapped, which says what the map cannot hold.
    pub technique: Technique,
    /// What its reflections (chrome) or what is seen through it (glass) meet nearer than the
    /// environment, each with how many of the object's traced rays meet it, most first;
    /// names as the report prints them (`itself`, another object, `left (planar mirror)`).
    pub nearer: Vec<(String, u32)>,
    /// The object's traced rays that came out (reflected or through it), all counted.
    pub rays: u32,
    /// How many of them meet the object itself (self-reflection).
    pub self_rays: u32,
}

impl EnvMapped {
    /// `n` of [`EnvMapped::rays`] as a share (0 to 1).
    fn share(&self, n: u32) -> f64 {
        n as f64 / self.rays.max(1) as f64
    }

    /// The share (0 to 1) of its traced rays that meet something nearer than the environment.
    pub fn nearer_share(&self) -> f64 {
        self.share(self.nearer.iter().map(|s| s.1).sum())
    }

    /// The share (0 to 1) of its traced rays that meet the object itself.
    pub fn self_share(&self) -> f64 {
        self.share(self.self_rays)
    }
}

/// How an object is env-mapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Technique {
    /// Glass: refracted once (`single`, the lecture's single interface) or twice through its
    /// bounding sphere.
    Glass {
        /// One interface.
        single: bool,
    },
    /// Chrome with a dynamic cube map (parallax, never the object itself).
    DynamicCube,
    /// Chrome with a sphere map (right only for the view it was made for).
    SphereMap,
    /// Chrome looking up reflection probes (parallax-corrected where they have a proxy).
    Probe,
    /// Chrome under the scene's environment map.
    EnvMap,
}

/// The planar mirrors and the algorithm that drew them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MirrorNote {
    /// How many there are.
    pub count: usize,
    /// The rasterizer's algorithm.
    pub algorithm: MirrorAlgorithm,
    /// The stencil algorithm's recursion depth.
    pub depth: u32,
}

impl SurfaceReport {
    /// Compares `raster` and `traced` (8-bit sRGB, as the PNGs hold; `map` their per-pixel
    /// error) over each surface of `scene` as `census` (the trace's, same size) sees them;
    /// `trace_depth` is the maximum bounces `traced` was traced with.
    pub fn new(
        scene: &Scene,
        census: &Census,
        raster: &RgbImage,
        traced: &RgbImage,
        map: &ErrorMap,
        threshold: f64,
        trace_depth: u32,
    ) -> Result<SurfaceReport, CompareError> {
        let mut rows: Vec<(String, Surface)> = scene
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| {
                (
                    format!("{} ({})", o.name, kind(&o.material)),
                    Surface::Object(i),
                )
            })
            .collect();
        rows.extend(
            scene
                .mirrors
                .iter()
                .enumerate()
                .map(|(j, m)| (format!("{} (planar mirror)", m.name), Surface::Mirror(j))),
        );
        rows.push(("environment (background)".to_string(), Surface::Environment));
        let mut surfaces = Vec::with_capacity(rows.len());
        for (label, surface) in rows {
            let (metrics, mean_error) = if census.pixels(surface) == 0 {
                (None, 0.0)
            } else {
                let mask = census.mask(surface);
                let m = Metrics::of_rgb8_masked(raster, traced, &mask, threshold)?;
                (Some(m), map.mean(Some(&mask))?)
            };
            surfaces.push(SurfaceRow {
                label,
                surface,
                metrics,
                mean_error,
            });
        }
        let env_mapped = scene
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.material.uses_environment())
            .map(|(i, _)| env_mapped(scene, census, i))
            .collect();
        let pbr = scene
            .objects
            .iter()
            .zip(&surfaces)
            .filter_map(|(o, row)| match &o.material {
                Material::Pbr(p) => Some(PbrRow {
                    name: o.name.clone(),
                    roughness: p.roughness,
                    metallic: p.metallic,
                    surface: row.surface,
                    metrics: row.metrics,
                }),
                _ => None,
            })
            .collect();
        let mirrors = (!scene.mirrors.is_empty()).then_some(MirrorNote {
            count: scene.mirrors.len(),
            algorithm: scene.settings.mirrors,
            depth: scene.settings.mirror_depth,
        });
        Ok(SurfaceReport {
            surfaces,
            env_mapped,
            mirrors,
            threshold,
            trace_depth,
            pbr,
            trace_spp: 1,
        })
    }

    /// The report of a trace with `spp` Monte Carlo samples per pixel centre.
    pub fn with_trace_spp(mut self, spp: u32) -> SurfaceReport {
        self.trace_spp = spp;
        self
    }

    /// Per physically based object, the PSNR over its pixels and what it measures (nothing
    /// when the scene has none).
    pub fn split_sum(&self) -> impl fmt::Display + '_ {
        SplitSum(self)
    }

    /// The per-surface table, one line per surface, names aligned.
    pub fn table(&self) -> impl fmt::Display + '_ {
        Table(self)
    }

    /// The explanation: per env-mapped object and for the mirrors, what environment mapping
    /// misses in this scene, one bullet each.
    pub fn misses(&self) -> impl fmt::Display + '_ {
        Misses(self)
    }
}

fn kind(m: &Material) -> &'static str {
    match m {
        Material::Phong(_) => "lit",
        Material::Mirror(m) if m.shading == MirrorShading::SphereMap => "chrome, sphere map",
        Material::Mirror(_) => "chrome",
        Material::Glass(_) => "glass",
        Material::Pbr(_) => "pbr",
    }
}

/// Names what a census surface is, as seen from object `me`.
fn surface_name(scene: &Scene, s: Surface, me: usize) -> String {
    match s {
        Surface::Environment => "the environment".to_string(),
        Surface::Object(i) if i == me => "itself".to_string(),
        Surface::Object(i) => scene.objects[i].name.clone(),
        Surface::Mirror(j) => format!("{} (planar mirror)", scene.mirrors[j].name),
    }
}

fn env_mapped(scene: &Scene, census: &Census, i: usize) -> EnvMapped {
    let object = &scene.objects[i];
    let technique = match (&object.material, &object.environment) {
        (Material::Glass(g), _) => Technique::Glass {
            single: g.interfaces == Interfaces::Single,
        },
        (_, ObjectEnvironment::DynamicCube { .. }) => Technique::DynamicCube,
        (_, ObjectEnvironment::SphereMap(_)) => Technique::SphereMap,
        _ if !scene.probes_of(i).is_empty() => Technique::Probe,
        _ => Technique::EnvMap,
    };
    let seen = census.seen_by(i);
    EnvMapped {
        name: object.name.clone(),
        pixels: census.pixels(Surface::Object(i)),
        technique,
        nearer: seen
            .iter()
            .filter(|s| s.0 != Surface::Environment)
            .map(|&(s, n)| (surface_name(scene, s, i), n))
            .collect(),
        rays: seen.iter().map(|s| s.1).sum(),
        self_rays: seen
            .iter()
            .find(|s| s.0 == Surface::Object(i))
            .map_or(0, |s| s.1),
    }
}

struct Table<'a>(&'a SurfaceReport);

impl fmt::Display for Table<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.0;
        let width = r
            .surfaces
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(0);
        for row in &r.surfaces {
            let label = &row.label;
            let Some(m) = &row.metrics else {
                writeln!(f, "  {label:<width$}  not visible")?;
                continue;
            };
            writeln!(
                f,
                "  {label:<width$}  {:>7} px  PSNR {:>9}  mean error {:.4}  over {}: {:>5.1}%",
                m.pixels,
                if m.psnr.is_infinite() {
                    "inf".to_string()
                } else {
                    format!("{:.2} dB", m.psnr)
                },
                row.mean_error,
                r.threshold,
                100.0 * m.over_threshold
            )?;
        }
        Ok(())
    }
}

struct SplitSum<'a>(&'a SurfaceReport);

impl fmt::Display for SplitSum<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.0;
        if r.pbr.is_empty() {
            return Ok(());
        }
        let width = r
            .pbr
            .iter()
            .map(|p| p.name.chars().count())
            .max()
            .unwrap_or(0);
        for p in &r.pbr {
            let name = &p.name;
            let factors = format!("roughness {:.2}, metallic {:.2}", p.roughness, p.metallic);
            match &p.metrics {
                None => writeln!(f, "  {name:<width$}  {factors}  not visible")?,
                Some(m) => writeln!(
                    f,
                    "  {name:<width$}  {factors}  {:>7} px  PSNR {}",
                    m.pixels,
                    if m.psnr.is_infinite() {
                        "inf".to_string()
                    } else {
                        format!("{:.2} dB", m.psnr)
                    }
                )?,
            }
        }
        writeln!(
            f,
            "  This is what the split-sum approximation costs (the prefiltered GGX chain, the \
             DFG table and the irradiance, against the trace's Monte Carlo integral of the \
             same BRDF), plus the trace's own noise at {} sample{} per pixel centre{}.",
            r.trace_spp,
            if r.trace_spp == 1 { "" } else { "s" },
            if r.trace_spp < 256 {
                " (too few: use --spp 256 or more)"
            } else {
                ""
            }
        )
    }
}

struct Misses<'a>(&'a SurfaceReport);

impl fmt::Display for Misses<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.0;
        let mut out = String::new();
        for o in &r.env_mapped {
            let name = &o.name;
            if o.pixels == 0 {
                writeln!(out, "- {name}: not visible from this camera.")?;
                continue;
            }
            let glass = matches!(o.technique, Technique::Glass { .. });
            let verb = if glass { "show through it" } else { "reflect" };
            let what = match o.technique {
                Technique::Glass { single } => format!(
                    "glass; the rasterizer refracts {} and looks the environment up along the \
                     refracted ray, {}",
                    if single {
                        "once (the lecture's single interface)"
                    } else {
                        "twice through its bounding sphere"
                    },
                    if r.trace_depth == 0 && single {
                        "as the trace does at max depth 0 (both weigh it by Fresnel against the \
                         reflected ray's lookup)"
                    } else if r.trace_depth == 0 {
                        "where the trace, at max depth 0, looks it up after the first refraction"
                    } else {
                        "the trace refracts in and out again (Fresnel and total internal \
                         reflection at both interfaces), so what is seen through it is shifted \
                         and inverted differently"
                    }
                ),
                Technique::DynamicCube => "chrome with a dynamic cube map: the map holds the \
                     other objects, but seen from the object's centre, not from each surface \
                     point (parallax), and never the object itself"
                    .to_string(),
                Technique::SphereMap => {
                    "chrome with a sphere map, right only for the view it was made for".to_string()
                }
                Technique::Probe => "chrome with a reflection probe: the probe holds the \
                     scene seen from its capture point, looked up toward where the reflected ray \
                     leaves its proxy, so what lies on the proxy is in place and what stands \
                     off it is shifted (parallax), and the object itself is never in it"
                    .to_string(),
                Technique::EnvMap => "chrome, env-mapped: the map is the world at infinity, \
                     so nearby objects and the object itself are missing from its reflection"
                    .to_string(),
            };
            writeln!(out, "- {name} ({} px): {what}.", o.pixels)?;
            if !glass && r.trace_depth == 0 {
                writeln!(
                    out,
                    "  At max depth 0 the trace looks the scene's environment up along the \
                     reflected ray."
                )?;
            }
            // The bounces the trace needs to reach what is nearer: chrome's reflected ray is
            // its first; through glass, the ray out is the second.
            let reaches = r.trace_depth >= if glass { 2 } else { 1 };
            if o.nearer.is_empty() {
                writeln!(
                    out,
                    "  In the trace all of its pixels {verb} the environment only: here the \
                     map is right but for parallax-free lookups and the refraction model."
                )?;
            } else {
                let near: Vec<String> = o
                    .nearer
                    .iter()
                    .map(|(s, n)| format!("{s} {:.1}%", 100.0 * *n as f64 / o.rays.max(1) as f64))
                    .collect();
                if reaches {
                    writeln!(
                        out,
                        "  In the trace {:.1}% of its pixels {verb} something nearer than the \
                         environment: {}.",
                        100.0 * o.nearer_share(),
                        near.join(", ")
                    )?;
                } else {
                    writeln!(
                        out,
                        "  {:.1}% of its pixels would {verb} something nearer than the \
                         environment ({}), but the trace, stopped at max depth {}, looks the \
                         environment up there too.",
                        100.0 * o.nearer_share(),
                        near.join(", "),
                        r.trace_depth
                    )?;
                }
            }
            if o.self_rays > 0 && reaches {
                writeln!(
                    out,
                    "  {:.1}% see the object itself (self-reflection), which no environment \
                     map can show.",
                    100.0 * o.self_share()
                )?;
            }
        }
        if let Some(m) = &r.mirrors {
            if m.algorithm == MirrorAlgorithm::ReflectFirst {
                writeln!(
                    out,
                    "- planar mirrors ({}), drawn reflect-first (z-buffer only): the reflected \
                     world leaks outside the mirror wherever nothing real is drawn over it, and \
                     no mirror shows another; the trace shows the exact reflection (what the \
                     stencil algorithm draws).",
                    m.count
                )?;
            } else {
                writeln!(
                    out,
                    "- planar mirrors ({}): the stencil algorithm reflects the scene exactly \
                     (to mirror depth {}), as the trace does; differences there are the \
                     env-mapped objects seen in them.",
                    m.count, m.depth
                )?;
            }
        }
        if r.env_mapped.is_empty() {
            writeln!(
                out,
                "- nothing is env-mapped here: remaining differences are rasterization (pixel \
                 coverage at edges) and, with shadows on, the shadow maps' filtered edges \
                 against the trace's hard ones."
            )?;
        }
        f.write_str(&out)
    }
}
