//! The differential test (issue 14, "honest tests"): a reference implementation of the paper's
//! eqs. (2)-(21), written from the paper alone in `model.rs` (dense loops over every unit, no
//! truncation, nothing shared with `src/learn`), run side by side with the library's learners
//! built with `cutoff = 0`, and (issue 26) with the default `cutoff` and Fig. 9's
//! `scale_lambda_with_n`. Both get the same calls with the same data; the coarse output (16)
//! and every fine output (18) are compared as they are made, and after every learning step
//! every unit's `w`, `θ` and `A` (read through `save_state()`), the winner and whether (9) was
//! skipped. Every value must agree to `|a - b| <= 1e-9 · max(floor, |a|, |b|)`, with floor 1
//! for `w` (pixels) and `θ` (rad) and 1e-3 rad/pixel for `A` (see `compare.rs`).
//!
//! The parameters are chosen so that a mix-up shows: `ε != ε'`, `λ != λ' != λ_mix`,
//! `σ != σ' != σ_mix` at every step, `λ'`/`σ'` on an `until` schedule, `t_max` below the number
//! of trials (final values held), a non-cubic SOM lattice, `min_dv_px` such that (9) is both
//! applied and skipped. Cases: neural gas and SOM, each collective, tight cooperation
//! (20)-(21) and independent (`λ' = 0` / `σ' = 0`), 2000 trials each on the synthetic world;
//! the neural gas (collective, 3 fine moves) and the SOM (tight cooperation) on the kinematic
//! PUMA through the experiment loop, with a +100 mm elongation halfway.
//!
//! With the default `cutoff` (1e-6) the library skips the units of weight below it, so the
//! values may differ by the updates it skipped: the comparison then allows, on top of the
//! rounding tolerance, the truncation bound that the reference derives from its dense values
//! (model.rs, "The truncation bound"), and compares step by step from the library's state.
//! Cases: neural gas and SOM, collective and tight, on the synthetic world; Fig. 9's scaling
//! (N = 500, both readings of `scale_lambda_final`, untruncated and truncated); the neural gas
//! (N = 500, scaled) and the SOM (tight) on the kinematic PUMA. Measured: the largest relative
//! deviations are 2e-7 to 3e-6 (`A`: 6e-6 to 2e-5); every value within its allowance. A library
//! that truncates a thousand times more than its cutoff says (`1/cutoff` read as
//! `1/(1000 cutoff)` in `rank_count` or `lattice_limit`, src/learn/weights.rs) fails the
//! truncated cases of its learner at the first coarse output (relative deviation 4e-5 to 2e-4,
//! bound 1e-8 to 9e-7); input updates cut at three quarters of their ranks fail every neural-gas
//! case after one step.
//!
//! # What it catches
//!
//! Each alteration below was made alone in `src/learn` (line numbers at commit e109a05), the
//! tests of this module run (`cargo test --release --test tests regression::reference`) and the
//! alteration reverted; the unaltered library passes. "All 8" are the eight side-by-side tests
//! (six synthetic, two PUMA); "tight 3" the three tight-cooperation ones. The message is the
//! first failure of the synthetic collective case (the neural gas; the SOM for (15)), or of the
//! synthetic tight-cooperation neural gas for (20)-(21).
//!
//! | eq. | where | alteration | fails | first failure |
//! |---|---|---|---|---|
//! | (3) | `unit.rs:129` | `*w += (u - *w) * c` → `-=` | all 8 | `w` after 1 step, rel. dev. 1.7e-1 |
//! | (4) | `unit.rs:110` | `*theta += dtheta * c` → `-=` | all 8 | `theta` after 1 step, 4.2e-3 |
//! | (5) | `unit.rs:104` | `*a += err * dvᵀ` → `-=` | all 8 | `A` after 1 step, 3.3e-2 |
//! | (9) | `unit.rs:103` | `- A Δv` dropped from `err` | all 8 | `theta` after 1 step, 1.3e-5 |
//! | (9) skip | `unit.rs:209` | `‖Δv‖ >= min_dv_px` → `>= 0.5 min_dv_px` | all 8 | "whether (9) applied at step 696" |
//! | (10) | `unit.rs:109` | `θ0 - θ - A(v0 - w)` → `+ A(v0 - w)` | all 8 | `theta` after 1 step, 6.2e-3 |
//! | (10) | `unit.rs:105` | old `A` instead of the updated one (`a_x += ...` dropped) | all 8 | `theta` after 1 step, 3.1e-5 |
//! | (16) | `unit.rs:245` | `A (u - w)` dropped from the sum | all 8 | coarse output (16) at step 0, 1.1e-3 |
//! | (17) | `unit.rs:252` | `1 / s` → `1 / (s + 1)` | all 8 | coarse output (16) at step 0, 8.3e-3 |
//! | (18) | `learner.rs:174` | `θ + Ā (u - v)` → `θ - Ā (u - v)` | all 8 | fine output (18) at step 0, 2.0e-1 |
//! | (20) | `unit.rs:142` | `A* = A_μ0 + ΔA` → `ΔA` (term dropped) | tight 3 | `A` after 1 step, 5.7e-5 |
//! | (20) | `unit.rs:152` | `θ* = θ_μ0 + Δθ` → `θ_μ0 - Δθ` | tight 3 | `theta` after 1 step, 4.4e-5 |
//! | (21) | `unit.rs:119` | `A += c (A* - A)` → `-=` | tight 3 | `A` after 1 step, 2.4e-4 |
//! | (21) | `unit.rs:122` | `θ += c (θ* - θ)` → `θ += c θ*` | tight 3 | `theta` after 1 step, 4.5e-6 |
//! | (6) | `weights.rs:59` | `q = exp(-1/λ)` → `exp(-2/λ)` | 4 neural gas | coarse output (16) at step 0, 3.6e-3 |
//! | (15) | `weights.rs:117` | `exp(-1/(2σ²))` → `exp(-1/σ²)` | 4 SOM | coarse output (16) at step 0, 7.9e-2 |
//! | (2) ties | `rank.rs:56` | ties re-sorted to the higher index | the ties test | coarse output (16) at step 0, 2.8e-1 |
//! | (11) ties | `som.rs:174` | `d2 < best` → `d2 <= best` (ties to the higher index) | the ties test | coarse output (16) at step 0, 8.3e-2 |
//! | sched. | `schedule.rs:59` | `until` ignored | 6 (not the two independent) | `theta` after 2 steps, 2.8e-5 |
//! | sched. | `schedule.rs:60` | final value not held from `T` on | all 8 | `theta` after 1002 steps, 2.1e-6 |
//!
//! The same mistakes in the wiring of the parameters (two schedules swapped, collective and
//! tight swapped, another `t_max`) are caught within one step: `reference_sees_swapped_parameters`
//! checks that permanently.
//!
//! Measured (unaltered library): the largest relative deviation of any value in any case is
//! 5.3e-15 (`A`, synthetic neural gas, tight cooperation); all ten tests take about 5 s in
//! release.

