//! One module per subcommand, each with its clap `Args` and a `run`.

pub mod bench;
pub mod compare;
pub mod info;
pub mod render;
