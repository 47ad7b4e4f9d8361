//! How the Gaussian sums of SPEC §3 are evaluated: exactly, or by one of the approximations
//! SPEC §3 and §5.4 allow.

/// How the Gaussian sums are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum SaliencyMode {
    /// The definition, to floating-point accuracy.
    #[default]
    Exact,
    /// Cell aggregates at the coarse scales of dense meshes, exact sums elsewhere (see
    /// `fast.rs` and the crate docs for its measured error); for large meshes.
    Fast,
    /// The exact definition in single precision (`single.rs`: f32 coordinates, weights and
    /// partial sums, 8 lanes a register): about half the exact kernel's work, saliency
    /// within ~1e-5; delta updates as in exact mode. An estimate (SPEC §5.4).
    Single,
    /// The budget loop's estimator (SPEC §5.4, `docs/decisions/031-estimator.md`): fast
    /// mode's aggregates where fast mode aggregates, with the scales it leaves exact in
    /// single precision; elsewhere [`SaliencyMode::Single`].
    Estimate,
}