mod compare;
mod kinematic;
mod model;
mod synthetic;

use compare::Verdict;
use model::{Kind, Sched, Scheme};
use synthetic::IMAGES;

#[test]
fn reference_neural_gas_collective_synthetic() {
    let p = synthetic::neural_gas(Scheme::Collective, Sched::until(25.0, 1.2, 1000), IMAGES);
    synthetic::agrees("neural gas, collective", p, 11);
}

#[test]
fn reference_neural_gas_tight_cooperation_synthetic() {
    let p = synthetic::neural_gas(Scheme::Tight, Sched::until(25.0, 1.2, 1000), IMAGES);
    synthetic::agrees("neural gas, tight cooperation", p, 12);
}

#[test]
fn reference_neural_gas_independent_synthetic() {
    let p = synthetic::neural_gas(Scheme::Collective, Sched::constant(0.0), IMAGES);
    synthetic::agrees("neural gas, independent (lambda' = 0)", p, 13);
}

#[test]
fn reference_som_collective_synthetic() {
    let p = synthetic::som(Scheme::Collective, Sched::until(2.0, 0.5, 1000), IMAGES);
    synthetic::agrees("SOM, collective", p, 21);
}

#[test]
fn reference_som_tight_cooperation_synthetic() {
    let p = synthetic::som(Scheme::Tight, Sched::until(2.0, 0.5, 1000), IMAGES);
    synthetic::agrees("SOM, tight cooperation", p, 22);
}

#[test]
fn reference_som_independent_synthetic() {
    let p = synthetic::som(Scheme::Collective, Sched::constant(0.0), IMAGES);
    synthetic::agrees("SOM, independent (sigma' = 0)", p, 23);
}

