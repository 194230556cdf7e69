//! The nimbus model: fluid containers and their grids, the shading model shared by both renderers,
//! lights, Maya's camera and the scene file. Pure Rust: no GPU, no file formats.

pub mod camera;
pub mod fluid;
pub mod frames;
pub mod generate;
pub mod grid;
pub mod image;
pub mod light;
pub mod mesh;
pub mod mesh_generate;
pub mod navigate;
pub mod noise;
pub mod occupancy;
pub mod params;
pub mod ramp;
pub mod record;
pub mod sample;
pub mod scene;
pub mod shading;
pub mod texture;
pub mod transform;
