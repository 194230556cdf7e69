//! Why the GPU cannot render a scene: one error type for the crate.

/// Why a scene cannot be rendered on this adapter.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// More containers than one march takes.
    #[error("the scene has {0} containers; the GPU march takes at most {1}")]
    TooManyContainers(usize, usize),
    /// A grid atlas would exceed the adapter's 3D texture size.
    #[error(
        "container `{container}` ({}x{}x{} voxels): the {what} would be {}x{}x{} texels, over the adapter's 3D texture limit of {limit}",
        resolution[0], resolution[1], resolution[2], size[0], size[1], size[2]
    )]
    TooLarge {
        /// The container that overflowed it.
        container: String,
        /// Its grid resolution.
        resolution: [u32; 3],
        /// Which texture.
        what: &'static str,
        /// The texture's size.
        size: [u32; 3],
        /// `max_texture_dimension_3d`.
        limit: u32,
    },
    /// A buffer or texture would exceed the adapter's memory limits.
    #[error("{what} needs {bytes} bytes, over the adapter's limit of {limit} bytes")]
    OutOfMemory {
        /// What it is.
        what: String,
        /// Its size.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// An image with meshes wider or taller than the adapter's 2D textures (the visibility
    /// pass draws at the output size).
    #[error(
        "a {width}x{height} image with meshes is over the adapter's 2D texture limit of {limit} pixels a side"
    )]
    ImageTooLarge {
        /// The output's width.
        width: u32,
        /// The output's height.
        height: u32,
        /// `max_texture_dimension_2d`.
        limit: u32,
    },
    /// Uploading would take more memory than the machine has available.
    #[error("{what} needs {bytes} bytes of memory, more than the {available} bytes available")]
    HostMemory {
        /// What it is.
        what: String,
        /// What it needs.
        bytes: u64,
        /// What the machine has available.
        available: u64,
    },
    /// The device was lost, ran out of memory or a readback failed.
    #[error("the GPU failed: {0}")]
    Device(String),
}