#[test]
fn reference_neural_gas_collective_kinematic_puma() {
    let p = kinematic::puma(Kind::NeuralGas { units: 300 }, Scheme::Collective);
    kinematic::agrees("PUMA, neural gas, collective", p, 31, 2000, 3);
}

#[test]
fn reference_som_tight_cooperation_kinematic_puma() {
    let p = kinematic::puma(Kind::Som { lattice: [8, 6, 5] }, Scheme::Tight);
    kinematic::agrees("PUMA, SOM, tight cooperation", p, 32, 2000, 1);
}

/// The library's default `cutoff`, read from its default configuration: the truncated cases
/// below compare what the figures' runs use.
fn default_cutoff() -> f64 {
    visuomotor::learn::NeuralGasConfig::default().cutoff
}

/// The default truncation on the synthetic world: the dense reference and the library with
/// `cutoff` 1e-6 agree within the truncation bound (model.rs, "The truncation bound") for both
/// learners and both output schemes.
#[test]
fn reference_with_the_default_cutoff_synthetic() {
    assert_eq!(
        visuomotor::learn::ExtendedSomConfig::default().cutoff,
        default_cutoff()
    );
    let cases = [
        (
            "neural gas, collective, default cutoff",
            synthetic::neural_gas(Scheme::Collective, Sched::until(25.0, 1.2, 1000), IMAGES),
        ),
        (
            "neural gas, tight cooperation, default cutoff",
            synthetic::neural_gas(Scheme::Tight, Sched::until(25.0, 1.2, 1000), IMAGES),
        ),
        (
            "SOM, collective, default cutoff",
            synthetic::som(Scheme::Collective, Sched::until(2.0, 0.5, 1000), IMAGES),
        ),
        (
            "SOM, tight cooperation, default cutoff",
            synthetic::som(Scheme::Tight, Sched::until(2.0, 0.5, 1000), IMAGES),
        ),
    ];
    for (seed, (name, mut p)) in (51..).zip(cases) {
        p.cutoff = default_cutoff();
        synthetic::agrees(name, p, seed);
    }
}

/// Fig. 9's scaling of `λ`, `λ'` with the number of units (`scale_lambda_with_n`, both readings
/// of `scale_lambda_final`), at N = 500 (so the factor is 5/3), untruncated and with the default
/// cutoff. The SOM has no such key (its widths are lattice distances).
#[test]
fn reference_with_lambda_scaled_with_n_synthetic() {
    for (seed, scale_final) in (61..).zip([true, false]) {
        for cutoff in [0.0, default_cutoff()] {
            let mut p =
                synthetic::neural_gas(Scheme::Collective, Sched::until(25.0, 1.2, 1000), IMAGES);
            p.kind = Kind::NeuralGas { units: 500 };
            p.scale_lambda_with_n = true;
            p.scale_final = scale_final;
            p.cutoff = cutoff;
            let name = format!(
                "neural gas N = 500, scale_lambda_with_n, scale_lambda_final = {scale_final}, \
                 cutoff {cutoff:e}"
            );
            synthetic::agrees(&name, p, seed);
        }
    }
}

/// The figures' configuration on the kinematic PUMA through the experiment loop: the default
/// cutoff, and for the neural gas Fig. 9's scaling at N = 500.
#[test]
fn reference_with_the_default_cutoff_kinematic_puma() {
    let mut ng = kinematic::puma(Kind::NeuralGas { units: 500 }, Scheme::Collective);
    ng.cutoff = default_cutoff();
    ng.scale_lambda_with_n = true;
    kinematic::agrees(
        "PUMA, neural gas N = 500, scaled, default cutoff",
        ng,
        71,
        2000,
        3,
    );
    let mut som = kinematic::puma(Kind::Som { lattice: [8, 6, 5] }, Scheme::Tight);
    som.cutoff = default_cutoff();
    kinematic::agrees(
        "PUMA, SOM, tight cooperation, default cutoff",
        som,
        72,
        2000,
        1,
    );
}

