//! nimbus file formats, one module per format: OpenVDB input, PNG and EXR images, and the scene
//! loader that reads grid files for scene files.

pub mod image;
pub mod maya_ascii;
pub mod ncache;
pub mod scene;
pub mod vdb;
