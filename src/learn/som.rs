//! The extended self-organising feature map of local linear maps, section II-A-2, with the
//! averaged output of section II-B.

use super::config::{ExtendedSomConfig, LearnerConfig, OutputLearning};
use super::state::LearnerState;
use super::unit::{Mix, OutputStep, Unit, Units};
use super::weights::AxisWeights;
use super::{
    LearnError, LearnOutcome, Learner, Recall, StepParams, TrialData, check_finite, check_recall,
    check_trial,
};
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Extended SOM: a 3-D lattice of local-linear-map units (section II-A-2).
///
/// Neighbourhood = Euclidean lattice distance `‖r - s‖` to the winner `s` (11), with the
/// Gaussians `h_rs`, `h'_rs` (15) for the updates (12)-(14) and
/// `h_mix = exp(-(‖r - s‖/σ_mix)²/2)` for the averaged output.
#[derive(Debug, Clone)]
pub struct ExtendedSom {
    config: ExtendedSomConfig,
    seed: u64,
    steps: u64,
    units: Units,
    dims: [usize; 3],
    /// Largest squared lattice distance, `Σ (n_i - 1)²`.
    max_d2: usize,
    /// Everything that depends only on `steps`; recomputed when `steps` changes.
    step: StepCache,
}

/// Schedule values of one step and the weights `h`, `h'`, `h_mix` (15) they give.
#[derive(Debug, Clone, Default)]
struct StepCache {
    params: StepParams,
    h_in: AxisWeights,
    h_out: AxisWeights,
    h_mix: AxisWeights,
}

/// Calls `f(index, h_rs)` for every lattice site `r` with `‖r - s‖² <= h.m_limit` (in index
/// order), skipping weights that are zero or below the smallest normal double. Returns the
/// number of sites visited.
#[inline]
fn for_each_site(
    dims: [usize; 3],
    s: [usize; 3],
    h: &AxisWeights,
    mut f: impl FnMut(usize, f64),
) -> usize {
    let (m_limit, e) = (h.m_limit, &h.e);
    let rho = m_limit.isqrt();
    let range = |axis: usize| s[axis].saturating_sub(rho)..=(s[axis] + rho).min(dims[axis] - 1);
    let mut visited = 0;
    for l in range(2) {
        let dl = l.abs_diff(s[2]);
        for j in range(1) {
            let dj = j.abs_diff(s[1]);
            let djl2 = dl * dl + dj * dj;
            if djl2 > m_limit {
                continue;
            }
            let e_jl = e[dl] * e[dj];
            let row = dims[0] * (j + dims[1] * l);
            for i in range(0) {
                let di = i.abs_diff(s[0]);
                if djl2 + di * di > m_limit {
                    continue;
                }
                let w = e_jl * e[di];
                if w >= f64::MIN_POSITIVE {
                    f(row + i, w);
                    visited += 1;
                }
            }
        }
    }
    visited
}

impl ExtendedSom {
    /// A new lattice: validates `config`, draws the units from `config.init` with a
    /// `ChaCha8Rng` seeded by `seed`, in lattice index order.
    pub fn new(config: ExtendedSomConfig, seed: u64) -> Result<Self, LearnError> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let units = Units::random(config.units(), &config.init, &mut rng);
        Ok(Self::assemble(config, seed, 0, units))
    }

    /// A lattice with the given units (lattice index order) at step `steps`.
    pub fn from_parts(
        config: ExtendedSomConfig,
        seed: u64,
        steps: u64,
        units: Vec<Unit>,
    ) -> Result<Self, LearnError> {
        config.validate()?;
        if units.len() != config.units() {
            return Err(LearnError::state(
                "units",
                format!(
                    "{} units, the lattice {:?} has {}",
                    units.len(),
                    config.lattice,
                    config.units()
                ),
            ));
        }
        Ok(Self::assemble(
            config,
            seed,
            steps,
            Units::from_units(&units),
        ))
    }

    fn assemble(config: ExtendedSomConfig, seed: u64, steps: u64, units: Units) -> Self {
        let dims = config.lattice;
        let max_d2 = dims.iter().map(|&d| (d - 1) * (d - 1)).sum();
        let mut som = ExtendedSom {
            config,
            seed,
            steps,
            units,
            dims,
            max_d2,
            step: StepCache::default(),
        };
        som.update_step_cache();
        som
    }

    /// Refills the step cache for `self.steps` (reusing its allocations).
    fn update_step_cache(&mut self) {
        let p = self.config.params_at(self.steps);
        let cutoff = self.config.cutoff;
        let len = self.dims.iter().copied().max().unwrap_or(1);
        let c = &mut self.step;
        c.params = p;
        c.h_in.fill(p.width, cutoff, len, self.max_d2);
        c.h_out.fill(p.width_prime, cutoff, len, self.max_d2);
        c.h_mix.fill(p.width_mix, cutoff, len, self.max_d2);
    }

    /// The configuration.
    pub fn som_config(&self) -> &ExtendedSomConfig {
        &self.config
    }

    /// Lattice position `r = (i, j, l)` of unit `index`.
    pub fn lattice_position(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }

    /// The schedule values `p(t)` at step `t`, see [`ExtendedSomConfig::params_at`].
    pub fn params_at(&self, t: u64) -> StepParams {
        self.config.params_at(t)
    }
}

