//! The reference learner: Walter & Schulten (1993), eqs. (2)-(21), written from the paper alone
//! in plain dense loops over every unit (no truncation, no running products, no partial sorts,
//! no nalgebra), with the library's documented conventions where the paper leaves a choice:
//!
//! - ranking (2): by squared distance, ties to the lower unit index; SOM winner (11) likewise;
//! - schedules: `p(t) = p_i (p_f / p_i)^(t / T)` for `t < T` (`T = until`, else `t_max`), `p_f`
//!   from `T` on; `t` is the number of learning steps already made, taken at recall time;
//! - `λ' = 0` / `σ' = 0` means the winner alone learns its output (independent learning);
//! - (9) is skipped (no `A` changes, in both output schemes) when `‖Δv_01‖ < min_dv_px`;
//! - eq. (10) with the **updated** `A`: per unit, `ΔA` (9) with the old `A`, `A += ε' g' ΔA`
//!   (5), then `Δθ = θ0_out - θ - A_new (v0 - w_old)` (10), `θ += ε' g' Δθ` (4); then (3);
//! - tight cooperation (20)-(21): the winner alone evaluates (9)-(10) in that order, giving
//!   `A* = A_μ0 + ΔA_μ0` and `θ* = θ_μ0 + Δθ_μ0` (with `Δθ_μ0` from the winner's updated `A`);
//!   every unit, the winner included, is pulled by `ε' g'(k)` toward them (for the winner this is
//!   its own collective step);
//! - Fig. 9's scaling (`scale_lambda_with_n`, neural gas only): `λ` and `λ'` multiplied by
//!   `N / 300`, the whole schedule (`scale_final`) or its initial value only;
//! - the initial units: one `ChaCha8Rng` seeded with the learner's seed, unit by unit in index
//!   order, `w` (4 draws), `θ` (3), `A` (12, row by row), each `lo + (hi - lo) r`, `r` uniform
//!   in `[0, 1)`.
//!
//! # The truncation bound
//!
//! The reference never truncates. When the library it is compared with skips the units whose
//! weight is below a `cutoff` (the library's default 1e-6), the two are compared step by step:
//! before each step the reference takes the library's units ([`Reference::resync`]), and the
//! reference carries, for every unit, a bound on how far the library's unit can be from its own
//! after the step, and for every output a bound on how far the library's output can be
//! ([`Bound`], [`RefRecall::bound`], [`Reference::fine`]); the comparison allows that bound on
//! top of its rounding tolerance. The bound is derived from the dense values of the step:
//!
//! - a unit whose weight is below the cutoff misses its update: its deviation is the update
//!   the reference made (`ε g ‖u - w‖₂` for `w`, `ε' g' |Δθ|` for `θ`, `ε' g' ‖ΔA_r‖₂` for `A`;
//!   [`Span`]: the library's weight is `g` or 0);
//! - within the step, a deviation is carried by the updates that read it: (5) with (9)
//!   multiplies each row of `δA` by `I - ε' g' Δv Δvᵀ / ‖Δv‖²`, which does not lengthen it
//!   (`ε' g' <= 1`); (4) with (10) reads the updated `A`, so
//!   `δθ' <= (1 - ε' g') δθ + ε' g' (δA' ‖v0 - w‖₂ + (‖A'_r‖₂ + δA') δw)` plus its own missed
//!   part; tight cooperation (20)-(21) pulls every unit toward the winner's `A*` (as far off as
//!   the winner's `A`) and `θ* = θ0_out - A'(v0 - w)` (it does not read the winner's `θ`);
//! - an output (16) or (18), `s⁻¹ Σ g_mix y_i`, deviates by at most
//!   `(Σ hi_i δy_i + Σ |a_i - g_i| |y_i - dense|) / Σ lo_i` (see `output_bound`), which for the
//!   skipped units is their weighted spread about the dense output.
//!
//! Norms: `δw` bounds `‖·‖₂`, `δθ` every component, `δA` every row's `‖·‖₂`, so each bounds every
//! component. Both sides learn from the same trial data (the library's moves).
//!
//! Why step by step and not over the whole run, as the untruncated cases are compared: the
//! skipped updates (about 1e-5 pixel) move a unit's distance to a later target, and two units
//! whose distances differ by less swap ranks; a swapped rank changes `g` by a factor
//! `exp(-1/λ)`, and the trajectories part. Measured: compared over the whole run with the
//! first-order bound (same ranking assumed), the neural gas with the default cutoff failed at
//! step 485 with a unit that was never skipped 5.2e-3 pixel off; with every possible rank of
//! every unit allowed for, the bound grew without limit (28.9 pixels by step 981). Step by step,
//! every value uses at most its allowance and a library that truncates more than its cutoff
//! says fails within one step (module docs of `mod.rs`).

