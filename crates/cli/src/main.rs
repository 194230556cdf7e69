//! `nimbus`: render fluid containers, inspect files, compare images.
//!
//! The binary is thin: each subcommand parses its arguments into the libraries' validated types
//! and calls them (STYLE §8). Errors print their whole cause chain and exit with status 1.

mod cmd;

use clap::Parser;
use std::process::ExitCode;

/// nimbus: a volume renderer for simulated fluids.
#[derive(Debug, Parser)]
#[command(name = "nimbus", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Render a scene file (.toml) or an OpenVDB file (.vdb) to PNG or EXR.
    Render(cmd::render::Args),
    /// Show what a file holds (.vdb, .xml, .ma, .toml), or the GPU adapter (--gpu).
    Info(cmd::info::Args),
    /// Compare two images: PSNR, RMSE, mean and max absolute error, a difference image.
    Compare(cmd::compare::Args),
    /// Open a window that renders a file as it is edited and navigated (Maya's Alt+mouse).
    View(nimbus_viewer::Args),
    /// Time the GPU renderer and the reference side by side on the benchmark scenes.
    Bench(cmd::bench::Args),
}

/// Mesa's device-select Vulkan layer asks a Wayland compositor which GPU is the default and, on
/// a machine without one, prints `error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment.` twice on every GPU run. nimbus picks its adapter itself, so the layer is off
/// (`NODEVICE_SELECT`) unless the user set it up (`MESA_VK_DEVICE_SELECT`, `NODEVICE_SELECT`).
#[allow(
    unsafe_code,
    reason = "set_var is sound here: it runs first in main, before any other thread exists"
)]
fn quiet_device_select() {
    if std::env::var_os("MESA_VK_DEVICE_SELECT").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: no other thread exists yet to read the environment concurrently.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

fn main() -> ExitCode {
    quiet_device_select();
    // Any error exits with status 1, argument errors included (clap's own is 2).
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            let code = if err.use_stderr() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            };
            let _ = err.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Render(args) => cmd::render::run(args),
        Command::Info(args) => cmd::info::run(args),
        Command::Compare(args) => cmd::compare::run(args),
        Command::Bench(args) => cmd::bench::run(args),
        Command::View(args) => nimbus_viewer::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
