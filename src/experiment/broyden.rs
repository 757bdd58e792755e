//! Uncalibrated visual servoing with an online Broyden estimate of the image Jacobian: the
//! classical answer, without a learned map, to "put the gripper where the cameras see the
//! target" (Jagersand, Fuentes & Nelson 1997; Hosoda & Asada 1994). A baseline beside the
//! paper's learners, chosen in a scenario by `[policy] kind = "broyden"` (its keys:
//! [`BroydenConfig`], docs/scenarios.md).
//!
//! Every trial starts at the rest pose (`return_to_rest = true` is required), where the policy
//! asks the loop for a look at the lamp ([`FirstLook`]). Each move is
//! `dθ = α J⁺ (u_target - v)` from where the lamp was last seen, scaled down so that no joint
//! changes by more than the trust region (which starts each trial at `trust_region_deg` and
//! adapts to how well the linear model predicted the last move, [`BroydenConfig`]); after each
//! move the 4×3 image Jacobian `J`
//! (pixels/rad) is updated by Broyden's rank-1 secant rule
//! `J += β (dv - J dθ) dθᵀ / (dθᵀ dθ)` with the move's `dθ` and the change `dv` of where the
//! lamp is seen. The moves stop once the lamp is seen within `tolerance_px` of the target (the
//! trial's later fine-move columns stay empty, note `stopped_early`) or after the scenario's
//! `1 + fine_moves` moves. trials.csv reports them as the coarse move and the fine moves.
//!
//! `J` is all the memory this baseline has: it is first estimated by exploratory moves of
//! `explore_deg` in each joint from the rest pose (one joint per move, its column the change of
//! where the lamp is seen over the step; as many trials as it takes at the scenario's moves per
//! trial, counted in [`Broyden::exploration_moves`] and the saved state), then carried from move
//! to move and trial to trial, and saved in checkpoints and `policy_state.json`.
//!
//! The held-out evaluation runs a frozen copy: `J` as it is at the evaluation's trial, updated
//! within one test target as in training, and reset to the frozen `J` at the next target (the
//! updates within a target are discarded). It does not learn in the paper's sense
//! ([`Policy::learns`] is false): each completed trial is one step of the clock, so the
//! `at_step` events happen for it too.
//!
//! Every move goes through the loop's safety check, rig and cameras as any policy's; a
//! refused move follows `[learner] on_rejected`.

use super::error::PolicyError;
use super::policy::{FirstLook, Learned, Next, Policy, Truth};
use crate::learn::TrialData;
use crate::robot::Joints;
use crate::scenario::BroydenConfig;
use nalgebra::{Matrix3, Matrix4x3, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// Why the servo has no move (the `detail` of the failed trial).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum BroydenError {
    /// The loop gave no look at the lamp before the first move, or the cameras did not see it
    /// there: the servo has nothing to move from.
    #[error("broyden: the lamp is not seen at the start of the trial")]
    NotSeenAtStart,
    /// `JᵀJ` cannot be inverted (the estimate lost its rank).
    #[error("broyden: the image Jacobian estimate is singular")]
    SingularJacobian,
    /// A fine move came before the trial's coarse move.
    #[error("broyden: a fine move before the coarse move")]
    NoTrial,
}

/// Broyden's rank-1 update of the image Jacobian `j` with a move `dθ` (rad) and the change `dv`
/// (pixels) of where the lamp was seen: `J += β (dv - J dθ) dθᵀ / (dθᵀ dθ)`. Afterwards
/// `J_new dθ = (1 - β) J dθ + β dv` (the secant condition at `β = 1`). A move shorter than
/// 1e-9 rad changes nothing (returns false).
pub fn broyden_update(
    j: &mut Matrix4x3<f64>,
    dtheta: &Joints,
    dv: &Vector4<f64>,
    beta: f64,
) -> bool {
    let n2 = dtheta.norm_squared();
    if n2 < 1e-18 {
        return false;
    }
    let residual = dv - *j * dtheta;
    *j += residual * dtheta.transpose() * (beta / n2);
    true
}

/// The move `α J⁺ r` (rad), `J⁺ = (JᵀJ)⁻¹ Jᵀ` (damped near a singular `JᵀJ`), scaled down so that no joint changes by more than
/// `trust` (rad); whether the trust region cut it.
fn servo_step(
    j: &Matrix4x3<f64>,
    r: &Vector4<f64>,
    gain: f64,
    trust: f64,
) -> Result<(Vector3<f64>, bool), BroydenError> {
    let jt = j.transpose();
    let jtj: Matrix3<f64> = jt * j;
    // Near a singular estimate, the damped least-squares step (Levenberg-Marquardt, damping
    // 1e-9 of the trace) instead of the plain pseudo-inverse: the step stays finite and the
    // next moves' updates can restore the rank.
    let singular = jtj.determinant().abs() <= 1e-12 * jtj.trace().powi(3);
    let damped = jtj + Matrix3::identity() * (1e-9 * jtj.trace());
    let inv = if singular { damped } else { jtj }
        .try_inverse()
        .filter(|m| m.iter().all(|x| x.is_finite()))
        .ok_or(BroydenError::SingularJacobian)?;
    let step = inv * jt * r * gain;
    let m = step.amax();
    if m > trust {
        Ok((step * (trust / m), true))
    } else {
        Ok((step, false))
    }
}