// The loops run over the equations' subscripts on purpose (`A[r][c]`, `u[c]`, `θ[r]`).
#![allow(clippy::needless_range_loop)]

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One parameter's schedule: `initial`, `final`, and `until` (`None`: the learner's `t_max`).
#[derive(Debug, Clone, Copy)]
pub struct Sched {
    pub initial: f64,
    pub fin: f64,
    pub until: Option<u64>,
}

impl Sched {
    pub const fn new(initial: f64, fin: f64) -> Self {
        Sched {
            initial,
            fin,
            until: None,
        }
    }
    pub const fn until(initial: f64, fin: f64, until: u64) -> Self {
        Sched {
            initial,
            fin,
            until: Some(until),
        }
    }
    pub const fn constant(v: f64) -> Self {
        Sched::new(v, v)
    }

    /// `p(t)` of section IV-A-1, held at `p_f` from `T` on.
    pub fn at(&self, t: u64, t_max: u64) -> f64 {
        let end = self.until.unwrap_or(t_max);
        if t >= end || self.initial == self.fin {
            return self.fin;
        }
        // p_i (p_f/p_i)^(t/T), written as exp((t/T) ln(p_f/p_i)).
        let x = t as f64 / end as f64;
        self.initial * (x * (self.fin / self.initial).ln()).exp()
    }
}

/// Neural gas or extended SOM (lattice `[n_x, n_y, n_z]`, index `i + n_x (j + n_y l)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    NeuralGas { units: usize },
    Som { lattice: [usize; 3] },
}

/// Collective (section II-A) or tight cooperation (section V).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    Collective,
    Tight,
}

/// Everything the reference needs, in its own terms.
#[derive(Debug, Clone)]
pub struct Params {
    pub kind: Kind,
    pub scheme: Scheme,
    pub t_max: u64,
    pub eps: Sched,
    pub eps_prime: Sched,
    /// `λ` (neural gas) or `σ` (SOM).
    pub width: Sched,
    /// `λ'` or `σ'`.
    pub width_prime: Sched,
    /// `λ_mix` or `σ_mix`.
    pub width_mix: Sched,
    pub min_dv_px: f64,
    pub input_box: ([f64; 4], [f64; 4]),
    pub output_box: ([f64; 3], [f64; 3]),
    pub jacobian: f64,
    /// The library's truncation: weights below it are skipped there (0: none). The reference
    /// stays dense and carries the truncation bound (module docs).
    pub cutoff: f64,
    /// Fig. 9's `scale_lambda_with_n` (neural gas only): `λ`, `λ'` times `N / 300`.
    pub scale_lambda_with_n: bool,
    /// With it: the whole schedule scaled (true) or only its initial value (false).
    pub scale_final: bool,
}

impl Params {
    pub fn units(&self) -> usize {
        match self.kind {
            Kind::NeuralGas { units } => units,
            Kind::Som { lattice } => lattice.iter().product(),
        }
    }

    /// `λ` or `λ'` at step `t`, scaled by `N / 300` as Fig. 9 asks (the paper's N = 300).
    fn scaled(&self, s: &Sched, t: u64) -> f64 {
        if !self.scale_lambda_with_n {
            return s.at(t, self.t_max);
        }
        assert!(
            matches!(self.kind, Kind::NeuralGas { .. }),
            "scale_lambda_with_n is a neural-gas key"
        );
        let k = self.units() as f64 / 300.0;
        if self.scale_final {
            s.at(t, self.t_max) * k
        } else {
            Sched {
                initial: s.initial * k,
                ..*s
            }
            .at(t, self.t_max)
        }
    }
}

/// How far the library's unit (which skips weights below the cutoff) can be from the
/// reference's (module docs, "The truncation bound"): `w` in `‖·‖₂`, `θ` per component, `A` per
/// row in `‖·‖₂`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bound {
    pub w: f64,
    pub theta: f64,
    pub a: f64,
}

