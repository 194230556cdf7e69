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
    let mut text = format!(
        "psnr      {:.2} dB\nrmse      {:.6}\nmean abs  {:.6}\nmax abs   {:.6}\nmax alpha {:.6}\n",
        d.psnr, d.rmse, d.mean_abs, d.max_abs, d.max_alpha
    );
    if let Some(path) = &args.diff {
        let heat = a.heat_map(&b, args.diff_scale).context("sizes differ")?;
        nimbus_io::image::write(path, &heat, [0.0; 3], None)
            .context("writing the difference image")?;
        text.push_str(&format!("diff      {}\n", path.display()));
    }
    // a closed pipe (`nimbus compare a b | head -1`) is not an error
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
