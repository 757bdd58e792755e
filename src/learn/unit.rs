//! Local-linear-map units (eq. 1) and the per-unit update kernels shared by both algorithms.

use super::init::InitRanges;
use super::{JacobianUpdate, LearnOutcome, StepParams, TrialData};
use nalgebra::{Matrix3x4, Vector3, Vector4};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// One neural unit: reference vector `w` (input space, pixels), output `θ` (rad) and the
/// 3 × 4 Jacobian `A` (rad/pixel) of its local linear map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Reference vector `w_μ`, the centre of the unit's cell `F_μ`.
    pub w: Vector4<f64>,
    /// Zero-order term `θ_μ`.
    pub theta: Vector3<f64>,
    /// First-order term `A_μ`, a modified Jacobian.
    pub a: Matrix3x4<f64>,
}

impl Unit {
    /// Eq. (1): `θ(u) = θ_μ + A_μ (u - w_μ)`.
    pub fn output(&self, u: &Vector4<f64>) -> Vector3<f64> {
        self.theta + self.a * (u - self.w)
    }

    /// One unit drawn uniformly from `init`: `w` (4 draws), `θ` (3), then `A` (12, row by row);
    /// the order of [`InitRanges`]. A learner of one's own draws its units with it too.
    pub fn random(init: &InitRanges, rng: &mut ChaCha8Rng) -> Self {
        let ((in_lo, in_hi), (out_lo, out_hi)) = (init.input_box(), init.output_box());
        let mut draw = |lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
        let w = Vector4::from_fn(|i, _| draw(in_lo[i], in_hi[i]));
        let theta = Vector3::from_fn(|i, _| draw(out_lo[i], out_hi[i]));
        let mut a = Matrix3x4::zeros();
        for r in 0..3 {
            for c in 0..4 {
                a[(r, c)] = draw(-init.jacobian, init.jacobian);
            }
        }
        Unit { w, theta, a }
    }
}

/// The units of a network, stored as separate arrays (the ranking reads only `w`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Units {
    pub w: Vec<Vector4<f64>>,
    pub theta: Vec<Vector3<f64>>,
    pub a: Vec<Matrix3x4<f64>>,
}

impl Units {
    /// `n` units drawn uniformly from `init` (order of draws: see [`InitRanges`]).
    pub fn random(n: usize, init: &InitRanges, rng: &mut ChaCha8Rng) -> Self {
        let mut units = Units {
            w: Vec::with_capacity(n),
            theta: Vec::with_capacity(n),
            a: Vec::with_capacity(n),
        };
        for _ in 0..n {
            let u = Unit::random(init, rng);
            units.w.push(u.w);
            units.theta.push(u.theta);
            units.a.push(u.a);
        }
        units
    }

    pub fn from_units(units: &[Unit]) -> Self {
        Units {
            w: units.iter().map(|u| u.w).collect(),
            theta: units.iter().map(|u| u.theta).collect(),
            a: units.iter().map(|u| u.a).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.w.len()
    }

    pub fn get(&self, i: usize) -> Unit {
        Unit {
            w: self.w[i],
            theta: self.theta[i],
            a: self.a[i],
        }
    }

    /// The arrays as slices, for the update loops (see [`UnitsMut`]).
    #[inline(always)]
    pub fn view(&mut self) -> UnitsMut<'_> {
        UnitsMut {
            w: &mut self.w,
            theta: &mut self.theta,
            a: &mut self.a,
        }
    }

    /// [`UnitsMut::learn_output`].
    #[inline(always)]
    pub fn learn_output(&mut self, i: usize, c: f64, step: &OutputStep) {
        self.view().learn_output(i, c, step)
    }

    /// [`UnitsMut::pull_output`].
    #[inline(always)]
    pub fn pull_output(&mut self, i: usize, c: f64, goal: &TightGoal) {
        self.view().pull_output(i, c, goal)
    }

