//! Hand-computed single steps of the extended SOM: the winner (11), the averaged output, the
//! step (12)-(15), tight cooperation (20)-(21), the 3-D lattice distance and the lattice edges.

use super::fixtures::*;
use crate::learn::*;
use nalgebra::{Vector3, Vector4};

/// SOM 3 × 1 × 1 with constant ε = ε' = 0.5, σ = 1, σ' = 2, σ_mix = 1, no truncation.
/// Units r = 0, 1, 2: w_r = (2r, 0, 0, 0), θ_r = (r², 0, 0), A_r = 0.
fn som_line(output_learning: OutputLearning) -> ExtendedSom {
    let config = ExtendedSomConfig {
        lattice: [3, 1, 1],
        eps: Schedule::constant(0.5),
        eps_prime: Schedule::constant(0.5),
        sigma: Schedule::constant(1.0),
        sigma_prime: Schedule::constant(2.0),
        sigma_mix: Schedule::constant(1.0),
        output_learning,
        cutoff: 0.0,
        ..ExtendedSomConfig::default()
    };
    let units = (0..3)
        .map(|r| {
            let r = r as f64;
            unit([2.0 * r, 0.0, 0.0, 0.0], [r * r, 0.0, 0.0], 0, [0.0; 4])
        })
        .collect();
    ExtendedSom::from_parts(config, 0, 0, units).unwrap()
}

/// θ0 = (1,0,0), v0 = (2,0,1,0), θ1 = (1,0.5,0), v1 = (2,0,3,0):
/// Δθ01 = (0, 0.5, 0), Δv01 = (0, 0, 2, 0), ‖Δv01‖² = 4.
fn som_trial() -> TrialData {
    TrialData {
        theta0: Vector3::new(1.0, 0.0, 0.0),
        v0: Vector4::new(2.0, 0.0, 1.0, 0.0),
        theta1: Vector3::new(1.0, 0.5, 0.0),
        v1: Vector4::new(2.0, 0.0, 3.0, 0.0),
    }
}

#[test]
fn learn_som_winner_and_averaged_output() {
    let som = som_line(OutputLearning::Collective);
    // u = (1.5,0,0,0): ‖w_r - u‖² = 2.25, 0.25, 6.25: winner s = 1 (11).
    let u = Vector4::new(1.5, 0.0, 0.0, 0.0);
    let r = som.recall(&u).unwrap();
    assert_eq!(r.winner(), 1);
    // h_mix = exp(-(|r - s|/σ_mix)²/2): 1 at s, h = e^-0.5 at r = 0, 2.
    // Outputs (1): θ_r + 0 = (r², 0, 0) -> θ0_out = (h·0 + 1·1 + h·4) / (1 + 2h)
    let h = (-0.5f64).exp();
    assert_vec(
        som.coarse(&r).as_slice(),
        &[(1.0 + 4.0 * h) / (1.0 + 2.0 * h), 0.0, 0.0],
    );
    assert!(close(r.mix_weight_sum(), 1.0 + 2.0 * h));
    // Ties go to the lower index: u = (1,0,0,0) is as close to w0 as to w1.
    assert_eq!(
        som.recall(&Vector4::new(1.0, 0.0, 0.0, 0.0))
            .unwrap()
            .winner(),
        0
    );
}

#[test]
fn learn_som_step_eqs_12_to_15() {
    let mut som = som_line(OutputLearning::Collective);
    let r = som.recall(&Vector4::new(1.5, 0.0, 0.0, 0.0)).unwrap();
    let out = som.learn(&r, &som_trial()).unwrap();
    assert_eq!(
        (out.winner, out.input_updates, out.output_updates),
        (1, 3, 3)
    );
    // (15): h_rs with σ = 1: h = e^-0.5 at |r - s| = 1;  h'_rs with σ' = 2: h' = e^-0.125.
    let h = (-0.5f64).exp();
    let c = 0.5 * (-0.125f64).exp(); // ε' h' at |r - s| = 1
    let u: Vec<Unit> = (0..3).map(|i| som.unit(i).unwrap()).collect();
    // (12): w0 = 0 + 0.5 h (1.5 - 0) = 0.75 h;  w1 = 2 + 0.5 (1.5 - 2) = 1.75;
    //       w2 = 4 + 0.5 h (1.5 - 4) = 4 - 1.25 h
    assert_vec(u[0].w.as_slice(), &[0.75 * h, 0.0, 0.0, 0.0]);
    assert_vec(u[1].w.as_slice(), &[1.75, 0.0, 0.0, 0.0]);
    assert_vec(u[2].w.as_slice(), &[4.0 - 1.25 * h, 0.0, 0.0, 0.0]);
    // (9): ΔA_r = (Δθ - 0)(Δv)ᵀ / 4: row 1 = (0, 0, 0.25, 0);  (14): A_r = c_r ΔA_r
    assert_vec(&row(&u[1].a, 1), &[0.0, 0.0, 0.125, 0.0]);
    assert_vec(&row(&u[0].a, 1), &[0.0, 0.0, 0.25 * c, 0.0]);
    assert_vec(&row(&u[2].a, 0), &[0.0; 4]);
    // (10): v0 - w_r = (2 - 2r, 0, 1, 0), A_r (v0 - w_r) = (0, 0.25 c_r, 0)
    //   Δθ_r = (1,0,0) - (r²,0,0) - (0, 0.25 c_r, 0) = (1 - r², -0.25 c_r, 0)
    // (13): θ_r += c_r Δθ_r:
    //   r = 1, c = 0.5: θ = (1, 0, 0) + 0.5 (0, -0.125, 0) = (1, -0.0625, 0)
    //   r = 0: θ = (c, -0.25 c², 0);  r = 2: θ = (4 - 3c, -0.25 c², 0)
    assert_vec(u[1].theta.as_slice(), &[1.0, -0.0625, 0.0]);
    assert_vec(u[0].theta.as_slice(), &[c, -0.25 * c * c, 0.0]);
    assert_vec(u[2].theta.as_slice(), &[4.0 - 3.0 * c, -0.25 * c * c, 0.0]);
}