/// The exploration of the first trials: from `base` (the rest pose, seen at `v_base`), one
/// joint moved by the exploratory step per move; `columns` holds the columns measured so far.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Exploration {
    columns: Vec<[f64; 4]>,
    #[serde(skip)]
    base: Option<(Joints, Vector4<f64>)>,
    /// The joint the last command moved, whose column the next look gives.
    #[serde(skip)]
    pending: Option<usize>,
}

/// What the servo saves between trials (`policy_state.json`, the checkpoint's `policy`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    /// `J` by rows (pixels/rad); `null` while exploring.
    jacobian: Option<[[f64; 3]; 4]>,
    /// The exploration's columns measured so far (pixels/rad), while exploring.
    exploration_columns: Vec<[f64; 4]>,
    /// Exploratory moves made.
    exploration_moves: u64,
    /// Broyden updates made.
    updates: u64,
    /// Moves the trust region cut.
    trust_limited: u64,
}

/// The uncalibrated visual servo (module docs).
#[derive(Debug, Clone)]
pub struct Broyden {
    config: BroydenConfig,
    j: Option<Matrix4x3<f64>>,
    exploration: Exploration,
    exploration_moves: u64,
    updates: u64,
    trust_limited: u64,
    /// The frozen copy's `J`, put back at each target (`None`: not a frozen copy).
    frozen_j: Option<Option<Matrix4x3<f64>>>,
    /// The trial's target and the last command with where the lamp was seen after it.
    u_target: Option<Vector4<f64>>,
    last: Option<(Joints, Vector4<f64>)>,
    /// The trust region now (rad).
    radius: f64,
    /// After a servo move: the image error before it, the error the model predicted after it,
    /// and whether the trust region cut it.
    predicted: Option<(f64, f64, bool)>,
}

impl Broyden {
    /// A servo that estimates `J` by exploration at its first trial.
    pub fn new(config: BroydenConfig) -> Self {
        Broyden {
            config,
            j: None,
            exploration: Exploration::default(),
            exploration_moves: 0,
            updates: 0,
            trust_limited: 0,
            frozen_j: None,
            u_target: None,
            last: None,
            radius: 0.0,
            predicted: None,
        }
    }

    /// A servo that starts from the image Jacobian `j` (pixels/rad) and explores nothing (for
    /// tests and studies of the servo from a known or a deliberately wrong start).
    pub fn with_jacobian(config: BroydenConfig, j: Matrix4x3<f64>) -> Self {
        Broyden {
            j: Some(j),
            ..Broyden::new(config)
        }
    }

    /// The current estimate of `J` (pixels/rad); `None` while exploring.
    pub fn jacobian(&self) -> Option<Matrix4x3<f64>> {
        self.j
    }

    /// Exploratory moves made so far.
    pub fn exploration_moves(&self) -> u64 {
        self.exploration_moves
    }

    /// Broyden updates made so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Moves the trust region cut so far.
    pub fn trust_limited(&self) -> u64 {
        self.trust_limited
    }

    /// The command that explores the next column from the trial's base, or `None` once `J`
    /// is complete.
    fn explore_next(&mut self) -> Option<Joints> {
        let (base, _) = self.exploration.base?;
        let k = self.exploration.columns.len();
        if k == 3 {
            return None;
        }
        let mut q = base;
        q[k] += self.config.explore();
        self.exploration.pending = Some(k);
        self.exploration_moves += 1;
        Some(q)
    }

    /// The trust-region rule (see [`BroydenConfig::trust_region_deg`]) after a servo move:
    /// `ρ` = achieved / predicted decrease of the image error.
    fn adapt_region(&mut self, v: &Vector4<f64>) {
        let (Some((before, predicted, cut)), Some(u)) = (self.predicted.take(), self.u_target)
        else {
            return;
        };
        let expected = before - predicted;
        if expected <= 0.0 {
            return;
        }
        let rho = (before - (u - v).norm()) / expected;
        if rho < 0.25 {
            self.radius *= 0.25;
        } else if rho > 0.75 && cut {
            self.radius = (2.0 * self.radius).min(self.config.trust_region_max());
        }
    }

