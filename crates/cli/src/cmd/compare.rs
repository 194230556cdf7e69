//! `nimbus compare a b`: how two images differ.

use anyhow::{Context, Result, bail};
use std::path::PathBuf;

/// Arguments of `nimbus compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// First image (.exr or .png).
    a: PathBuf,
    /// Second image (.exr or .png).
    b: PathBuf,
    /// Write a heat map of the per-pixel difference here (.png or .exr).
    #[arg(long)]
    diff: Option<PathBuf>,
    /// The difference shown white-hot in the heat map.
    #[arg(long, default_value_t = 0.1)]
    diff_scale: f32,
}

/// Runs `nimbus compare`.
pub fn run(args: Args) -> Result<()> {
    let a = nimbus_io::image::read(&args.a).context("reading the first image")?;
    let b = nimbus_io::image::read(&args.b).context("reading the second image")?;
    let Some(d) = a.difference(&b) else {
        bail!(
            "{} is {}x{} but {} is {}x{}",
            args.a.display(),
            a.width,
            a.height,
            args.b.display(),
            b.width,
            b.height
        );
    };
    println!("psnr      {:.2} dB", d.psnr);
    println!("rmse      {:.6}", d.rmse);
    println!("mean abs  {:.6}", d.mean_abs);
    println!("max abs   {:.6}", d.max_abs);
    println!("max alpha {:.6}", d.max_alpha);
    if let Some(path) = &args.diff {
        let heat = a.heat_map(&b, args.diff_scale).context("sizes differ")?;
        nimbus_io::image::write(path, &heat, [0.0; 3], None)
            .context("writing the difference image")?;
        println!("diff      {}", path.display());
    }
    Ok(())
}