impl Learner for ExtendedSom {
    /// Eq. (11): the winner `s` with the smallest `‖w_s - u_target‖` (ties: lower index), then
    /// the averaged output with `h_mix` over the sites with `h_mix >= cutoff`.
    fn recall_into(&self, u_target: &Vector4<f64>, recall: &mut Recall) -> Result<(), LearnError> {
        check_finite("u_target", u_target.as_slice())?;
        let mut winner = 0;
        let mut best = f64::INFINITY;
        for (i, w) in self.units.w.iter().enumerate() {
            let d2 = (w - u_target).norm_squared();
            if d2 < best {
                best = d2;
                winner = i;
            }
        }
        recall.order.clear();
        recall.order.push(winner as u32);

        let mut mix = Mix::new();
        let s = self.lattice_position(winner);
        for_each_site(self.dims, s, &self.step.h_mix, |i, h| {
            mix.add(&self.units, i, h, u_target)
        });
        let (theta0, a_mix, sum) = mix.finish();

        recall.steps = self.steps;
        recall.units = self.units.len();
        recall.u_target = *u_target;
        recall.winner = winner;
        recall.params = self.step.params;
        recall.theta0 = theta0;
        recall.a_mix = a_mix;
        recall.mix_sum = sum;
        Ok(())
    }

    /// Eqs. (12)-(14) with (9)-(10) for every site with a weight above the cutoff (tight
    /// cooperation: (20)-(21) for the output side), in the order documented at the module
    /// level.
    fn learn(&mut self, recall: &Recall, trial: &TrialData) -> Result<LearnOutcome, LearnError> {
        check_recall(recall, self.steps, self.units.len())?;
        check_trial(trial)?;
        let p = self.step.params;
        let out = OutputStep::new(trial, self.config.min_dv_px);
        let winner = recall.winner;
        let s = self.lattice_position(winner);
        let dims = self.dims;
        let units = &mut self.units;

        // (13)-(14) with h'_rs and (9)-(10), or (20)-(21).
        let h_out = &self.step.h_out;
        let output_updates = match self.config.output_learning {
            OutputLearning::Collective => for_each_site(dims, s, h_out, |i, h| {
                units.learn_output(i, p.eps_prime * h, &out)
            }),
            OutputLearning::TightCooperation => {
                let goal = units.tight_goal(winner, p.eps_prime, &out);
                for_each_site(dims, s, h_out, |i, h| {
                    if i == winner {
                        units.learn_output(i, p.eps_prime, &out);
                    } else {
                        units.pull_output(i, p.eps_prime * h, &goal);
                    }
                })
            }
        };

        // (12) with h_rs.
        let u = recall.u_target;
        let input_updates = for_each_site(dims, s, &self.step.h_in, |i, h| {
            units.learn_input(i, p.eps * h, &u)
        });

        let outcome = out.outcome(self.steps, p, winner, input_updates, output_updates);
        self.steps += 1;
        self.update_step_cache();
        Ok(outcome)
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn unit_count(&self) -> usize {
        self.units.len()
    }

    fn unit(&self, index: usize) -> Option<Unit> {
        (index < self.units.len()).then(|| self.units.get(index))
    }

    fn reference_vectors(&self) -> Vec<Vector4<f64>> {
        self.units.w.clone()
    }

    /// Pairs `(a, b)`, `a < b`, of sites at lattice distance 1: along `i`, then `j`, then `l`.
    fn lattice_edges(&self) -> Option<Vec<(usize, usize)>> {
        let [nx, ny, _] = self.dims;
        let mut edges = Vec::with_capacity(3 * self.units.len());
        for (stride, axis) in [(1, 0), (nx, 1), (nx * ny, 2)] {
            for idx in 0..self.units.len() {
                if self.lattice_position(idx)[axis] + 1 < self.dims[axis] {
                    edges.push((idx, idx + stride));
                }
            }
        }
        Some(edges)
    }

    fn params(&self) -> StepParams {
        self.step.params
    }

    fn config(&self) -> LearnerConfig {
        LearnerConfig::ExtendedSom(self.config.clone())
    }

    fn save_state(&self) -> LearnerState {
        LearnerState::new(self.config(), self.seed, self.steps, &self.units)
    }

    fn clone_box(&self) -> Box<dyn Learner> {
        Box::new(self.clone())
    }
}
