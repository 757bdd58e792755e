//! Configuration of the two learners; defaults are the paper's section IV values.

use super::init::InitRanges;
use super::limits::{INPUT_LIMIT, MIN_DV_FLOOR};
use super::schedule::Schedule;
use super::{LearnError, StepParams, legacy};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};

/// Number of units of the paper's neural gas (section IV-A-1), the reference for
/// [`NeuralGasConfig::scale_lambda_with_n`].
pub const PAPER_N: usize = 300;

/// How the output values `θ` and `A` of the neighbours of the winner learn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputLearning {
    /// The paper's scheme (section II-A): every unit in the neighbourhood applies (9) and (10)
    /// with its own `A_μ`, `θ_μ`, `w_μ`, and updates by (4)-(5) / (13)-(14).
    ///
    /// Independent (non-collective) learning, Fig. 8 (a), is this scheme with `λ' = 0`
    /// (neural gas) or `σ' = 0` (SOM): then `g'(0) = 1`, `g'(k > 0) = 0`, only the winner learns
    /// its output; the averaged output keeps using `λ_mix` / `σ_mix`.
    #[default]
    Collective,
    /// The former "tight cooperation" scheme of section V, eqs. (20)-(21): only the winner
    /// evaluates (9)-(10), which defines `A* = A_μ0 + ΔA_μ0` and `θ* = θ_μ0 + Δθ_μ0`; every unit
    /// is then pulled toward them, `ΔA_μ = A* - A_μ`, `Δθ_μ = θ* - θ_μ`, modulated by `ε' g'(k)`
    /// (or `ε' h'_rs`). For the winner this equals the collective step.
    TightCooperation,
}

fn validate_common(
    t_max: u64,
    eps: &Schedule,
    eps_prime: &Schedule,
    init: &InitRanges,
    min_dv_px: f64,
    cutoff: f64,
) -> Result<(), LearnError> {
    if t_max == 0 {
        return Err(LearnError::config("t_max", "must be >= 1"));
    }
    eps.validate("eps", 1.0)?;
    eps_prime.validate("eps_prime", 1.0)?;
    init.validate()?;
    if !min_dv_px.is_finite() || min_dv_px < MIN_DV_FLOOR {
        return Err(LearnError::config(
            "min_dv_px",
            format!("{min_dv_px} must be finite and >= {MIN_DV_FLOOR}"),
        ));
    }
    if !cutoff.is_finite() || !(0.0..1.0).contains(&cutoff) {
        return Err(LearnError::config(
            "cutoff",
            format!("{cutoff} must be in [0, 1) (0 disables truncation)"),
        ));
    }
    Ok(())
}

/// Neural gas of local linear maps, section II-A-1; defaults are section IV-A-1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NeuralGasConfig {
    /// `N`, the number of units. Default 300.
    pub units: usize,
    /// `t_max` of the schedules. Default 4000.
    pub t_max: u64,
    /// `ε` of (3). Default 0.3 → 0.05.
    pub eps: Schedule,
    /// `ε'` of (4)-(5). Default 0.9 → 0.9.
    pub eps_prime: Schedule,
    /// `λ` of `g(k)`, (6). Default 150 → 1.
    pub lambda: Schedule,
    /// `λ'` of `g'(k)`, (6). Default 50 → 1. `λ' = 0` gives independent output learning
    /// (Fig. 8 (a)).
    pub lambda_prime: Schedule,
    /// `λ_mix` of `g_mix(k)`, (17). Default 50 → 1.
    pub lambda_mix: Schedule,
    /// Fig. 9: "λ and λ' are scaled linearly with N". When true, the scheduled `λ` and `λ'` are
    /// multiplied by `N / 300` ([`PAPER_N`]); `λ_mix` is not scaled (the paper names only `λ`
    /// and `λ'`; a scenario can scale it by setting it). Default false.
    pub scale_lambda_with_n: bool,
    /// With [`NeuralGasConfig::scale_lambda_with_n`]: whether the final values `λ_f`, `λ'_f`
    /// are scaled too (true, the default: the whole schedule is multiplied by `N / 300`, so
    /// at N = 1000 the neighbourhood still averages `λ_f = 3.3` units at the end) or only the
    /// initial values (false: `λ_i N / 300 → λ_f`, the end as at N = 300). The paper's
    /// "λ and λ' are scaled in linearly with N" (section IV-A-5) allows both readings;
    /// Fig. 9's scenarios run both (docs/scenarios.md). Written out only when false, so that
    /// the files of runs without it stay as they were.
    #[serde(skip_serializing_if = "is_true")]
    pub scale_lambda_final: bool,
    /// Collective (the paper's) or tight-cooperation (section V) output learning.
    pub output_learning: OutputLearning,
    /// Initial values of the units.
    pub init: InitRanges,
    /// Floor on `‖Δv_01‖` (pixels) below which the Widrow-Hoff update (9) of the Jacobians is
    /// skipped, because the fine move changed nothing the camera can resolve; (3) and (10) are
    /// still applied. Default 0.5 pixel, the lamp detector's quantisation step (section III-B).
    #[serde(deserialize_with = "legacy::f64")]
    pub min_dv_px: f64,
    /// Truncation of the neighbourhood: ranks whose weight `g`, `g'` or `g_mix` is below
    /// `cutoff` (relative to the winner's weight 1) are skipped. Default 1e-6; 0 disables
    /// truncation. The tests bound the deviation from the untruncated algorithm.
    #[serde(deserialize_with = "legacy::f64")]
    pub cutoff: f64,
}

