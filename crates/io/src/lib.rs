//! nimbus file formats, one module per format: OpenVDB input, PNG and EXR output.

pub mod vdb;
