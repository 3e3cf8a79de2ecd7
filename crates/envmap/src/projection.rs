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