impl Default for NeuralGasConfig {
    fn default() -> Self {
        NeuralGasConfig {
            units: PAPER_N,
            t_max: 4000,
            eps: Schedule::new(0.3, 0.05),
            eps_prime: Schedule::constant(0.9),
            lambda: Schedule::new(150.0, 1.0),
            lambda_prime: Schedule::new(50.0, 1.0),
            lambda_mix: Schedule::new(50.0, 1.0),
            scale_lambda_with_n: false,
            scale_lambda_final: true,
            output_learning: OutputLearning::Collective,
            init: InitRanges::default(),
            min_dv_px: 0.5,
            cutoff: 1e-6,
        }
    }
}

impl NeuralGasConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.units == 0 || self.units > u32::MAX as usize {
            return Err(LearnError::config(
                "units",
                format!("{} must be in 1..={}", self.units, u32::MAX),
            ));
        }
        validate_common(
            self.t_max,
            &self.eps,
            &self.eps_prime,
            &self.init,
            self.min_dv_px,
            self.cutoff,
        )?;
        self.lambda.validate("lambda", INPUT_LIMIT)?;
        self.lambda_prime.validate("lambda_prime", INPUT_LIMIT)?;
        self.lambda_mix.validate("lambda_mix", INPUT_LIMIT)?;
        Ok(())
    }

    /// The schedule values `p(t)` after `t` learning steps (section IV-A-1), with `λ`, `λ'`
    /// multiplied by [`NeuralGasConfig::lambda_scale`].
    pub fn params_at(&self, t: u64) -> StepParams {
        let scale = self.lambda_scale();
        let scaled = |s: &Schedule| {
            if self.scale_lambda_final || scale == 1.0 {
                s.value(t, self.t_max) * scale
            } else {
                Schedule {
                    initial: s.initial * scale,
                    ..*s
                }
                .value(t, self.t_max)
            }
        };
        StepParams {
            eps: self.eps.value(t, self.t_max),
            eps_prime: self.eps_prime.value(t, self.t_max),
            width: scaled(&self.lambda),
            width_prime: scaled(&self.lambda_prime),
            width_mix: self.lambda_mix.value(t, self.t_max),
        }
    }

    /// The factor applied to `λ` and `λ'` (see [`NeuralGasConfig::scale_lambda_with_n`]).
    pub fn lambda_scale(&self) -> f64 {
        if self.scale_lambda_with_n {
            self.units as f64 / PAPER_N as f64
        } else {
            1.0
        }
    }
}

