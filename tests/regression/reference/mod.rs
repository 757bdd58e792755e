//! The differential test (issue 14, "honest tests"): a reference implementation of the paper's
//! eqs. (2)-(21), written from the paper alone in `model.rs` (dense loops over every unit, no
//! truncation, nothing shared with `src/learn`), run side by side with the library's learners
//! built with `cutoff = 0`. Both get the same calls with the same data; the coarse output (16)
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
//! # What it catches
//!
//! Each alteration below was made alone in `src/learn`, the tests run and the alteration
//! reverted (MUTATIONS); the unaltered library passes.
//!
//! MUTATIONS

mod compare;
mod kinematic;
mod model;
mod synthetic;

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
            let caught = std::panic::catch_unwind(|| {
                let config = compare::library_config(&wired);
                let mut pair = compare::Pair::new(what, base.clone(), &config, 5);
                synthetic::drive(&mut pair, 300);
            });
            assert!(
                caught.is_err(),
                "{:?}: the library with {what} swapped agrees with the reference",
                base.kind
            );
        }
    }
}
