//! Writes a fluid sequence whose grids change every frame, for timing sequences
//! (docs/performance.md §sequences): frames 1–N of the smoke-plume generator, one seed per
//! frame, as a Maya nCache (one .mcx per frame) beside a scene file that renders it.
//!
//!     cargo run --release -p nimbus-io --example fluid_sequence -- DIR [FRAMES] [RESOLUTION]
//!     nimbus render DIR/scene.toml --frames 1-24 -o DIR/out/frame.####.png

use nimbus_io::ncache::{self, CacheKind, Format};
use nimbus_scene::generate::{GeneratorKind, generate};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or("usage: fluid_sequence DIR [FRAMES] [RESOLUTION]")?,
    );
    let frames: i32 = args.next().map_or(Ok(24), |a| a.parse())?;
    let resolution: u32 = args.next().map_or(Ok(96), |a| a.parse())?;
    std::fs::create_dir_all(&dir)?;
    let mut grids = Vec::new();
    let mut dimensions = [1.0; 3];
    for frame in 1..=frames {
        let made = generate(GeneratorKind::SmokePlume, resolution, frame as u32)?;
        dimensions = made.dimensions.to_array();
        grids.push((frame, made.grids));
    }
    let list: Vec<_> = grids.iter().map(|(f, g)| (*f, g)).collect();
    let xml = ncache::write_fluid(
        &dir,
        "plume",
        "fluidShape1",
        CacheKind::OneFilePerFrame,
        Format::Mcx,
        250,
        &list,
        dimensions,
    )?;
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        "# written by crates/io/examples/fluid_sequence.rs: a new grid every frame\n\
         [render]\nresolution = [400, 300]\nbackground = [0.1, 0.1, 0.12]\n\n\
         [[container]]\nfile = \"plume.xml\"\nshape = \"fluidShape1\"\n\n\
         [container.shading]\ndensity_scale = 3.0\nopacity_input = \"density\"\nself_shadowing = true\n\n\
         [[light]]\ntype = \"directional\"\ndirection = [-0.6, -1.0, -0.4]\n",
    )?;
    println!(
        "{} ({frames} frames of {resolution}³), {}",
        xml.display(),
        scene.display()
    );
    Ok(())
}
