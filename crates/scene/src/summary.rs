//! A scene's human-readable summary.

use std::fmt::Write;

use glam::Vec3;

use crate::environment::{EnvironmentSource, ObjectEnvironment, SphereMapSource, SphereMapView};
use crate::material::{Ior, Material};
use crate::{Light, Scene};

/// A number with at most 4 decimals, no trailing zeros, and no negative zero.
fn num(x: f32) -> String {
    let s = format!("{:.4}", x + 0.0);
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

fn v(x: Vec3) -> String {
    format!("({}, {}, {})", num(x.x), num(x.y), num(x.z))
}

fn material(m: &Material) -> String {
    match m {
        Material::Phong(p) => match &p.checker {
            Some(c) => format!(
                "phong, checker {} {} / {}",
                c.size,
                v(c.color_a),
                v(c.color_b)
            ),
            None => format!("phong {}", v(p.color)),
        },
        Material::Mirror(m) => format!("mirror (chrome), {:?}, tint {}", m.shading, v(m.tint)),
        Material::Glass(g) => {
            let ior = match g.ior {
                Ior::Scalar(n) => format!("{n}"),
                Ior::Rgb(c) => format!("{} (dispersive)", v(c)),
            };
            format!(
                "glass, ior {ior}, {:?} interface(s), fresnel {}",
                g.interfaces,
                if g.fresnel { "on" } else { "off" }
            )
        }
        Material::Pbr(p) => {
            let mut s = format!(
                "pbr, base {}, metallic {}, roughness {}",
                v(p.base_color),
                num(p.metallic),
                num(p.roughness)
            );
            if p.emissive != Vec3::ZERO {
                s += &format!(", emissive {}", v(p.emissive));
            }
            if p.ior != 1.5 {
                s += &format!(", ior {}", num(p.ior));
            }
            if p.transmission > 0.0 {
                s += &format!(", transmission {}", num(p.transmission));
                if let Some(vol) = &p.volume {
                    s += &format!(", volume thickness {}", num(vol.thickness));
                }
            }
            let textures: Vec<&str> = p.textures.iter().map(|(name, _)| name).collect();
            if !textures.is_empty() {
                s += &format!(", textures {}", textures.join(" "));
            }
            s
        }
    }
}

fn object_env(e: &ObjectEnvironment) -> Option<String> {
    match e {
        ObjectEnvironment::Scene => None,
        ObjectEnvironment::DynamicCube {
            size,
            refresh,
            proxy,
        } => Some(format!(
            "dynamic cube map {size}², {}{}",
            if *refresh { "every frame" } else { "once" },
            if proxy.is_some() {
                ", parallax-corrected"
            } else {
                ""
            }
        )),
        ObjectEnvironment::SphereMap(SphereMapSource::File { path, .. }) => {
            Some(format!("sphere map {}", path.display()))
        }
        ObjectEnvironment::SphereMap(SphereMapSource::Baked {
            view,
            size,
            quantize,
        }) => Some(format!(
            "sphere map {size}² baked {}{}",
            match view {
                SphereMapView::Fixed { eye, .. } => format!("for the view from {}", v(*eye)),
                SphereMapView::PerView => "per view".to_owned(),
            },
            quantize.map(|q| format!(", {q}-bit")).unwrap_or_default()
        )),
    }
}

pub(crate) fn summary(s: &Scene) -> String {
    let mut o = String::new();
    let c = &s.camera;
    let _ = writeln!(
        o,
        "camera: eye {} target {} up {}, fov_y {}°, near {}, far {}{}",
        v(c.eye),
        v(c.target),
        v(c.up),
        c.fov_y_degrees,
        c.near,
        c.far,
        c.animation
            .map(|a| format!(", turntable {} frames over {}°", a.frames, a.degrees))
            .unwrap_or_default()
    );
    let e = &s.environment;
    let source = match &e.source {
        EnvironmentSource::File { path, layout, .. } => format!(
            "file {}{}",
            path.display(),
            layout
                .map(|l| format!(" ({})", l.name()))
                .unwrap_or_default()
        ),
        EnvironmentSource::Builtin(b) => {
            format!("built-in \"{}\" ({}; {})", b.name, b.file_name, b.credit)
        }
        EnvironmentSource::Procedural(p) => format!("procedural \"{p}\""),
        EnvironmentSource::Color(col) => format!("colour {}", v(*col)),
    };
    let _ = writeln!(
        o,
        "environment: {source}{}{}{}",
        if e.exposure != 0.0 {
            format!(", exposure {:+} stops", e.exposure)
        } else {
            String::new()
        },
        e.bake
            .map(|b| format!(
                ", baked to {:?} {}²{}",
                b.layout,
                b.size,
                b.quantize
                    .map(|q| format!(" at {q} bits"))
                    .unwrap_or_default()
            ))
            .unwrap_or_default(),
        match e.texels {
            envmap::Texels::F32 => "",
            envmap::Texels::F16 => ", held in half floats (f16)",
        }
    );
    let _ = writeln!(
        o,
        "objects: {} ({} triangles)",
        s.objects.len(),
        s.triangle_count()
    );
    for obj in &s.objects {
        let b = obj.world_bounds();
        let _ = writeln!(
            o,
            "  {}: {} vertices, {} triangles{}; {}{}; world bounds {} .. {}",
            crate::error::printable(&obj.name),
            obj.mesh.vertex_count(),
            obj.mesh.triangle_count(),
            if obj.mesh.degenerate_dropped > 0 {
                format!(" ({} degenerate dropped)", obj.mesh.degenerate_dropped)
            } else {
                String::new()
            },
            material(&obj.material),
            object_env(&obj.environment)
                .map(|x| format!(", {x}"))
                .unwrap_or_default(),
            v(b.min),
            v(b.max)
        );
    }
    let _ = writeln!(o, "lights: {}", s.lights.len());
    for (index, l) in s.lights.iter().enumerate() {
        let _ = match l {
            Light::Directional { direction, color } => {
                writeln!(
                    o,
                    "  directional toward {}, colour {}",
                    v(*direction),
                    v(*color)
                )
            }
            Light::Point {
                position, color, ..
            } => writeln!(o, "  point at {}, colour {}", v(*position), v(*color)),
            Light::Spot {
                position,
                axis,
                color,
                cos_inner,
                cos_outer,
                ..
            } => writeln!(
                o,
                "  spot at {} along {}, cone {}° to {}°, colour {}",
                v(*position),
                v(*axis),
                num(cos_inner.clamp(-1.0, 1.0).acos().to_degrees()),
                num(cos_outer.clamp(-1.0, 1.0).acos().to_degrees()),
                v(*color)
            ),
        };
        let _ = match s.light_shadow(index) {
            Some(sh) => writeln!(
                o,
                "    shadow map {0}x{0}, bias {1} texels, filter {2}",
                sh.size,
                num(sh.bias),
                sh.filter
            ),
            None => writeln!(o, "    casts no shadow"),
        };
    }
    let _ = writeln!(o, "mirrors: {}", s.mirrors.len());
    for m in &s.mirrors {
        let _ = writeln!(
            o,
            "  {}: {} vertices, normal {}, area {:.4}, tint {} {}",
            crate::error::printable(&m.name),
            m.polygon.len(),
            v(m.normal),
            m.area(),
            v(m.tint),
            match m.tint_mode {
                crate::TintMode::Multiply => "multiplied".to_owned(),
                crate::TintMode::Blend => format!("blended at {}", m.tint_alpha),
            }
        );
    }
    if !s.probes.is_empty() {
        let _ = writeln!(o, "probes: {}", s.probes.len());
    }
    for (k, p) in s.probes.iter().enumerate() {
        let shape = |sh: &crate::ProbeShape| match sh {
            crate::ProbeShape::Box { half_size, .. } => {
                format!("box of half size {}", v(*half_size))
            }
            crate::ProbeShape::Sphere { radius, .. } => {
                format!("sphere of radius {}", num(*radius))
            }
        };
        let users: Vec<String> = (0..s.objects.len())
            .filter(|&i| s.probes_of(i).contains(&k))
            .map(|i| crate::error::printable(&s.objects[i].name))
            .collect();
        let _ = writeln!(
            o,
            "  {}: captured at {} ({}² faces, {}), proxy {}, influence {} blended over {}; used by {}",
            crate::error::printable(&p.name),
            v(p.position),
            p.size,
            vocab::Vocabulary::name(p.refresh),
            p.proxy
                .as_ref()
                .map_or_else(|| "none (at infinity)".to_owned(), shape),
            shape(&p.influence),
            num(p.blend),
            if users.is_empty() {
                "no object".to_owned()
            } else {
                users.join(", ")
            }
        );
    }
    let st = &s.settings;
    let _ = writeln!(
        o,
        "settings: mirrors {:?}, depth {}, env-map coordinates per {:?}, background {}{}, shadows {}, trace depth {}, tone map {}{}{}",
        st.mirrors,
        st.mirror_depth,
        st.envmap_interp,
        if st.background { "on" } else { "off" },
        st.size
            .map(|(w, h)| format!(", size {w}x{h}"))
            .unwrap_or_default(),
        if st.shadows { "on" } else { "off" },
        st.trace_depth,
        s.tone_map(),
        if st.tone_map.is_none() {
            " (the default for its materials)"
        } else {
            ""
        },
        if st.exposure != 0.0 {
            format!(", exposure {:+} EV", st.exposure)
        } else {
            String::new()
        }
    );
    for w in &s.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    o
}
