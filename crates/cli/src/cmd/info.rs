//! `nimbus info`: what a file holds.

use anyhow::{Result, bail};
use nimbus_io::vdb;
use std::path::PathBuf;

/// Arguments of `nimbus info`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// An OpenVDB file (.vdb), a Maya nCache description (.xml) or a scene file (.toml).
    input: PathBuf,
}

/// Runs `nimbus info`.
pub fn run(args: Args) -> Result<()> {
    match nimbus_io::scene::extension(&args.input).as_deref() {
        Some("vdb") => vdb_info(&args),
        Some("toml") => scene_info(&args),
        Some("xml") => ncache_info(&args),
        _ => bail!(
            "{}: unknown file kind (nimbus info reads .vdb, .xml (Maya nCache) and .toml)",
            args.input.display()
        ),
    }
}

fn vdb_info(args: &Args) -> Result<()> {
    let file = vdb::open(&args.input)?;
    let infos = file.info()?;
    let (major, minor) = file.library_version;
    println!(
        "{}: OpenVDB file version {}, library {major}.{minor}, {} grid(s)",
        args.input.display(),
        file.file_version,
        infos.len()
    );
    for (g, descriptor) in infos.iter().zip(&file.grids) {
        println!("grid `{}`", g.name);
        println!(
            "  type        {} ({})",
            descriptor.type_name,
            g.value_type.kind()
        );
        println!("  class       {}", class_name(g.class));
        match g.active_voxels {
            Some(n) => println!("  voxels      {n} active"),
            None => println!("  voxels      not read ({} grid)", g.value_type.kind()),
        }
        match g.active_bounds {
            Some((lo, hi)) => {
                let size = hi - lo + 1;
                println!(
                    "  bounds      [{}, {}, {}] .. [{}, {}, {}] ({}x{}x{} voxels)",
                    lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, size.x, size.y, size.z
                );
            }
            None => println!("  bounds      empty"),
        }
        match g.voxel_size {
            Some(v) => println!(
                "  voxel size  {:.6} {:.6} {:.6} ({})",
                v.x, v.y, v.z, g.map_type
            ),
            None => println!("  voxel size  unknown ({})", g.map_type),
        }
        match g.value_range {
            Some((lo, hi)) if g.value_type.is_vector() => {
                println!("  values      |v| {lo:.6} .. {hi:.6}")
            }
            Some((lo, hi)) => println!("  values      {lo:.6} .. {hi:.6}"),
            None => println!("  values      none"),
        }
        match vdb::Role::for_grid_name(&g.name) {
            Some(role) => println!("  nimbus      read as {}", role.name()),
            None => println!("  nimbus      not read unless a scene names it"),
        }
    }
    Ok(())
}

fn class_name(class: vdb::GridClass) -> &'static str {
    match class {
        vdb::GridClass::FogVolume => "fog volume",
        vdb::GridClass::LevelSet => "level set (not rendered: nimbus renders fog volumes)",
        vdb::GridClass::Staggered => "staggered",
        vdb::GridClass::Unknown => "unknown",
    }
}

fn scene_info(args: &Args) -> Result<()> {
    let input = nimbus_io::scene::open(&args.input)?;
    let scene = input.resolve(
        1,
        &Default::default(),
        &nimbus_io::scene::FileLoader::default(),
    )?;
    println!(
        "{}: {} container(s), {} light(s), {}x{} at {} spp",
        args.input.display(),
        scene.containers.len(),
        scene.lights.len(),
        scene.render.width,
        scene.render.height,
        scene.render.spp
    );
    for c in &scene.containers {
        let r = c.resolution;
        let d = c.dimensions;
        println!(
            "container `{}`: {}x{}x{} voxels, dimensions {:.4} {:.4} {:.4}, step {:.5}",
            c.name,
            r.x,
            r.y,
            r.z,
            d.x,
            d.y,
            d.z,
            c.step_local()
        );
    }
    for l in &scene.lights {
        println!(
            "light {:?}: intensity {}, colour {:?}",
            l.kind,
            l.intensity,
            l.color.to_array()
        );
    }
    let eye = scene.camera.position();
    println!(
        "camera at ({:.4}, {:.4}, {:.4}), focal length {} mm",
        eye.x, eye.y, eye.z, scene.camera.focal_length
    );
    Ok(())
}

fn ncache_info(args: &Args) -> Result<()> {
    use nimbus_io::ncache;
    let d = ncache::read_description(&args.input)?;
    let frames = d.frames();
    let kind = match d.kind {
        ncache::CacheKind::OneFile => "one file",
        ncache::CacheKind::OneFilePerFrame => "one file per frame",
    };
    println!(
        "{}: Maya nCache, {kind}, .{}, {} ticks per frame ({:.3} fps), ticks {}..{}",
        args.input.display(),
        d.format.extension(),
        d.ticks_per_frame,
        6000.0 / f64::from(d.ticks_per_frame.max(1)),
        d.start_tick,
        d.end_tick
    );
    match (frames.first(), frames.last()) {
        (Some(first), Some(last)) => {
            println!("frames      {} with data, {first} .. {last}", frames.len())
        }
        _ => println!("frames      none with data"),
    }
    for c in &d.channels {
        println!(
            "channel     {} ({}, {}, {:?} every {} ticks, {}..{})",
            c.name,
            c.kind.name(),
            c.interpretation,
            c.sampling,
            c.sampling_rate,
            c.start_tick,
            c.end_tick
        );
    }
    for shape in d.fluid_shapes() {
        match frames.first().map(|&f| d.read_fluid(&shape, f)) {
            Some(Ok(fluid)) => {
                let r = fluid.resolution;
                let grids = &fluid.grids;
                let present: Vec<&str> = [
                    ("density", grids.density.is_some()),
                    ("temperature", grids.temperature.is_some()),
                    ("fuel", grids.fuel.is_some()),
                    ("pressure", grids.pressure.is_some()),
                    ("velocity", grids.velocity.is_some()),
                    ("color", fluid.color.is_some()),
                ]
                .into_iter()
                .filter_map(|(name, on)| on.then_some(name))
                .collect();
                println!(
                    "fluid       {shape}: {}x{}x{} voxels; {}",
                    r.x,
                    r.y,
                    r.z,
                    present.join(", ")
                );
            }
            Some(Err(e)) => println!("fluid       {shape}: {e}"),
            None => println!("fluid       {shape}"),
        }
    }
    Ok(())
}
