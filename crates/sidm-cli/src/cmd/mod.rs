//! One module per subcommand, each with `Args` (clap) and `run`.

pub mod info;
pub mod simplify;
pub mod budget;
pub mod plot;
pub mod render;
pub mod compare;
pub mod saliency;
