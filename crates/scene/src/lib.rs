//! The nimbus model: fluid containers and their grids, the shading model shared by both renderers,
//! lights, Maya's camera and the scene file. Pure Rust: no GPU, no file formats.

pub mod grid;
