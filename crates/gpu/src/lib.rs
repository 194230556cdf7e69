//! The nimbus GPU renderer on wgpu (issue 3, in progress): headless device setup, the WGSL mirror
//! of the shading model and its parameter records, and the tests that hold them to the Rust
//! definitions. The volume pass itself is not here yet.

pub mod device;
pub mod shaders;
pub mod testing;
pub mod volume;

pub use device::Gpu;