    /// Take in where the lamp was seen after the last command: an exploration column, or a
    /// Broyden update (and the trust region's adaptation).
    fn absorb(&mut self, theta: &Joints, v: &Vector4<f64>) {
        self.adapt_region(v);
        if let Some(k) = self.exploration.pending.take() {
            if let Some((_, v_base)) = self.exploration.base {
                let col = (v - v_base) / self.config.explore();
                debug_assert_eq!(k, self.exploration.columns.len());
                self.exploration
                    .columns
                    .push([col[0], col[1], col[2], col[3]]);
                if self.exploration.columns.len() == 3 {
                    let c = &self.exploration.columns;
                    self.j = Some(Matrix4x3::from_fn(|r, k| c[k][r]));
                }
            }
        } else if let (Some(j), Some((theta_last, v_last))) = (self.j.as_mut(), self.last)
            && (v - v_last).norm() >= self.config.min_dv_px
            && broyden_update(j, &(theta - theta_last), &(v - v_last), self.config.rate)
        {
            self.updates += 1;
        }
        self.last = Some((*theta, *v));
    }

    /// The next move from `theta` where the lamp is seen at `v`: an exploratory one, the
    /// stop within the tolerance, or the servo's step.
    fn next_from(&mut self, theta: &Joints, v: &Vector4<f64>) -> Result<Next, PolicyError> {
        if self.j.is_none()
            && let Some(q) = self.explore_next()
        {
            return Ok(Next::Move(q));
        }
        let u = self
            .u_target
            .ok_or(PolicyError::other(BroydenError::NoTrial))?;
        let r = u - v;
        if r.norm() <= self.config.tolerance_px {
            return Ok(Next::Stop(format!(
                "within {} px of the target ({:.3} px)",
                self.config.tolerance_px,
                r.norm()
            )));
        }
        let j = self
            .j
            .ok_or(PolicyError::other(BroydenError::SingularJacobian))?;
        let (step, cut) =
            servo_step(&j, &r, self.config.gain, self.radius).map_err(PolicyError::other)?;
        self.trust_limited += u64::from(cut);
        self.predicted = Some((r.norm(), (r - j * step).norm(), cut));
        Ok(Next::Move(theta + step))
    }
}

impl Policy for Broyden {
    fn name(&self) -> &str {
        "broyden"
    }

    /// It does not learn: each completed trial is one step of the clock.
    fn learns(&self) -> bool {
        false
    }