fn norm4(x: &[f64; 4]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn diff4(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

/// The largest row norm `max_r ‖A_r‖₂`.
fn row_norm(a: &[[f64; 4]; 3]) -> f64 {
    a.iter().map(norm4).fold(0.0, f64::max)
}

fn max_abs3(x: &[f64; 3]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// One local linear map (1): `θ(u) = θ + A (u - w)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefUnit {
    pub w: [f64; 4],
    pub theta: [f64; 3],
    pub a: [[f64; 4]; 3],
}

/// The reference's answer to one target: for every unit, its neighbourhood weights at the
/// recall's step (`g(k)`, `g'(k)`, `g_mix(k)` of its rank, or `h`, `h'`, `h_mix` of its
/// lattice distance), the winner, and the coarse output (16).
#[derive(Debug, Clone)]
pub struct RefRecall {
    pub t: u64,
    pub u: [f64; 4],
    pub winner: usize,
    pub g: Vec<f64>,
    pub g_prime: Vec<f64>,
    pub g_mix: Vec<f64>,
    pub theta0: [f64; 3],
    /// The weights the library can have used for each unit (`g`, `g'`, `g_mix`), as far as
    /// the truncation bound knows (module docs); each equals the reference's weight when the
    /// library does not truncate.
    pub spans: Vec<[Span; 3]>,
    /// How far the library's coarse output can be from `theta0` (every component).
    pub bound: f64,
}

/// The smallest and largest weight the library can have given a unit: its weight, or 0 if it
/// was skipped (below the cutoff).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
}

impl Span {
    /// Exactly `g`.
    fn exact(g: f64) -> Self {
        Span { lo: g, hi: g }
    }

    /// The weight `g` in a library that skips weights below `cutoff`: `g`, or 0 (within 1e-9
    /// of the cutoff either, since the library decides with its own rounding).
    fn truncated(g: f64, cutoff: f64) -> Self {
        Span {
            hi: if g >= cutoff * (1.0 - 1e-9) { g } else { 0.0 },
            lo: if g >= cutoff * (1.0 + 1e-9) { g } else { 0.0 },
        }
    }

    /// The largest `|g_library - g|`.
    fn dev(&self, g: f64) -> f64 {
        (self.hi - g).abs().max((self.lo - g).abs())
    }
}

/// What a reference learning step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefOutcome {
    pub winner: usize,
    /// False when `‖Δv_01‖ < min_dv_px` skipped (9).
    pub jacobian_applied: bool,
}

#[derive(Debug, Clone)]
pub struct Reference {
    pub params: Params,
    pub t: u64,
    pub units: Vec<RefUnit>,
    /// Per unit, the truncation bound (all zero with `cutoff = 0`).
    pub bound: Vec<Bound>,
}

/// `exp(-k/λ)`, eq. (6) / (17); `λ = 0`: 1 at `k = 0`, else 0.
fn rank_gauss(k: usize, lambda: f64) -> f64 {
    if lambda == 0.0 {
        if k == 0 { 1.0 } else { 0.0 }
    } else {
        (-(k as f64) / lambda).exp()
    }
}

/// `exp(-d²/(2σ²))`, eq. (15) and `h_mix` of section II-B; `σ = 0`: 1 at `d² = 0`, else 0.
fn lattice_gauss(d2: usize, sigma: f64) -> f64 {
    if sigma == 0.0 {
        if d2 == 0 { 1.0 } else { 0.0 }
    } else {
        (-(d2 as f64) / (2.0 * sigma * sigma)).exp()
    }
}

impl Reference {
    /// The initial units drawn as documented (module docs), at step 0.
    pub fn new(params: Params, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
        let (ilo, ihi) = params.input_box;
        let (olo, ohi) = params.output_box;
        let j = params.jacobian;
        let mut units = Vec::with_capacity(params.units());
        for _ in 0..params.units() {
            let mut u = RefUnit {
                w: [0.0; 4],
                theta: [0.0; 3],
                a: [[0.0; 4]; 3],
            };
            for i in 0..4 {
                u.w[i] = draw(ilo[i], ihi[i]);
            }
            for i in 0..3 {
                u.theta[i] = draw(olo[i], ohi[i]);
            }
            for r in 0..3 {
                for c in 0..4 {
                    u.a[r][c] = draw(-j, j);
                }
            }
            units.push(u);
        }
        Reference {
            bound: vec![Bound::default(); units.len()],
            params,
            t: 0,
            units,
        }
    }

    /// `(ε, ε', width, width', width_mix)` at step `t`.
    pub fn schedule(&self, t: u64) -> [f64; 5] {
        let p = &self.params;
        let tm = p.t_max;
        [
            p.eps.at(t, tm),
            p.eps_prime.at(t, tm),
            p.scaled(&p.width, t),
            p.scaled(&p.width_prime, t),
            p.width_mix.at(t, tm),
        ]
    }

