//! The nimbus GPU renderer on wgpu: headless device setup, the scene's data on the GPU (atlas) and
//! its records as WGSL constants (scene_block), the volume pass (march), the light
//! cache it reads its shadows from (shadow: exact shadow rays in light_cache, or Fourier opacity
//! maps), the WGSL mirror of the shading model and its parameter
//! records, and the tests that hold them to the Rust definitions and to the CPU reference.

pub mod atlas;
pub mod device;
pub mod light_cache;
pub mod march;
pub mod scene_block;
pub mod shaders;
pub mod shadow;
pub mod testing;

pub use device::Gpu;