/// Extended self-organising feature map of local linear maps, section II-A-2; defaults are
/// section IV-B-1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExtendedSomConfig {
    /// Lattice size `(n_x, n_y, n_z)`; unit `r = (i, j, l)` has index `i + n_x (j + n_y l)`.
    /// Default 7 × 7 × 7. A 2-D or 1-D lattice is `n_z = 1` (and `n_y = 1`).
    pub lattice: [usize; 3],
    /// `t_max` of the schedules. Default 4000.
    pub t_max: u64,
    /// `ε` of (12). Default 1 → 0.01.
    pub eps: Schedule,
    /// `ε'` of (13)-(14). Default 0.9 → 0.9.
    pub eps_prime: Schedule,
    /// `σ` of `h_rs`, (15). Default 2.5 → 0.01.
    pub sigma: Schedule,
    /// `σ'` of `h'_rs`, (15). Default: the paper's special schedule, 2.5 → 0.5 at `t = 2000`,
    /// constant after. `σ' = 0` gives independent output learning.
    pub sigma_prime: Schedule,
    /// `σ_mix` of `h_mix = exp(-(‖r - s‖/σ_mix)²/2)`, section II-B. Default 1 → 0.1.
    pub sigma_mix: Schedule,
    /// Collective (the paper's) or tight-cooperation (section V) output learning.
    pub output_learning: OutputLearning,
    /// Initial values of the units.
    pub init: InitRanges,
    /// Floor on `‖Δv_01‖` (pixels), as [`NeuralGasConfig::min_dv_px`]. Default 0.5.
    #[serde(deserialize_with = "legacy::f64")]
    pub min_dv_px: f64,
    /// Truncation of the neighbourhood: lattice sites whose `h`, `h'` or `h_mix` is below
    /// `cutoff` are skipped. Default 1e-6; 0 disables truncation.
    #[serde(deserialize_with = "legacy::f64")]
    pub cutoff: f64,
}

impl Default for ExtendedSomConfig {
    fn default() -> Self {
        ExtendedSomConfig {
            lattice: [7, 7, 7],
            t_max: 4000,
            eps: Schedule::new(1.0, 0.01),
            eps_prime: Schedule::constant(0.9),
            sigma: Schedule::new(2.5, 0.01),
            sigma_prime: Schedule::until(2.5, 0.5, 2000),
            sigma_mix: Schedule::new(1.0, 0.1),
            output_learning: OutputLearning::Collective,
            init: InitRanges::default(),
            min_dv_px: 0.5,
            cutoff: 1e-6,
        }
    }
}

impl ExtendedSomConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), LearnError> {
        let n = self
            .lattice
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d));
        if self.lattice.contains(&0) || n.is_none_or(|n| n > u32::MAX as usize) {
            return Err(LearnError::config(
                "lattice",
                format!(
                    "{:?}: every dimension must be >= 1 and the product <= {}",
                    self.lattice,
                    u32::MAX
                ),
            ));
        }
        validate_common(
            self.t_max,
            &self.eps,
            &self.eps_prime,
            &self.init,
            self.min_dv_px,
            self.cutoff,
        )?;
        self.sigma.validate("sigma", INPUT_LIMIT)?;
        self.sigma_prime.validate("sigma_prime", INPUT_LIMIT)?;
        self.sigma_mix.validate("sigma_mix", INPUT_LIMIT)?;
        Ok(())
    }

    /// Number of units, `n_x n_y n_z`.
    pub fn units(&self) -> usize {
        self.lattice.iter().product()
    }

    /// The schedule values `p(t)` after `t` learning steps (section IV-B-1).
    pub fn params_at(&self, t: u64) -> StepParams {
        StepParams {
            eps: self.eps.value(t, self.t_max),
            eps_prime: self.eps_prime.value(t, self.t_max),
            width: self.sigma.value(t, self.t_max),
            width_prime: self.sigma_prime.value(t, self.t_max),
            width_mix: self.sigma_mix.value(t, self.t_max),
        }
    }
}

