//! The "neural gas" network of local linear maps, section II-A-1, with the averaged output of
//! section II-B.

use super::config::{LearnerConfig, NeuralGasConfig, OutputLearning};
use super::rank::rank_closest;
use super::state::LearnerState;
use super::unit::{Mix, OutputStep, Unit, Units};
use super::weights::{Decay, rank_count};
use super::{
    LearnError, LearnOutcome, Learner, Recall, StepParams, TrialData, check_finite, check_recall,
    check_trial,
};
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Neural gas of `N` local-linear-map units (section II-A-1).
///
/// Neighbourhood = closeness rank `k` of `w` to the target (2), with weights `g(k)`, `g'(k)`
/// (6) for the updates (3)-(5) and `g_mix(k)` (17) for the averaged output (16), (18).
#[derive(Debug, Clone)]
pub struct NeuralGas {
    config: NeuralGasConfig,
    seed: u64,
    steps: u64,
    units: Units,
    /// Everything that depends only on `steps`; recomputed when `steps` changes.
    step: StepCache,
}

/// Schedule values of one step and what follows from them.
#[derive(Debug, Clone, Copy)]
struct StepCache {
    params: StepParams,
    /// Ranks with `g`, `g'`, `g_mix` above the cutoff, and the largest of them.
    k_in: usize,
    k_out: usize,
    k_mix: usize,
    k_rank: usize,
    g_in: Decay,
    g_out: Decay,
    g_mix: Decay,
}

impl StepCache {
    fn new(params: StepParams, cutoff: f64, n: usize) -> Self {
        let k_in = rank_count(params.width, cutoff, n);
        let k_out = rank_count(params.width_prime, cutoff, n);
        let k_mix = rank_count(params.width_mix, cutoff, n);
        StepCache {
            params,
            k_in,
            k_out,
            k_mix,
            k_rank: k_in.max(k_out).max(k_mix),
            g_in: Decay::new(params.width),
            g_out: Decay::new(params.width_prime),
            g_mix: Decay::new(params.width_mix),
        }
    }
}

