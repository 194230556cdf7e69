//! The nimbus GPU renderer on wgpu: headless device setup, the volume pass (march) with its
//! Fourier-opacity-map shadows (shadow), the WGSL mirror of the shading model and its parameter
//! records, and the tests that hold them to the Rust definitions and to the CPU reference.

pub mod device;
pub mod march;
pub mod shaders;
pub mod shadow;
pub mod testing;

pub use device::Gpu;
