//! The nimbus GPU renderer on wgpu. Its modules in dependency order (none imports a later one):
//! bindings (group 0's binding numbers), error (the crate's error type), device (the adapter,
//! waits, compiled programs and how many), linear (tables as 2D textures read as one row),
//! cache_rules (how fine each light cache is, near
//! samples), shaders (the WGSL sources; the prelude of constants, enum values and shared records
//! Rust emits), layout (where containers go and what shaders are specialised from, no GPU: the
//! values buffer's bytes), atlas (the scene's data on the GPU: grids, ramps, bricks, values),
//! plan (who shadows whom), scene_block (the scene's structure as constants, accessors into the
//! values buffer, the glue), light_cache (the exact cache fill), shadow (the fill dispatch and the
//! Fourier opacity maps), march (the volume pass), upsample (the reduced volume pass to the
//! output size), frame (the passes of a frame in order, and edits: `frame::Prepared`), testing
//! (what the tests share). The tests hold the WGSL to the Rust definitions and the images to the
//! CPU reference.

pub mod atlas;
pub mod bindings;
pub mod cache_rules;
mod depth_maps;
mod depth_views;
pub mod device;
pub mod error;
pub mod frame;
pub mod layout;
pub mod light_cache;
mod linear;
pub mod march;
pub mod plan;
pub mod scene_block;
pub mod shaders;
pub mod shadow;
pub mod splat;
mod surfaces;
pub mod testing;
mod upsample;
mod visibility;

pub use device::Gpu;
pub use error::Error;

/// The crate's fixed shaders, composed, by name (the naga validation test walks this list, with
/// each scene's own shaders from [`march::sources`]).
pub fn all_shaders() -> Vec<(&'static str, String)> {
    vec![
        (
            "params+shading",
            [shaders::prelude().as_str(), shaders::SHADING].concat(),
        ),
        (
            "texture",
            [
                shaders::prelude().as_str(),
                &shaders::permutation(),
                shaders::SHADING,
                shaders::TEXTURE,
            ]
            .concat(),
        ),
        ("eval_shading", testing::Composition::default().kernel()),
        ("upsample", upsample::shader()),
        (
            "fom_bake",
            shadow::bake_source(&shadow::MapOptions::default()),
        ),
    ]
}