    /// [`UnitsMut::learn_input`].
    #[inline(always)]
    pub fn learn_input(&mut self, i: usize, c: f64, u: &Vector4<f64>) {
        self.view().learn_input(i, c, u)
    }

    /// Eq. (20): the goal `A* = A_μ0 + ΔA_μ0`, `θ* = θ_μ0 + Δθ_μ0` computed by the winner alone,
    /// with (9) and (10) evaluated in the order of [`Units::learn_output`] (so `Δθ_μ0` uses the
    /// winner's updated `A_μ0 + ε' ΔA_μ0`, as in the collective step). Call it before the winner
    /// is updated; the winner itself then takes the collective step [`Units::learn_output`]
    /// (for it, (20) is an identity), the others [`Units::pull_output`]. When the Jacobian update
    /// is skipped (small `Δv`), no `A` is pulled.
    pub fn tight_goal(&self, winner: usize, eps_prime: f64, step: &OutputStep) -> TightGoal {
        let a0 = self.a[winner];
        let (a_star, a_new) = if step.update_a {
            let err = step.dtheta - a0 * step.dv;
            let a_star = a0 + (err * step.inv_dv2) * step.dv.transpose();
            let a_new = a0 + (err * (eps_prime * step.inv_dv2)) * step.dv.transpose();
            (Some(a_star), a_new)
        } else {
            (None, a0)
        };
        let theta0 = self.theta[winner];
        let delta_theta = step.theta0 - theta0 - a_new * (step.v0 - self.w[winner]);
        TightGoal {
            a_star,
            theta_star: theta0 + delta_theta,
        }
    }
}

/// The units' arrays borrowed as slices: the update loops keep the three pointers and lengths in
/// registers instead of reloading them from the `Vec`s after every store (the kernels are the
/// same code either way).
pub(crate) struct UnitsMut<'a> {
    w: &'a mut [Vector4<f64>],
    theta: &'a mut [Vector3<f64>],
    a: &'a mut [Matrix3x4<f64>],
}

impl UnitsMut<'_> {
    /// Eqs. (9), (5), (10), (4) for unit `i` with rate `c = ε' g'(k)` (or `ε' h'_rs`), in this
    /// order: `ΔA` with the old `A`, then `A += c ΔA`, then `Δθ` with the updated `A` and the
    /// old `w`, then `θ += c Δθ`. `w` is updated afterwards by [`UnitsMut::learn_input`].
    ///
    /// `A_new (v0 - w)` is evaluated as `A (v0 - w) + c ‖Δv‖⁻² e (Δvᵀ (v0 - w))` with
    /// `e = Δθ - A Δv`, the same value (to rounding) with one pass over `A` instead of two.
    #[inline(always)]
    pub fn learn_output(&mut self, i: usize, c: f64, step: &OutputStep) {
        let a = &mut self.a[i];
        let x = step.v0 - self.w[i];
        // A (v0 - w) with the old A
        let mut a_x = *a * x;
        if step.update_a {
            // (9): ΔA = ‖Δv‖⁻² (Δθ - A Δv) Δvᵀ ;  (5): A += ε' g' ΔA
            let err = (step.dtheta - *a * step.dv) * (c * step.inv_dv2);
            *a += err * step.dv.transpose();
            a_x += err * step.dv.dot(&x);
        }
        // (10): Δθ = θ0_out - θ - A (v0 - w), with the updated A ;  (4): θ += ε' g' Δθ
        let theta = &mut self.theta[i];
        let dtheta = step.theta0 - *theta - a_x;
        *theta += dtheta * c;
    }

    /// Eq. (21) with (4)-(5): pull unit `i` toward the common goal `(A*, θ*)` of (20) with rate
    /// `c = ε' g'(k)`.
    #[inline(always)]
    pub fn pull_output(&mut self, i: usize, c: f64, goal: &TightGoal) {
        if let Some(a_star) = &goal.a_star {
            let a = &mut self.a[i];
            *a += (a_star - *a) * c;
        }
        let theta = &mut self.theta[i];
        *theta += (goal.theta_star - *theta) * c;
    }

    /// Eq. (3) / (12): `w += ε g(k) (u - w)` with `c = ε g(k)` (or `ε h_rs`).
    #[inline(always)]
    pub fn learn_input(&mut self, i: usize, c: f64, u: &Vector4<f64>) {
        let w = &mut self.w[i];
        *w += (u - *w) * c;
    }
}