/// The comparison sees the wiring: the library given the reference's parameters with two of
/// them swapped disagrees within a few hundred trials, for every swap the issue names.
#[test]
fn reference_sees_swapped_parameters() {
    type Swap = fn(&mut model::Params);
    let swaps: [(&str, Swap); 6] = [
        ("eps <-> eps'", |p| {
            std::mem::swap(&mut p.eps, &mut p.eps_prime)
        }),
        ("width <-> width'", |p| {
            std::mem::swap(&mut p.width, &mut p.width_prime)
        }),
        ("width' <-> width_mix", |p| {
            std::mem::swap(&mut p.width_prime, &mut p.width_mix)
        }),
        ("width <-> width_mix", |p| {
            std::mem::swap(&mut p.width, &mut p.width_mix)
        }),
        ("collective <-> tight", |p| {
            p.scheme = match p.scheme {
                Scheme::Collective => Scheme::Tight,
                Scheme::Tight => Scheme::Collective,
            }
        }),
        ("t_max", |p| p.t_max += 1),
    ];
    let cases = [
        synthetic::neural_gas(Scheme::Collective, Sched::until(25.0, 1.2, 1000), IMAGES),
        synthetic::som(Scheme::Collective, Sched::until(2.0, 0.5, 1000), IMAGES),
    ];
    for base in cases {
        for (what, swap) in swaps {
            let mut wired = base.clone();
            swap(&mut wired);
            let verdict = compare::verdict(|| {
                let config = compare::library_config(&wired);
                let mut pair = compare::Pair::new(what, base.clone(), &config, 5);
                synthetic::drive(&mut pair, 300);
            });
            match verdict {
                Verdict::Disagrees(_) => {}
                Verdict::Agrees => panic!(
                    "{:?}: the library with {what} swapped agrees with the reference",
                    base.kind
                ),
                Verdict::Panicked(msg) => panic!(
                    "{:?}: the library with {what} swapped did not disagree, it panicked: {msg}",
                    base.kind
                ),
            }
        }
    }
}

/// The swapped-parameter test counts only the comparison's disagreements: a learner that
/// cannot be built (an `ε` of NaN, refused by the library's validation, so `Pair::new`'s
/// `unwrap` panics) is another panic, and a pair that agrees is neither.
#[test]
fn an_unrelated_panic_is_not_a_disagreement() {
    let base = synthetic::neural_gas(Scheme::Collective, Sched::until(25.0, 1.2, 1000), IMAGES);
    let mut broken = base.clone();
    broken.eps = Sched::constant(f64::NAN);
    let v = compare::verdict(|| {
        let config = compare::library_config(&broken);
        let mut pair = compare::Pair::new("eps NaN", broken.clone(), &config, 5);
        synthetic::drive(&mut pair, 10);
    });
    assert!(
        matches!(&v, Verdict::Panicked(m) if m.contains("unwrap")),
        "a learner refused by its validation: {v:?}"
    );
    let v = compare::verdict(|| {
        let config = compare::library_config(&base);
        let mut pair = compare::Pair::new("agrees", base.clone(), &config, 5);
        synthetic::drive(&mut pair, 10);
    });
    assert!(matches!(v, Verdict::Agrees), "{v:?}");
    let mut swapped = base.clone();
    std::mem::swap(&mut swapped.eps, &mut swapped.eps_prime);
    let v = compare::verdict(|| {
        let config = compare::library_config(&swapped);
        let mut pair = compare::Pair::new("swapped", base.clone(), &config, 5);
        synthetic::drive(&mut pair, 10);
    });
    assert!(
        matches!(&v, Verdict::Disagrees(m) if m.contains("swapped: the library disagrees")),
        "{v:?}"
    );
}

/// Ties in the ranking (2) and the winner (11) go to the lower index: all reference vectors
/// start at one point, so that at the first step every distance ties exactly.
///
/// The SOM is compared for that first step only: after it, the units at one lattice distance
/// from the winner hold equal `w` in exact arithmetic, but the library forms `h_rs` as a product
/// of per-axis factors whose order depends on the direction, so such `w` may differ in the last
/// bit, and the next winner among them is decided by that rounding (measured: the reference and
/// the library then pick different winners at step 1). The neural gas has no such ties after
/// the first step (every rank has its own `g(k)`) and runs 50 trials.
#[test]
fn reference_ties_go_to_the_lower_index() {
    let point = ([200.0, 240.0, 300.0, 240.0], [200.0, 240.0, 300.0, 240.0]);
    let ng = synthetic::neural_gas(Scheme::Collective, Sched::until(25.0, 1.2, 1000), point);
    assert_eq!(synthetic::run("neural gas, ties", ng, 41, 50).learned, 50);
    for scheme in [Scheme::Collective, Scheme::Tight] {
        let som = synthetic::som(scheme, Sched::until(2.0, 0.5, 1000), point);
        assert_eq!(synthetic::run("SOM, ties", som, 41, 1).learned, 1);
    }
}