#[test]
fn learn_som_tight_cooperation_eqs_20_21() {
    let mut som = som_line(OutputLearning::TightCooperation);
    let r = som.recall(&Vector4::new(1.5, 0.0, 0.0, 0.0)).unwrap();
    som.learn(&r, &som_trial()).unwrap();
    let c = 0.5 * (-0.125f64).exp();
    let u: Vec<Unit> = (0..3).map(|i| som.unit(i).unwrap()).collect();
    // Winner s = 1: ΔA_s row 1 = (0, 0, 0.25, 0), A* = 0 + ΔA_s;
    //   updated A_s = 0.5 ΔA_s: row 1 = (0, 0, 0.125, 0)
    //   Δθ_s = (1,0,0) - (1,0,0) - A_s (0, 0, 1, 0) = (0, -0.125, 0);  θ* = (1, -0.125, 0)
    assert_vec(&row(&u[1].a, 1), &[0.0, 0.0, 0.125, 0.0]);
    assert_vec(u[1].theta.as_slice(), &[1.0, -0.0625, 0.0]);
    // Others (21): A_r += c (A* - A_r) = c A*;  θ_r += c (θ* - θ_r)
    assert_vec(&row(&u[0].a, 1), &[0.0, 0.0, 0.25 * c, 0.0]);
    assert_vec(&row(&u[2].a, 1), &[0.0, 0.0, 0.25 * c, 0.0]);
    assert_vec(u[0].theta.as_slice(), &[c, -0.125 * c, 0.0]);
    assert_vec(u[2].theta.as_slice(), &[4.0 - 3.0 * c, -0.125 * c, 0.0]);
}

#[test]
fn learn_som_lattice_distance_in_3d() {
    // 3 × 3 × 3 lattice, w_r = 10 (i, j, l, 0); target at the centre's w: s = (1,1,1) = index 13.
    let config = ExtendedSomConfig {
        lattice: [3, 3, 3],
        eps: Schedule::constant(0.5),
        sigma: Schedule::constant(1.0),
        cutoff: 0.0,
        ..ExtendedSomConfig::default()
    };
    let units = (0..27)
        .map(|idx| {
            let (i, j, l) = ((idx % 3) as f64, ((idx / 3) % 3) as f64, (idx / 9) as f64);
            unit([10.0 * i, 10.0 * j, 10.0 * l, 0.0], [0.0; 3], 0, [0.0; 4])
        })
        .collect();
    let mut som = ExtendedSom::from_parts(config, 0, 0, units).unwrap();
    assert_eq!(som.lattice_position(13), [1, 1, 1]);
    assert_eq!(som.lattice_position(5), [2, 1, 0]);
    let u = Vector4::new(10.0, 10.0, 10.0, 0.0);
    let r = som.recall(&u).unwrap();
    assert_eq!(r.winner(), 13);
    let trial = TrialData {
        theta0: Vector3::zeros(),
        v0: u,
        theta1: Vector3::zeros(),
        v1: u,
    };
    som.learn(&r, &trial).unwrap();
    // (12) with h = exp(-d²/2): corner (0,0,0), d² = 3: w = 0.5 e^-1.5 (10, 10, 10, 0)
    let k = 5.0 * (-1.5f64).exp();
    assert_vec(som.unit(0).unwrap().w.as_slice(), &[k, k, k, 0.0]);
    // edge (1,0,0), d² = 2: w = (10,0,0,0) + 0.5 e^-1 (0, 10, 10, 0)
    let k = 5.0 * (-1.0f64).exp();
    assert_vec(som.unit(1).unwrap().w.as_slice(), &[10.0, k, k, 0.0]);
    // face (1,1,0), d² = 1: w = (10,10,0,0) + 0.5 e^-0.5 (0, 0, 10, 0)
    let k = 5.0 * (-0.5f64).exp();
    assert_vec(som.unit(4).unwrap().w.as_slice(), &[10.0, 10.0, k, 0.0]);
    // the winner lands on the target (it already was there)
    assert_vec(som.unit(13).unwrap().w.as_slice(), u.as_slice());
}

#[test]
fn learn_som_lattice_edges() {
    let som = ExtendedSom::new(
        ExtendedSomConfig {
            lattice: [2, 2, 1],
            ..ExtendedSomConfig::default()
        },
        0,
    )
    .unwrap();
    assert_eq!(
        som.lattice_edges().unwrap(),
        vec![(0, 1), (2, 3), (0, 2), (1, 3)]
    );
    let som = ExtendedSom::new(ExtendedSomConfig::default(), 0).unwrap();
    // 3 axes · 6 edges per line · 49 lines
    assert_eq!(som.lattice_edges().unwrap().len(), 3 * 6 * 49);
    let ng = NeuralGas::new(NeuralGasConfig::default(), 0).unwrap();
    assert!(ng.lattice_edges().is_none());
}