    fn dist2(w: &[f64; 4], u: &[f64; 4]) -> f64 {
        let mut s = 0.0;
        for i in 0..4 {
            s += (w[i] - u[i]) * (w[i] - u[i]);
        }
        s
    }

    /// Ranking (2) or winner (11), the weights of every unit, and the coarse output (16)-(17).
    pub fn recall(&self, u: &[f64; 4]) -> RefRecall {
        let n = self.units.len();
        let [_, _, width, width_prime, width_mix] = self.schedule(self.t);
        let d2: Vec<f64> = self.units.iter().map(|x| Self::dist2(&x.w, u)).collect();
        let (mut g, mut g_prime, mut g_mix) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let winner;
        match self.params.kind {
            Kind::NeuralGas { .. } => {
                // (2): all units by increasing distance, ties to the lower index.
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&i, &j| d2[i].total_cmp(&d2[j]).then(i.cmp(&j)));
                winner = order[0];
                for (k, &i) in order.iter().enumerate() {
                    g[i] = rank_gauss(k, width);
                    g_prime[i] = rank_gauss(k, width_prime);
                    g_mix[i] = rank_gauss(k, width_mix);
                }
            }
            Kind::Som { lattice } => {
                // (11): the first unit of smallest distance.
                let mut s = 0;
                for i in 1..n {
                    if d2[i] < d2[s] {
                        s = i;
                    }
                }
                winner = s;
                let pos = |i: usize| {
                    [
                        i % lattice[0],
                        (i / lattice[0]) % lattice[1],
                        i / (lattice[0] * lattice[1]),
                    ]
                };
                let ps = pos(s);
                for i in 0..n {
                    let pr = pos(i);
                    let mut m = 0;
                    for a in 0..3 {
                        let d = pr[a].abs_diff(ps[a]);
                        m += d * d;
                    }
                    g[i] = lattice_gauss(m, width);
                    g_prime[i] = lattice_gauss(m, width_prime);
                    g_mix[i] = lattice_gauss(m, width_mix);
                }
            }
        }
        let spans = self.spans([&g, &g_prime, &g_mix]);
        // (16)-(17): θ0_out = s⁻¹ Σ g_mix (θ + A (u - w)), s = Σ g_mix.
        let mut s = 0.0;
        let mut sum = [0.0; 3];
        for (i, x) in self.units.iter().enumerate() {
            s += g_mix[i];
            for r in 0..3 {
                let mut y = x.theta[r];
                for c in 0..4 {
                    y += x.a[r][c] * (u[c] - x.w[c]);
                }
                sum[r] += g_mix[i] * y;
            }
        }
        let theta0 = [sum[0] / s, sum[1] / s, sum[2] / s];
        let bound = self.output_bound(&spans, &g_mix, &theta0, |i, x| {
            let mut y = x.theta;
            for r in 0..3 {
                for c in 0..4 {
                    y[r] += x.a[r][c] * (u[c] - x.w[c]);
                }
            }
            let b = &self.bound[i];
            let spread = norm4(&diff4(u, &x.w));
            (y, b.theta + b.a * spread + (row_norm(&x.a) + b.a) * b.w)
        });
        RefRecall {
            t: self.t,
            u: *u,
            winner,
            g,
            g_prime,
            g_mix,
            theta0,
            spans,
            bound,
        }
    }

    /// The weights the library can have used (see [`Span`]): without truncation exactly the
    /// reference's; with it, each kept or 0. The units are those of the library at the start
    /// of the step ([`Reference::resync`]), so the ranking is the library's.
    fn spans(&self, g: [&[f64]; 3]) -> Vec<[Span; 3]> {
        let cutoff = self.params.cutoff;
        (0..self.units.len())
            .map(|i| {
                [0, 1, 2].map(|k| {
                    if cutoff == 0.0 {
                        Span::exact(g[k][i])
                    } else {
                        Span::truncated(g[k][i], cutoff)
                    }
                })
            })
            .collect()
    }

    /// Takes the library's units after a step (`steps` made) and clears the bounds: with
    /// truncation, each step is compared from the same state (module docs).
    pub fn resync(&mut self, units: Vec<RefUnit>) {
        assert_eq!(units.len(), self.units.len());
        self.units = units;
        self.bound.fill(Bound::default());
    }

    /// The truncation bound of an output `s⁻¹ Σ g_mix y_i` whose dense value is `dense`:
    /// `term(i, unit)` gives unit `i`'s `y_i` and the bound `δy_i` of its deviation. With the
    /// library's weights `a_i` (within `spans`) and sum `A >= Σ lo_i`:
    /// `Σ a y_lib / A - dense = Σ a_i (y_lib - y)_i / A + Σ (a_i - g_i)(y_i - dense) / A`
    /// (the second because `Σ g_i (y_i - dense) = 0`), so the bound is
    /// `(Σ hi_i δy_i + Σ |a_i - g_i| |y_i - dense|) / Σ lo_i`. 0 with `cutoff = 0`.
    fn output_bound(
        &self,
        spans: &[[Span; 3]],
        g_mix: &[f64],
        dense: &[f64; 3],
        term: impl Fn(usize, &RefUnit) -> ([f64; 3], f64),
    ) -> f64 {
        if self.params.cutoff == 0.0 {
            return 0.0;
        }
        let (mut a_min, mut num) = (0.0, 0.0);
        for (i, x) in self.units.iter().enumerate() {
            let span = spans[i][2];
            let (y, dy) = term(i, x);
            a_min += span.lo;
            let off = [y[0] - dense[0], y[1] - dense[1], y[2] - dense[2]];
            num += span.hi * dy + span.dev(g_mix[i]) * max_abs3(&off);
        }
        num / a_min
    }

    /// The fine move (18): `θn = θ(n-1) + s⁻¹ Σ g_mix A (u_target - v_n)`, and the truncation
    /// bound of its output (every component).
    pub fn fine(&self, rc: &RefRecall, theta_prev: &[f64; 3], v: &[f64; 4]) -> ([f64; 3], f64) {
        assert_eq!(rc.t, self.t, "reference: fine move with a stale recall");
        let mut s = 0.0;
        let mut sum = [0.0; 3];
        for (i, x) in self.units.iter().enumerate() {
            s += rc.g_mix[i];
            for r in 0..3 {
                for c in 0..4 {
                    sum[r] += rc.g_mix[i] * x.a[r][c] * (rc.u[c] - v[c]);
                }
            }
        }
        let step = [sum[0] / s, sum[1] / s, sum[2] / s];
        let spread = norm4(&diff4(&rc.u, v));
        let bound = self.output_bound(&rc.spans, &rc.g_mix, &step, |i, x| {
            let mut y = [0.0; 3];
            for r in 0..3 {
                for c in 0..4 {
                    y[r] += x.a[r][c] * (rc.u[c] - v[c]);
                }
            }
            (y, self.bound[i].a * spread)
        });
        (
            [
                theta_prev[0] + step[0],
                theta_prev[1] + step[1],
                theta_prev[2] + step[2],
            ],
            bound,
        )
    }

    /// One learning step, (3)-(10) or (20)-(21) with (3), from `θ0, v0, θ1, v1` (8).
    pub fn learn(
        &mut self,
        rc: &RefRecall,
        th0: &[f64; 3],
        v0: &[f64; 4],
        th1: &[f64; 3],
        v1: &[f64; 4],
    ) -> RefOutcome {
        assert_eq!(rc.t, self.t, "reference: learning step with a stale recall");
        let [eps, eps_prime, ..] = self.schedule(self.t);
        // (8)
        let mut dv = [0.0; 4];
        let mut dv2 = 0.0;
        for c in 0..4 {
            dv[c] = v1[c] - v0[c];
            dv2 += dv[c] * dv[c];
        }
        let dth = [th1[0] - th0[0], th1[1] - th0[1], th1[2] - th0[2]];
        let applied = dv2.sqrt() >= self.params.min_dv_px;
        let cutoff = self.params.cutoff;
        let truncates = cutoff > 0.0;
        // (9): ΔA = ‖Δv‖⁻² (Δθ - A Δv) Δvᵀ for the matrix `a`.
        let delta_a = |a: &[[f64; 4]; 3]| {
            let mut d = [[0.0; 4]; 3];
            for r in 0..3 {
                let mut e = dth[r];
                for c in 0..4 {
                    e -= a[r][c] * dv[c];
                }
                for c in 0..4 {
                    d[r][c] = e * dv[c] / dv2;
                }
            }
            d
        };
        // (10): Δθ = θ0_out - θ - A (v0 - w).
        let delta_theta = |x: &RefUnit| {
            let mut d = [0.0; 3];
            for r in 0..3 {
                d[r] = th0[r] - x.theta[r];
                for c in 0..4 {
                    d[r] -= x.a[r][c] * (v0[c] - x.w[c]);
                }
            }
            d
        };
        match self.params.scheme {
            Scheme::Collective => {
                for (i, x) in self.units.iter_mut().enumerate() {
                    let rate = eps_prime * rc.g_prime[i];
                    let mut da = 0.0;
                    if applied {
                        let d = delta_a(&x.a);
                        da = row_norm(&d);
                        for r in 0..3 {
                            for c in 0..4 {
                                x.a[r][c] += rate * d[r][c]; // (5)
                            }
                        }
                    }
                    let d = delta_theta(x);
                    for r in 0..3 {
                        x.theta[r] += rate * d[r]; // (4)
                    }
                    // The truncation bound (module docs): the library's rate is within
                    // `ε'` times the span of `g'`; (5) keeps δA and adds the missed part of
                    // the update, (4) with (10) carries δθ, δA, δw and adds its missed part.
                    if truncates {
                        let span = rc.spans[i][1];
                        let missed = eps_prime * span.dev(rc.g_prime[i]);
                        let b = &mut self.bound[i];
                        b.a += missed * da;
                        let spread = norm4(&diff4(v0, &x.w));
                        b.theta = (1.0 - eps_prime * span.lo) * b.theta
                            + eps_prime * span.hi * (b.a * spread + (row_norm(&x.a) + b.a) * b.w)
                            + missed * max_abs3(&d);
                    }
                }
            }
            Scheme::Tight => {
                // (20): the goal from the winner alone (its g'(0) = 1).
                let mut win = self.units[rc.winner];
                let mut a_star = win.a;
                if applied {
                    let d = delta_a(&win.a);
                    for r in 0..3 {
                        for c in 0..4 {
                            a_star[r][c] = win.a[r][c] + d[r][c];
                            win.a[r][c] += eps_prime * d[r][c];
                        }
                    }
                }
                let d = delta_theta(&win);
                let theta_star = [
                    win.theta[0] + d[0],
                    win.theta[1] + d[1],
                    win.theta[2] + d[2],
                ];
                // The truncation bound of the goal: `A*` as far as the winner's `A`;
                // `θ* = θ0_out - A'(v0 - w)` reads the winner's updated `A` and its `w`.
                let bw = self.bound[rc.winner];
                let star_a = bw.a;
                let star_theta =
                    bw.a * norm4(&diff4(v0, &win.w)) + (row_norm(&win.a) + bw.a) * bw.w;
                // (21) with (4)-(5): every unit pulled toward (A*, θ*); the bound: the
                // library's rate within `ε'` times the span of `g'`.
                for (i, x) in self.units.iter_mut().enumerate() {
                    let rate = eps_prime * rc.g_prime[i];
                    let span = rc.spans[i][1];
                    let missed = eps_prime * span.dev(rc.g_prime[i]);
                    let b = &mut self.bound[i];
                    if applied {
                        let mut pull = [[0.0; 4]; 3];
                        for r in 0..3 {
                            for c in 0..4 {
                                pull[r][c] = a_star[r][c] - x.a[r][c];
                                x.a[r][c] += rate * pull[r][c];
                            }
                        }
                        if truncates {
                            b.a = (1.0 - eps_prime * span.lo) * b.a
                                + eps_prime * span.hi * star_a
                                + missed * row_norm(&pull);
                        }
                    }
                    let mut pull = [0.0; 3];
                    for r in 0..3 {
                        pull[r] = theta_star[r] - x.theta[r];
                        x.theta[r] += rate * pull[r];
                    }
                    if truncates {
                        b.theta = (1.0 - eps_prime * span.lo) * b.theta
                            + eps_prime * span.hi * star_theta
                            + missed * max_abs3(&pull);
                    }
                }
            }
        }
        // (3) / (12): w += ε g (u - w).
        for (i, x) in self.units.iter_mut().enumerate() {
            let rate = eps * rc.g[i];
            if truncates {
                let span = rc.spans[i][0];
                let b = &mut self.bound[i];
                b.w = (1.0 - eps * span.lo) * b.w
                    + eps * span.dev(rc.g[i]) * norm4(&diff4(&rc.u, &x.w));
            }
            for c in 0..4 {
                x.w[c] += rate * (rc.u[c] - x.w[c]);
            }
        }
        self.t += 1;
        RefOutcome {
            winner: rc.winner,
            jacobian_applied: applied,
        }
    }
}
