//! Helpers shared by the tests of the learners: float comparison, hand-made units, training
//! on the synthetic world and the bits of a network's state.

use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use nalgebra::{Matrix3x4, Vector3, Vector4};
use rand_chacha::ChaCha8Rng;

/// e^-1, the weight g(1) = exp(-1/λ) for λ = 1.
pub(super) fn e1() -> f64 {
    (-1.0f64).exp()
}

pub(super) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

pub(super) fn assert_vec(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            close(*g, *w),
            "element {i}: got {g}, want {w} (all: {got:?} vs {want:?})"
        );
    }
}

/// A unit whose Jacobian has only row `row` non-zero.
pub(super) fn unit(w: [f64; 4], theta: [f64; 3], row: usize, a_row: [f64; 4]) -> Unit {
    let mut a = Matrix3x4::zeros();
    for c in 0..4 {
        a[(row, c)] = a_row[c];
    }
    Unit {
        w: Vector4::from(w),
        theta: Vector3::from(theta),
        a,
    }
}

pub(super) fn row(a: &Matrix3x4<f64>, r: usize) -> [f64; 4] {
    [a[(r, 0)], a[(r, 1)], a[(r, 2)], a[(r, 3)]]
}

/// Runs `steps` training trials of the toy world.
pub(super) fn train(
    learner: &mut dyn Learner,
    world: &ToyWorld,
    rng: &mut ChaCha8Rng,
    steps: usize,
) {
    let mut recall = Recall::new();
    for _ in 0..steps {
        let target = world.random_angles(rng);
        world.trial(learner, &mut recall, &target, true).unwrap();
    }
}

pub(super) fn state_bits(l: &dyn Learner) -> Vec<u64> {
    (0..l.unit_count())
        .flat_map(|i| {
            let u = l.unit(i).unwrap();
            let mut v: Vec<u64> = u.w.iter().map(|x| x.to_bits()).collect();
            v.extend(u.theta.iter().map(|x| x.to_bits()));
            v.extend(u.a.iter().map(|x| x.to_bits()));
            v
        })
        .collect()
}
