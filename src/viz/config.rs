//! How often the heavy parts of a recording are logged.

/// How often the heavy parts are logged.
///
/// With the defaults a 4000-trial run of the neural gas with N = 300 makes an `.rrd` of about
/// 35 MB (measured, see `docs/rerun.md`), about 60 % of it the camera images.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VizConfig {
    /// Log both rendered camera images every this many trials, and at trials 0 and 1
    /// (0: never). Default 100 (two 560 x 480 8-bit images, about 0.5 MB).
    pub image_every: usize,
    /// Log the whole network (reference vectors on both image planes, in 3-D, SOM lattice)
    /// every this many trials, and at trials 0, 1, the last and the scenario's snapshot trials
    /// (0: only those). Default 20.
    pub network_every: usize,
}

impl Default for VizConfig {
    fn default() -> Self {
        VizConfig {
            image_every: 100,
            network_every: 20,
        }
    }
}
