//! The run's independent random streams, each seeded from the scenario seed (the evaluation's
//! from `[evaluation] seed`).

/// Independent random streams derived from the scenario seed, so that the target sequence is
/// the same for the learner and the oracle, whatever else draws random numbers.
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    Targets = 1,
    Cameras = 2,
    Learner = 3,
    /// The held-out test targets of `[evaluation]`, seeded from `[evaluation] seed` (not the
    /// run's seed: the same targets for every run of a study).
    EvalTargets = 4,
    /// The cameras' noise during an evaluation, seeded from `[evaluation] seed` too, so that
    /// the training run's camera stream is never drawn from by an evaluation.
    EvalCameras = 5,
}

/// The seed of one stream (SplitMix64 of the scenario seed and the stream number).
pub fn stream_seed(seed: u64, stream: Stream) -> u64 {
    let mut z = seed ^ ((stream as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