/// Which algorithm, with its parameters. In TOML:
///
/// ```toml
/// [learner]
/// algorithm = "neural_gas"        # or "extended_som"
/// units = 300                     # every other field defaults to the paper's value
/// lambda = { initial = 150, final = 1 }
/// output_learning = "collective"  # or "tight_cooperation"
/// ```
///
/// Unknown fields are rejected; `algorithm` may be left out (then the neural gas). `Default` is
/// the paper's neural gas.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "algorithm", rename_all = "snake_case")]
pub enum LearnerConfig {
    /// Section II-A-1.
    NeuralGas(NeuralGasConfig),
    /// Section II-A-2.
    ExtendedSom(ExtendedSomConfig),
    /// Beyond the paper: a nearest-neighbour table of local linear maps, the baseline without
    /// cooperation ([`super::NearestTable`]).
    NearestTable(NearestTableConfig),
}

/// A nearest-neighbour table of `units` local linear maps (beyond the paper; the baseline of
/// "no cooperation", [`super::NearestTable`]): the units are placed at the first `units`
/// targets learned from and fixed there; the nearest unit (11) alone answers (16)-(18) and alone
/// learns its output by (9), (5), (10), (4) at the rate `ε'`. The keys it shares with the neural
/// gas have its defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NearestTableConfig {
    /// Number of units. Default 300.
    pub units: usize,
    /// `t_max` of the `ε'` schedule. Default 4000.
    pub t_max: u64,
    /// `ε'` of (4)-(5). Default 0.9 -> 0.9.
    pub eps_prime: Schedule,
    /// Initial values of the units (unit 0 answers until the first is placed; the others are
    /// overwritten when placed).
    pub init: InitRanges,
    /// Floor on `‖Δv‖` (pixels) below which (9) is skipped. Default 0.5.
    #[serde(deserialize_with = "legacy::f64")]
    pub min_dv_px: f64,
}

impl Default for NearestTableConfig {
    fn default() -> Self {
        let ng = NeuralGasConfig::default();
        NearestTableConfig {
            units: ng.units,
            t_max: ng.t_max,
            eps_prime: ng.eps_prime,
            init: InitRanges::default(),
            min_dv_px: ng.min_dv_px,
        }
    }
}

impl NearestTableConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.units == 0 || self.units > u32::MAX as usize {
            return Err(LearnError::config(
                "units",
                format!("{} must be in 1..={}", self.units, u32::MAX),
            ));
        }
        validate_common(
            self.t_max,
            &Schedule::constant(0.0),
            &self.eps_prime,
            &self.init,
            self.min_dv_px,
            0.0,
        )
    }

    /// The table with the size, `t_max`, `ε'` schedule, `min_dv_px` and initial ranges of
    /// `learner` (the comparison of `examples/own_learner.rs` and the benchmark's
    /// `nearest_table`).
    pub fn of_learner(learner: &LearnerConfig) -> Self {
        let (eps_prime, min_dv_px) = match learner {
            LearnerConfig::NeuralGas(c) => (c.eps_prime, c.min_dv_px),
            LearnerConfig::ExtendedSom(c) => (c.eps_prime, c.min_dv_px),
            LearnerConfig::NearestTable(c) => (c.eps_prime, c.min_dv_px),
        };
        NearestTableConfig {
            units: learner.units(),
            t_max: learner.t_max(),
            eps_prime,
            init: learner.init().clone(),
            min_dv_px,
        }
    }

    /// The schedule values at step `t`: `ε'` as scheduled, every other one 0.
    pub fn params_at(&self, t: u64) -> StepParams {
        StepParams {
            eps: 0.0,
            eps_prime: self.eps_prime.value(t, self.t_max),
            width: 0.0,
            width_prime: 0.0,
            width_mix: 0.0,
        }
    }
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig::NeuralGas(NeuralGasConfig::default())
    }
}

/// The values of `algorithm`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Algorithm {
    #[default]
    NeuralGas,
    ExtendedSom,
    NearestTable,
}

