//! Errors of the renderer.

/// What can go wrong preparing or rendering a scene.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The framebuffer or a draw was refused by the pipeline.
    #[error(transparent)]
    Raster(#[from] raster::RasterError),
    /// An environment map could not be loaded.
    #[error(transparent)]
    Envmap(#[from] envmap::EnvMapError),
    /// The job would take more memory than its limit.
    #[error(transparent)]
    Memory(#[from] budget::OverBudget),
    /// Something the scene asks for that this renderer cannot do.
    #[error("{0}")]
    Unsupported(String),
}
