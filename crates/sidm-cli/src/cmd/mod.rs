//! One module per subcommand, each with `Args` (clap) and `run`.

pub mod compare;
pub mod flags;
pub mod info;
pub mod lod;
pub mod plot;
pub mod render;
pub mod report;
pub mod saliency;
pub mod scene;
pub mod simplify;