/// By hand, because serde's internally tagged enums require the tag: the table is read whole,
/// `algorithm` taken out (the neural gas when absent) and the rest read as that algorithm's
/// configuration, which rejects unknown fields.
impl<'de> Deserialize<'de> for LearnerConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(d)?;
        let algorithm = match table.remove("algorithm") {
            None => Algorithm::default(),
            Some(v) => v.try_into().map_err(|e: toml::de::Error| {
                D::Error::custom(format!("algorithm: {}", e.message().trim()))
            })?,
        };
        let rest = toml::Value::Table(table);
        let config = match algorithm {
            Algorithm::NeuralGas => rest.try_into().map(LearnerConfig::NeuralGas),
            Algorithm::ExtendedSom => rest.try_into().map(LearnerConfig::ExtendedSom),
            Algorithm::NearestTable => rest.try_into().map(LearnerConfig::NearestTable),
        };
        config.map_err(|e: toml::de::Error| D::Error::custom(e.message().trim()))
    }
}

impl LearnerConfig {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), LearnError> {
        match self {
            LearnerConfig::NeuralGas(c) => c.validate(),
            LearnerConfig::ExtendedSom(c) => c.validate(),
            LearnerConfig::NearestTable(c) => c.validate(),
        }
    }

    /// Number of units of the network.
    pub fn units(&self) -> usize {
        match self {
            LearnerConfig::NeuralGas(c) => c.units,
            LearnerConfig::ExtendedSom(c) => c.units(),
            LearnerConfig::NearestTable(c) => c.units,
        }
    }

    /// `t_max` of the schedules.
    pub fn t_max(&self) -> u64 {
        match self {
            LearnerConfig::NeuralGas(c) => c.t_max,
            LearnerConfig::ExtendedSom(c) => c.t_max,
            LearnerConfig::NearestTable(c) => c.t_max,
        }
    }

    /// The initial-value ranges.
    pub fn init(&self) -> &InitRanges {
        match self {
            LearnerConfig::NeuralGas(c) => &c.init,
            LearnerConfig::ExtendedSom(c) => &c.init,
            LearnerConfig::NearestTable(c) => &c.init,
        }
    }

    /// The initial-value ranges, to fill in derived defaults.
    pub fn init_mut(&mut self) -> &mut InitRanges {
        match self {
            LearnerConfig::NeuralGas(c) => &mut c.init,
            LearnerConfig::ExtendedSom(c) => &mut c.init,
            LearnerConfig::NearestTable(c) => &mut c.init,
        }
    }
}