/// `(A*, θ*)` of eq. (20); `a_star` is `None` when the Jacobian update is skipped.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TightGoal {
    pub a_star: Option<Matrix3x4<f64>>,
    pub theta_star: Vector3<f64>,
}

/// The unit-independent quantities of one learning step, eqs. (8)-(10).
#[derive(Debug, Clone, Copy)]
pub(crate) struct OutputStep {
    pub theta0: Vector3<f64>,
    pub v0: Vector4<f64>,
    /// `Δθ_01 = θ1_out - θ0_out`, (8).
    pub dtheta: Vector3<f64>,
    /// `Δv_01 = v1 - v0`, (8).
    pub dv: Vector4<f64>,
    pub dv_norm: f64,
    /// `‖Δv_01‖⁻²`, meaningful only when `update_a`.
    pub inv_dv2: f64,
    /// False when `‖Δv_01‖ < min_dv_px`: then (9) is skipped.
    pub update_a: bool,
}

impl OutputStep {
    /// What a learning step with this output step did, for [`LearnOutcome`].
    pub fn outcome(
        &self,
        step: u64,
        params: StepParams,
        winner: usize,
        input_updates: usize,
        output_updates: usize,
    ) -> LearnOutcome {
        LearnOutcome {
            step,
            params,
            winner,
            dv_norm: self.dv_norm,
            jacobian: if self.update_a {
                JacobianUpdate::Applied
            } else {
                JacobianUpdate::SkippedSmallDv
            },
            input_updates,
            output_updates,
        }
    }

    pub fn new(trial: &TrialData, min_dv_px: f64) -> Self {
        let dv = trial.v1 - trial.v0;
        let dv2 = dv.norm_squared();
        let dv_norm = dv2.sqrt();
        let update_a = dv_norm >= min_dv_px;
        OutputStep {
            theta0: trial.theta0,
            v0: trial.v0,
            dtheta: trial.theta1 - trial.theta0,
            dv,
            dv_norm,
            inv_dv2: if update_a { 1.0 / dv2 } else { 0.0 },
            update_a,
        }
    }
}

/// Accumulates the averaged output of section II-B over weighted units.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mix {
    s: f64,
    theta: Vector3<f64>,
    a: Matrix3x4<f64>,
}

impl Mix {
    pub fn new() -> Self {
        Mix {
            s: 0.0,
            theta: Vector3::zeros(),
            a: Matrix3x4::zeros(),
        }
    }

    /// Adds `g · (θ_i + A_i (u - w_i))` to the sum of (16), `g · A_i` to that of (18) and `g`
    /// to `s` of (17).
    #[inline(always)]
    pub fn add(&mut self, units: &Units, i: usize, g: f64, u: &Vector4<f64>) {
        let a = &units.a[i];
        self.s += g;
        self.theta += (units.theta[i] + a * (u - units.w[i])) * g;
        self.a += a * g;
    }

    /// `(θ0_out, Ā, s)`: (16) `θ0_out = s⁻¹ Σ g (θ + A (u - w))`, the averaged Jacobian
    /// `Ā = s⁻¹ Σ g A` that (18) applies, and `s` of (17).
    pub fn finish(&self) -> (Vector3<f64>, Matrix3x4<f64>, f64) {
        let inv = 1.0 / self.s;
        (self.theta * inv, self.a * inv, self.s)
    }
}
