//! The scenario's `[policy]` table: a built-in policy that is not one of the learners, chosen by
//! `kind`. Without `[policy]` a scenario runs its `[learner]` (what every scenario did before).
//!
//! Today's kind is `"broyden"`: uncalibrated visual servoing with an online Broyden estimate of
//! the image Jacobian (the baseline the field would otherwise use; the policy itself is
//! `experiment::Broyden`). The keys here are its parameters, in the units of the scenario files
//! (degrees, pixels); [`BroydenConfig`] holds them in SI.

use crate::validate::{ConfigError, in_range, positive};

/// `v` must be in `(0, hi]`.
fn above_zero_at_most(key: &str, v: f64, hi: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("must be in (0, {hi}], got {v}"),
        ))
    }
}
use serde::{Deserialize, Serialize};

/// `[policy]`: which built-in policy, and its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PolicySection {
    /// Uncalibrated visual servoing with Broyden's update of the image Jacobian.
    Broyden(BroydenConfig),
}

impl PolicySection {
    /// The `kind` as written.
    pub fn kind(&self) -> &'static str {
        match self {
            PolicySection::Broyden(_) => "broyden",
        }
    }

    /// Check every value; the error names the key (without the `policy.` prefix).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            PolicySection::Broyden(c) => c.validate(),
        }
    }
}

/// The parameters of uncalibrated visual servoing (Jagersand, Fuentes & Nelson 1997; Hosoda &
/// Asada 1994). Each move is `dθ = α J⁺ (u_target - v)` limited to a trust region; after each
/// move `J += β (dv - J dθ) dθᵀ / (dθᵀ dθ)` (Broyden's rank-1 secant update); `J` starts from
/// small exploratory joint moves at the first trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BroydenConfig {
    /// `α`, the gain of the Newton step. Default 1: the full step of the linear model, as in
    /// Jagersand et al. (1997), whose trust region, not the gain, keeps the steps safe.
    pub gain: f64,
    /// `β`, the rate of Broyden's update, in (0, 1]. Default 1: the secant condition
    /// `J_new dθ = dv` holds exactly after each move (Broyden 1965; Jagersand et al. 1997 use
    /// it so); below 1 the estimate averages over moves (Hosoda & Asada 1994's forgetting).
    pub rate: f64,
    /// The trust region at the start of each trial: the largest joint change of one move in
    /// any joint (degrees). Default 10°. The region then adapts move by move as in Jagersand,
    /// Fuentes & Nelson (1997), who take the trust-region rule of nonlinear optimisation
    /// (Moré 1983; Nocedal & Wright 2006, Algorithm 4.1): with `ρ` the ratio of the achieved to
    /// the predicted decrease of the image error, `ρ < 1/4` quarters the region, `ρ > 3/4` on a
    /// move the region cut doubles it, up to `trust_region_max_deg`. 10° is where the PUMA's
    /// image Jacobian of the paper's cameras changes by a few tens of percent.
    pub trust_region_deg: f64,
    /// The largest the trust region grows to (degrees). Default 40°: about the paper's
    /// workspace (targets within about ±50° of the rest pose), so that a good model reaches a
    /// far target in two moves.
    pub trust_region_max_deg: f64,
    /// The exploratory move of each joint at the first trial (degrees), from which `J` is
    /// first estimated by finite differences. Default 2°: a few pixels to tens of pixels in
    /// the paper's cameras, well above the detector's 0.5-pixel resolution (section III-B),
    /// small enough to stay in the linear range.
    pub explore_deg: f64,
    /// Skip Broyden's update after a move whose `‖dv‖` is below this (pixels). Default 0.5, the
    /// detector's quantisation step (section III-B), as the learners' `min_dv_px`: a move the
    /// cameras cannot resolve would teach `J dθ = 0` and, at `rate = 1`, make `J` singular along
    /// `dθ` (measured: on the rapier Fig. 7 run of seed 4 that ended every trial from trial 794
    /// on before this floor existed).
    pub min_dv_px: f64,
    /// Stop the trial's moves once the lamp is seen within this distance of the target
    /// (pixels, the norm over both cameras' four coordinates). Default 0.5: the detector's
    /// quantisation step (section III-B), below which a camera sees no difference.
    pub tolerance_px: f64,
}

impl Default for BroydenConfig {
    fn default() -> Self {
        BroydenConfig {
            gain: 1.0,
            rate: 1.0,
            trust_region_deg: 10.0,
            trust_region_max_deg: 40.0,
            explore_deg: 2.0,
            min_dv_px: 0.5,
            tolerance_px: 0.5,
        }
    }
}

impl BroydenConfig {
    /// Check every value; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        above_zero_at_most("gain", self.gain, 2.0)?;
        above_zero_at_most("rate", self.rate, 1.0)?;
        in_range("trust_region_deg", self.trust_region_deg, 1e-3, 90.0)?;
        in_range(
            "trust_region_max_deg",
            self.trust_region_max_deg,
            self.trust_region_deg,
            90.0,
        )?;
        in_range("explore_deg", self.explore_deg, 1e-3, 20.0)?;
        crate::validate::non_negative("min_dv_px", self.min_dv_px)?;
        positive("tolerance_px", self.tolerance_px)?;
        Ok(())
    }

    /// The trust region at the start of a trial (rad).
    pub fn trust_region(&self) -> f64 {
        self.trust_region_deg.to_radians()
    }

    /// The largest trust region (rad).
    pub fn trust_region_max(&self) -> f64 {
        self.trust_region_max_deg.to_radians()
    }

    /// The exploratory step (rad).
    pub fn explore(&self) -> f64 {
        self.explore_deg.to_radians()
    }
}
