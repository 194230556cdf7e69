//! nimbus file formats, one module per format: OpenVDB input, Maya nCache and ASCII, glTF and OBJ
//! meshes, PNG and EXR images, and the scene loader that reads grid and mesh files for scene files.

pub mod image;
pub mod maya_ascii;
pub mod mesh;
pub mod ncache;
pub mod scene;
pub mod texture;
pub mod vdb;