/// `skip_serializing_if` of [`NeuralGasConfig::scale_lambda_final`].
fn is_true(b: &bool) -> bool {
    *b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(e: LearnError) -> String {
        match e {
            LearnError::InvalidConfig { field, .. } => field,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    #[test]
    fn learn_config_defaults_are_paper_values() {
        let ng = NeuralGasConfig::default();
        assert_eq!(ng.units, 300);
        assert_eq!(ng.t_max, 4000);
        assert_eq!(ng.eps, Schedule::new(0.3, 0.05));
        assert_eq!(ng.eps_prime, Schedule::new(0.9, 0.9));
        assert_eq!(ng.lambda, Schedule::new(150.0, 1.0));
        assert_eq!(ng.lambda_prime, Schedule::new(50.0, 1.0));
        assert_eq!(ng.lambda_mix, Schedule::new(50.0, 1.0));
        // 2.7 arc-minutes = 2.7 / 60 degrees = 7.853981633974483e-4 rad.
        assert!((ng.init.jacobian - 7.854e-4).abs() < 1e-7);
        assert_eq!(ng.min_dv_px, 0.5);
        let som = ExtendedSomConfig::default();
        assert_eq!(som.lattice, [7, 7, 7]);
        assert_eq!(som.eps, Schedule::new(1.0, 0.01));
        assert_eq!(som.sigma, Schedule::new(2.5, 0.01));
        assert_eq!(som.sigma_prime, Schedule::until(2.5, 0.5, 2000));
        assert_eq!(som.sigma_mix, Schedule::new(1.0, 0.1));
        assert!(LearnerConfig::default().validate().is_ok());
        assert!(LearnerConfig::ExtendedSom(som).validate().is_ok());
    }

    #[test]
    fn learn_config_toml_defaults_and_unknown_fields() {
        let c: LearnerConfig = toml::from_str("algorithm = \"neural_gas\"\nunits = 100").unwrap();
        let LearnerConfig::NeuralGas(ng) = &c else {
            panic!("wrong algorithm")
        };
        assert_eq!(ng.units, 100);
        assert_eq!(ng.lambda, Schedule::new(150.0, 1.0));
        let c: LearnerConfig = toml::from_str(
            "algorithm = \"extended_som\"\nlattice = [5, 5, 3]\n\
             output_learning = \"tight_cooperation\"\nsigma_prime = { initial = 0, final = 0 }",
        )
        .unwrap();
        let LearnerConfig::ExtendedSom(som) = &c else {
            panic!("wrong algorithm")
        };
        assert_eq!(som.units(), 75);
        assert_eq!(som.output_learning, OutputLearning::TightCooperation);
        assert!(c.validate().is_ok());
        assert!(toml::from_str::<LearnerConfig>("algorithm = \"neural_gas\"\nunit = 100").is_err());
        assert!(
            toml::from_str::<LearnerConfig>("algorithm = \"neural_gas\"\n[init]\nfoo = 1").is_err()
        );
        // `algorithm` may be left out: the neural gas; a wrong one is named.
        let c: LearnerConfig = toml::from_str("units = 100").unwrap();
        assert!(matches!(
            c,
            LearnerConfig::NeuralGas(NeuralGasConfig { units: 100, .. })
        ));
        assert_eq!(
            toml::from_str::<LearnerConfig>("").unwrap(),
            LearnerConfig::default()
        );
        let e = toml::from_str::<LearnerConfig>("algorithm = \"gas\"").unwrap_err();
        assert!(e.to_string().contains("algorithm"), "{e}");
        let e = toml::from_str::<LearnerConfig>("lattice = [2, 2, 2]").unwrap_err();
        assert!(e.to_string().contains("unknown field `lattice`"), "{e}");
        // JSON round trip of the whole config.
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<LearnerConfig>(&json).unwrap(), c);
    }

    #[test]
    fn learn_config_rejects_invalid_fields() {
        let ng = |f: fn(&mut NeuralGasConfig)| {
            let mut c = NeuralGasConfig::default();
            f(&mut c);
            field_of(LearnerConfig::NeuralGas(c).validate().unwrap_err())
        };
        assert_eq!(ng(|c| c.units = 0), "units");
        assert_eq!(ng(|c| c.t_max = 0), "t_max");
        assert_eq!(ng(|c| c.eps.initial = -0.3), "eps.initial");
        assert_eq!(ng(|c| c.eps_prime.r#final = 1.1), "eps_prime.final");
        assert_eq!(ng(|c| c.lambda.r#final = f64::NAN), "lambda.final");
        assert_eq!(
            ng(|c| c.lambda_mix.initial = f64::INFINITY),
            "lambda_mix.initial"
        );
        assert_eq!(ng(|c| c.lambda_prime.r#final = 0.0), "lambda_prime");
        assert_eq!(ng(|c| c.min_dv_px = 0.0), "min_dv_px");
        assert_eq!(ng(|c| c.min_dv_px = f64::NAN), "min_dv_px");
        assert_eq!(ng(|c| c.cutoff = 1.0), "cutoff");
        assert_eq!(
            ng(|c| c.init.input_max = Some([1.0, 1.0, f64::NAN, 1.0])),
            "init.input_max[2]"
        );
        assert_eq!(
            ng(|c| c.init.output_min = Some([0.0, 2.0, 0.0])),
            "init.output_min[1]"
        );
        assert_eq!(ng(|c| c.init.jacobian = -1.0), "init.jacobian");
        let som = |f: fn(&mut ExtendedSomConfig)| {
            let mut c = ExtendedSomConfig::default();
            f(&mut c);
            field_of(c.validate().unwrap_err())
        };
        assert_eq!(som(|c| c.lattice = [7, 0, 7]), "lattice");
        assert_eq!(som(|c| c.lattice = [usize::MAX, 2, 1]), "lattice");
        assert_eq!(som(|c| c.sigma.initial = -2.5), "sigma.initial");
        assert_eq!(som(|c| c.sigma_mix.r#final = f64::NAN), "sigma_mix.final");
        assert_eq!(som(|c| c.eps.initial = -1.0), "eps.initial");
    }
}