    /// It moves from where the lamp is seen at the rest pose.
    fn wants_first_look(&self) -> bool {
        true
    }

    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        look: Option<&FirstLook>,
        _: &Truth,
    ) -> Result<Joints, PolicyError> {
        if let Some(j) = self.frozen_j {
            // The frozen copy: each target from the frozen estimate.
            self.j = j;
            if j.is_none() {
                self.exploration = Exploration::default();
            }
        }
        self.u_target = Some(*u_target);
        self.exploration.pending = None;
        self.last = None;
        self.predicted = None;
        self.radius = self.config.trust_region();
        let (joints, v) = match look {
            Some(FirstLook { joints, v: Some(v) }) => (*joints, *v),
            _ => return Err(PolicyError::other(BroydenError::NotSeenAtStart)),
        };
        if self.j.is_none() {
            self.exploration.base = Some((joints, v));
        }
        self.last = Some((joints, v));
        match self.next_from(&joints, &v)? {
            Next::Move(q) => Ok(q),
            // Already within the tolerance at the start: the coarse move stays where it is.
            Next::Stop(_) => Ok(joints),
        }
    }

    fn fine(
        &mut self,
        _: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &Truth,
    ) -> Result<Next, PolicyError> {
        if self.u_target.is_none() {
            return Err(PolicyError::FineWithoutCoarse);
        }
        self.absorb(theta_prev, v_prev);
        self.next_from(theta_prev, v_prev)
    }

    fn last_look(&mut self, theta: &Joints, v: &Vector4<f64>) {
        if self.u_target.is_some() {
            self.absorb(theta, v);
        }
    }

    fn learn(&mut self, _: &TrialData) -> Result<Option<Learned>, PolicyError> {
        self.u_target = None;
        Ok(None)
    }

    fn abandon(&mut self) {
        self.predicted = None;
        self.u_target = None;
        self.exploration.pending = None;
        self.last = None;
    }

    fn frozen(&self) -> Option<Box<dyn Policy + '_>> {
        let mut copy = self.clone();
        copy.frozen_j = Some(self.j);
        copy.u_target = None;
        copy.last = None;
        Some(Box::new(copy))
    }

    fn save_state(&self) -> Result<Option<serde_json::Value>, PolicyError> {
        let saved = Saved {
            jacobian: self
                .j
                .map(|j| [0, 1, 2, 3].map(|r| [j[(r, 0)], j[(r, 1)], j[(r, 2)]])),
            exploration_columns: self.exploration.columns.clone(),
            exploration_moves: self.exploration_moves,
            updates: self.updates,
            trust_limited: self.trust_limited,
        };
        serde_json::to_value(saved)
            .map(Some)
            .map_err(|e| PolicyError::BadState(e.to_string()))
    }

    fn restore_state(&mut self, state: &serde_json::Value) -> Result<(), PolicyError> {
        let saved: Saved = serde_json::from_value(state.clone())
            .map_err(|e| PolicyError::BadState(format!("broyden: {e}")))?;
        if saved.exploration_columns.len() > 3 {
            return Err(PolicyError::BadState(format!(
                "broyden: {} exploration columns, at most 3",
                saved.exploration_columns.len()
            )));
        }
        self.j = saved
            .jacobian
            .map(|rows| Matrix4x3::from_fn(|r, k| rows[r][k]));
        self.exploration = Exploration {
            columns: saved.exploration_columns,
            ..Exploration::default()
        };
        self.exploration_moves = saved.exploration_moves;
        self.updates = saved.updates;
        self.trust_limited = saved.trust_limited;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// After every update `J_new dθ = (1 - β) J dθ + β dv` to 1e-12 (relative to the size of
    /// the terms), for random `J`, `dθ`, `dv` and several `β`; exactly the secant condition at
    /// `β = 1`.
    #[test]
    fn the_update_meets_the_secant_condition() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut r = |s: f64| s * (2.0 * rng.random::<f64>() - 1.0);
        for beta in [1.0, 0.7, 0.25, 0.01] {
            for _ in 0..1000 {
                let j = Matrix4x3::from_fn(|_, _| r(2000.0));
                let dtheta = Joints::new(r(0.2), r(0.2), r(0.2));
                let dv = Vector4::new(r(100.0), r(100.0), r(100.0), r(100.0));
                let mut new = j;
                assert!(broyden_update(&mut new, &dtheta, &dv, beta));
                let want = (1.0 - beta) * (j * dtheta) + beta * dv;
                let scale = (j * dtheta).norm().max(dv.norm()).max(1.0);
                let err = (new * dtheta - want).norm() / scale;
                assert!(err <= 1e-12, "beta {beta}: relative error {err:e}");
            }
        }
        let mut j = Matrix4x3::identity();
        assert!(!broyden_update(
            &mut j,
            &Joints::zeros(),
            &Vector4::repeat(1.0),
            1.0
        ));
        assert_eq!(j, Matrix4x3::identity());
    }

    #[test]
    fn the_trust_region_scales_the_step_down() {
        let j = Matrix4x3::from_fn(|r, k| if r == k { 100.0 } else { 0.0 });
        let (step, cut) = servo_step(&j, &Vector4::new(100.0, 0.0, 0.0, 0.0), 1.0, 0.1).unwrap();
        assert!(cut);
        assert!((step[0] - 0.1).abs() < 1e-15 && step[1] == 0.0 && step[2] == 0.0);
        let (step, cut) = servo_step(&j, &Vector4::new(5.0, 0.0, 0.0, 0.0), 1.0, 0.1).unwrap();
        assert!(!cut);
        assert!((step[0] - 0.05).abs() < 1e-15);
        assert_eq!(
            servo_step(&Matrix4x3::zeros(), &Vector4::repeat(1.0), 1.0, 0.1),
            Err(BroydenError::SingularJacobian)
        );
        // A rank-2 estimate (column 3 = column 1 + column 2) still gives a finite step.
        let mut rank2 = Matrix4x3::from_fn(|r, k| ((r + 1) * (k + 2)) as f64 + (r * k) as f64);
        let c = rank2.column(0) + rank2.column(1);
        rank2.set_column(2, &c);
        let (step, _) = servo_step(&rank2, &Vector4::new(1.0, 2.0, 3.0, 4.0), 1.0, 10.0).unwrap();
        assert!(step.iter().all(|x| x.is_finite()), "{step}");
    }

    #[test]
    fn the_state_goes_round() {
        let mut b = Broyden::with_jacobian(
            BroydenConfig::default(),
            Matrix4x3::from_fn(|r, k| (r * 3 + k) as f64 + 0.1),
        );
        b.exploration_moves = 3;
        b.updates = 17;
        let state = b.save_state().unwrap().unwrap();
        let mut c = Broyden::new(BroydenConfig::default());
        c.restore_state(&state).unwrap();
        assert_eq!(c.jacobian(), b.jacobian());
        assert_eq!((c.exploration_moves(), c.updates()), (3, 17));
        let bad = serde_json::json!({"jacobian": null, "exploration_columns": [], "oops": 1});
        assert!(matches!(
            c.restore_state(&bad),
            Err(PolicyError::BadState(_))
        ));
    }
}
