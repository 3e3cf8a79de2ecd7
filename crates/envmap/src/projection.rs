//! The projections a map can have, as a value: what a conversion produces and what a file
//! layout stores.

/// The projection of a map, independent of how it is packed into files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Projection {
    /// Six faces of a cube ([`crate::CubeMap`]).
    Cube,
    /// Latitude-longitude ([`crate::Equirect`]).
    Equirect,
    /// Mirror ball for one view ([`crate::SphereMap`]).
    Sphere,
    /// Unfolded octahedron ([`crate::Octahedral`]).
    Octahedral,
    /// Two paraboloids ([`crate::DualParaboloid`]).
    Paraboloid,
}

impl Projection {
    /// Every projection.
    pub const ALL: [Projection; 5] = [
        Projection::Cube,
        Projection::Equirect,
        Projection::Sphere,
        Projection::Octahedral,
        Projection::Paraboloid,
    ];
}

impl vocab::Vocabulary for Projection {
    const CONCEPT: &'static str = "projection";
    const ALL: &'static [Self] = &Projection::ALL;

    fn name(self) -> &'static str {
        match self {
            Projection::Cube => "cube",
            Projection::Equirect => "equirect",
            Projection::Sphere => "sphere",
            Projection::Octahedral => "octahedral",
            Projection::Paraboloid => "paraboloid",
        }
    }

    fn aliases(self) -> &'static [&'static str] {
        match self {
            Projection::Cube => &["cube-map", "cubemap"],
            Projection::Equirect => &["latlong", "lat-long", "equirectangular"],
            Projection::Sphere => &["sphere-map", "spheremap", "mirrorball", "mirror-ball"],
            Projection::Octahedral => &["octahedron"],
            Projection::Paraboloid => &["dual-paraboloid", "dualparaboloid"],
        }
    }

    fn description(self) -> &'static str {
        match self {
            Projection::Cube => "cube map",
            Projection::Equirect => "equirectangular",
            Projection::Sphere => "sphere map, re-made for each view",
            Projection::Octahedral => "octahedral",
            Projection::Paraboloid => "dual paraboloid",
        }
    }
}
vocab::display_and_from_str!(Projection);
