//! Cost of one full training step of the learners: recall (ranking / winner and the averaged
//! coarse output (16)-(17)), one fine output (18), and the learning step over all units
//! (3)-(10) / (12)-(14).
//!
//! Each case is trained on the synthetic world (`learn::synthetic::ToyWorld`) up to the step
//! `t` of interest, then its schedules are frozen at their values `p(t)`, so that repeated steps
//! keep the neighbourhood sizes of that point of training. Trials are precomputed from the
//! trained state (the world's simulation is not timed) and cycled.
//!
//! `cargo bench --bench learn`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Duration;
use visuomotor::learn::synthetic::ToyWorld;
use visuomotor::learn::{
    self, ExtendedSomConfig, Learner, LearnerConfig, NearestTableConfig, NeuralGasConfig, Recall,
    Schedule, TrialData,
};

/// A learner trained to step `t`, with its schedules frozen at `p(t)`, and trials to feed it.
struct Case {
    learner: Box<dyn Learner>,
    trials: Vec<(Vector4<f64>, TrialData)>,
}

fn freeze(config: &LearnerConfig, t: u64) -> LearnerConfig {
    match config {
        LearnerConfig::NeuralGas(c) => {
            let p = c.params_at(t);
            LearnerConfig::NeuralGas(NeuralGasConfig {
                eps: Schedule::constant(p.eps),
                eps_prime: Schedule::constant(p.eps_prime),
                lambda: Schedule::constant(p.width),
                lambda_prime: Schedule::constant(p.width_prime),
                lambda_mix: Schedule::constant(p.width_mix),
                scale_lambda_with_n: false,
                ..c.clone()
            })
        }
        LearnerConfig::ExtendedSom(c) => {
            let p = c.params_at(t);
            LearnerConfig::ExtendedSom(ExtendedSomConfig {
                eps: Schedule::constant(p.eps),
                eps_prime: Schedule::constant(p.eps_prime),
                sigma: Schedule::constant(p.width),
                sigma_prime: Schedule::constant(p.width_prime),
                sigma_mix: Schedule::constant(p.width_mix),
                ..c.clone()
            })
        }
        LearnerConfig::NearestTable(c) => LearnerConfig::NearestTable(NearestTableConfig {
            eps_prime: Schedule::constant(c.params_at(t).eps_prime),
            ..c.clone()
        }),
    }
}

fn prepare(config: LearnerConfig, t: u64) -> Case {
    let world = ToyWorld::default();
    let mut learner = learn::build(&config, 1).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut recall = Recall::new();
    for _ in 0..t {
        let target = world.random_angles(&mut rng);
        world
            .trial(learner.as_mut(), &mut recall, &target, true)
            .unwrap();
    }
    let mut state = learner.save_state();
    state.config = freeze(&config, t);
    let learner = learn::from_state(state).unwrap();
    let trials = (0..256)
        .map(|_| {
            let u = world.observe(&world.random_angles(&mut rng));
            learner.recall_into(&u, &mut recall).unwrap();
            let theta0 = learner.coarse(&recall);
            let v0 = world.observe(&theta0);
            let theta1 = learner.fine(&recall, &theta0, &v0).unwrap();
            let v1 = world.observe(&theta1);
            (
                u,
                TrialData {
                    theta0,
                    v0,
                    theta1,
                    v1,
                },
            )
        })
        .collect();
    Case { learner, trials }
}

fn bench_case(c: &mut Criterion, name: &str, mut case: Case) {
    let mut recall = Recall::new();
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let (u, trial) = &case.trials[i % case.trials.len()];
            i += 1;
            let l = case.learner.as_mut();
            l.recall_into(black_box(u), &mut recall).unwrap();
            let theta0 = l.coarse(&recall);
            black_box(theta0);
            black_box(l.fine(&recall, &trial.theta0, &trial.v0).unwrap());
            black_box(l.learn(&recall, black_box(trial)).unwrap())
        })
    });
}

fn paper_cases(c: &mut Criterion) {
    let world = ToyWorld::default();
    let ng = LearnerConfig::NeuralGas(NeuralGasConfig {
        init: world.init_ranges(),
        ..NeuralGasConfig::default()
    });
    let som = LearnerConfig::ExtendedSom(ExtendedSomConfig {
        init: world.init_ranges(),
        ..ExtendedSomConfig::default()
    });
    for t in [0, 2000] {
        bench_case(c, &format!("step/ng300/t{t}"), prepare(ng.clone(), t));
        bench_case(c, &format!("step/som7x7x7/t{t}"), prepare(som.clone(), t));
    }
}

/// Step time vs N at t = 2000: with λ and λ' scaled linearly with N (the Fig. 9 setting, so the
/// neighbourhoods grow with N), and with the paper's unscaled N = 300 values.
fn scaling_cases(c: &mut Criterion) {
    let world = ToyWorld::default();
    for scaled in [true, false] {
        for n in [100, 300, 1000, 3000, 10000] {
            let config = LearnerConfig::NeuralGas(NeuralGasConfig {
                units: n,
                scale_lambda_with_n: scaled,
                init: world.init_ranges(),
                ..NeuralGasConfig::default()
            });
            let name = if scaled { "scaled" } else { "unscaled" };
            bench_case(
                c,
                &format!("step_vs_n/{name}/t2000/{n}"),
                prepare(config, 2000),
            );
        }
    }
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30)
}

criterion_group! {
    name = benches;
    config = config();
    targets = paper_cases, scaling_cases
}
criterion_main!(benches);