impl NeuralGas {
    /// A new network: validates `config`, draws the units from `config.init` with a
    /// `ChaCha8Rng` seeded by `seed`.
    pub fn new(config: NeuralGasConfig, seed: u64) -> Result<Self, LearnError> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let units = Units::random(config.units, &config.init, &mut rng);
        Ok(Self::assemble(config, seed, 0, units))
    }

    /// A network with the given units at step `steps` (used by [`super::from_state`]; handy to
    /// set up hand-computed cases).
    pub fn from_parts(
        config: NeuralGasConfig,
        seed: u64,
        steps: u64,
        units: Vec<Unit>,
    ) -> Result<Self, LearnError> {
        config.validate()?;
        if units.len() != config.units {
            return Err(LearnError::state(
                "units",
                format!(
                    "{} units, the configuration says {}",
                    units.len(),
                    config.units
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

    fn assemble(config: NeuralGasConfig, seed: u64, steps: u64, units: Units) -> Self {
        let step = StepCache::new(config.params_at(steps), config.cutoff, units.len());
        NeuralGas {
            config,
            seed,
            steps,
            units,
            step,
        }
    }

    /// The configuration.
    pub fn neural_gas_config(&self) -> &NeuralGasConfig {
        &self.config
    }

    /// The schedule values `p(t)` at step `t`, see [`NeuralGasConfig::params_at`].
    pub fn params_at(&self, t: u64) -> StepParams {
        self.config.params_at(t)
    }
}

/// The hot paths of [`Learner::recall_into`] and [`Learner::learn`], after the checks.
///
/// Each is compiled twice: as is, and with AVX enabled (`*_avx`, chosen at run time when the
/// CPU has it). Both compile the same Rust code: the same IEEE-754 operations on the same
/// operands in the same order, and Rust never fuses `a * b + c` into an FMA by itself (FMA is
/// not even enabled), so both give bit-identical results; AVX only lets the compiler keep
/// more of a unit's 3 × 4 Jacobian in wider registers.
impl NeuralGas {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn recall_avx(&self, u_target: &Vector4<f64>, recall: &mut Recall) {
        self.recall_body(u_target, recall)
    }

    #[inline(always)]
    fn recall_body(&self, u_target: &Vector4<f64>, recall: &mut Recall) {
        let step = &self.step;
        rank_closest(
            &self.units.w,
            u_target,
            step.k_rank,
            &mut recall.keys,
            &mut recall.order,
        );

        let mut mix = Mix::new();
        let mut g = step.g_mix;
        for &i in &recall.order[..step.k_mix] {
            let Some(w) = g.next() else { break };
            mix.add(&self.units, i as usize, w, u_target);
        }
        let (theta0, a_mix, s) = mix.finish();

        recall.steps = self.steps;
        recall.units = self.units.len();
        recall.u_target = *u_target;
        recall.winner = recall.order[0] as usize;
        recall.params = step.params;
        recall.theta0 = theta0;
        recall.a_mix = a_mix;
        recall.mix_sum = s;
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn learn_avx(&mut self, recall: &Recall, trial: &TrialData) -> LearnOutcome {
        self.learn_body(recall, trial)
    }

    /// One pass over the ranks: for the unit of rank `k`, first its output side ((9), (5),
    /// (10), (4), or (20)-(21)) with `ε' g'(k)`, then its input side (3) with `ε g(k)`. A
    /// unit's update reads and writes only that unit (and the step's constants, and for tight
    /// cooperation the goal computed from the winner before any update), and every unit has
    /// one rank, so this gives the same values as all output updates followed by all input
    /// updates (the order of the module docs), with one walk over the units instead of two.
    #[inline(always)]
    fn learn_body(&mut self, recall: &Recall, trial: &TrialData) -> LearnOutcome {
        let StepCache {
            params: p,
            k_in,
            k_out,
            ..
        } = self.step;
        let out = OutputStep::new(trial, self.config.min_dv_px);
        let winner = recall.winner;
        let u = &recall.u_target;
        let units = &mut self.units;
        let ranked = &recall.order[..k_in.max(k_out)];

        let mut g_out = self.step.g_out;
        let mut g_in = self.step.g_in;
        let mut output_updates = 0;
        let mut input_updates = 0;
        match self.config.output_learning {
            OutputLearning::Collective => {
                let mut units = units.view();
                for (k, &i) in ranked.iter().enumerate() {
                    let i = i as usize;
                    if k < k_out
                        && let Some(w) = g_out.next()
                    {
                        units.learn_output(i, p.eps_prime * w, &out);
                        output_updates += 1;
                    }
                    if k < k_in
                        && let Some(w) = g_in.next()
                    {
                        units.learn_input(i, p.eps * w, u);
                        input_updates += 1;
                    }
                }
            }
            OutputLearning::TightCooperation => {
                let goal = units.tight_goal(winner, p.eps_prime, &out);
                let mut units = units.view();
                for (k, &i) in ranked.iter().enumerate() {
                    let i = i as usize;
                    if k < k_out
                        && let Some(w) = g_out.next()
                    {
                        if k == 0 {
                            units.learn_output(winner, p.eps_prime, &out);
                        } else {
                            units.pull_output(i, p.eps_prime * w, &goal);
                        }
                        output_updates += 1;
                    }
                    if k < k_in
                        && let Some(w) = g_in.next()
                    {
                        units.learn_input(i, p.eps * w, u);
                        input_updates += 1;
                    }
                }
            }
        }

        let outcome = out.outcome(self.steps, p, winner, input_updates, output_updates);
        self.steps += 1;
        self.step = StepCache::new(
            self.config.params_at(self.steps),
            self.config.cutoff,
            self.units.len(),
        );
        outcome
    }
}

impl Learner for NeuralGas {
    /// Eq. (2): the units sorted by `‖w_μ - u_target‖` (ties: lower index first), as far as the
    /// largest of `g`, `g'`, `g_mix` stays above the cutoff (a counting sort into buckets, then
    /// an insertion sort of the buckets up to those `K` ranks: `O(N)` for spread distances, a
    /// comparison sort `O(N + K log K)` when many units are at nearly the same distance; see
    /// `rank_closest`); then (16)-(17) over the ranks with `g_mix(k) >= cutoff`.
    fn recall_into(&self, u_target: &Vector4<f64>, recall: &mut Recall) -> Result<(), LearnError> {
        check_finite("u_target", u_target.as_slice())?;
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available (checked just above).
            unsafe { self.recall_avx(u_target, recall) };
            return Ok(());
        }
        self.recall_body(u_target, recall);
        Ok(())
    }

    /// Eqs. (3)-(10) for all units with weights above the cutoff (tight cooperation: (20)-(21)
    /// for the output side), in the order documented at the module level.
    fn learn(&mut self, recall: &Recall, trial: &TrialData) -> Result<LearnOutcome, LearnError> {
        check_recall(recall, self.steps, self.units.len())?;
        check_trial(trial)?;
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is available (checked just above).
            return Ok(unsafe { self.learn_avx(recall, trial) });
        }
        Ok(self.learn_body(recall, trial))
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

    fn lattice_edges(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    fn params(&self) -> StepParams {
        self.step.params
    }

    fn config(&self) -> LearnerConfig {
        LearnerConfig::NeuralGas(self.config.clone())
    }

    fn save_state(&self) -> LearnerState {
        LearnerState::new(self.config(), self.seed, self.steps, &self.units)
    }

    fn clone_box(&self) -> Box<dyn Learner> {
        Box::new(self.clone())
    }
}
