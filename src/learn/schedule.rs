//! Parameter schedules, section IV-A-1: `p(t) = p_i (p_f / p_i)^(t / t_max)`.

use super::LearnError;
use super::legacy;
use serde::{Deserialize, Serialize};

/// The exponential schedule of section IV-A-1 for one parameter (a learning rate or a width):
///
/// `p(t) = p_i · (p_f / p_i)^(t / T)` for `t < T`, and `p(t) = p_f` for `t >= T`,
///
/// where `t` is the number of learning steps already performed and `T` is [`Schedule::until`]
/// when given, otherwise the learner's `t_max`. **Beyond `T` the value holds at `p_f`** (the
/// paper stops training at `t_max`; the adaptation experiments of Figs. 7 and 10 continue with
/// the final values). `until` expresses the paper's special schedule for the SOM's `σ'`
/// (2.5 down to 0.5 at `t = 2000`, constant after): `{ initial = 2.5, final = 0.5, until = 2000 }`.
///
/// Both ends must be finite and `>= 0`; geometric interpolation needs them both positive or both
/// zero (a zero width means "winner only": `g'(k > 0) = 0`, see [`crate::learn::rank_weight`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// `p_i`, the value at `t = 0`.
    #[serde(deserialize_with = "legacy::f64")]
    pub initial: f64,
    /// `p_f`, the value reached at `t = T` and held after.
    #[serde(rename = "final", deserialize_with = "legacy::f64")]
    pub r#final: f64,
    /// `T`: the step at which `p_f` is reached; `None` means the learner's `t_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<u64>,
}

impl Schedule {
    /// `p_i → p_f` over the learner's `t_max`.
    pub const fn new(initial: f64, r#final: f64) -> Self {
        Schedule {
            initial,
            r#final,
            until: None,
        }
    }

    /// The same value at every step.
    pub const fn constant(value: f64) -> Self {
        Schedule::new(value, value)
    }

    /// `p_i → p_f` over `until` steps, then constant.
    pub const fn until(initial: f64, r#final: f64, until: u64) -> Self {
        Schedule {
            initial,
            r#final,
            until: Some(until),
        }
    }

    /// `p(t)` for a learner whose schedules end at `t_max` (see the type docs).
    pub fn value(&self, t: u64, t_max: u64) -> f64 {
        let end = self.until.unwrap_or(t_max);
        if self.initial == self.r#final || t >= end {
            return self.r#final;
        }
        if t == 0 {
            return self.initial;
        }
        self.initial * (self.r#final / self.initial).powf(t as f64 / end as f64)
    }

    /// Checks the invariants above; `field` names the schedule in the error, `max` bounds both
    /// ends (e.g. `1.0` for learning rates).
    pub(crate) fn validate(&self, field: &str, max: f64) -> Result<(), LearnError> {
        for (end, v) in [("initial", self.initial), ("final", self.r#final)] {
            if !v.is_finite() || v < 0.0 || v > max {
                return Err(LearnError::config(
                    format!("{field}.{end}"),
                    format!("{v} is outside [0, {max}]"),
                ));
            }
        }
        if (self.initial == 0.0) != (self.r#final == 0.0) {
            return Err(LearnError::config(
                field,
                format!(
                    "initial = {} and final = {}: an exponential schedule needs both ends > 0, \
                     or both = 0",
                    self.initial, self.r#final
                ),
            ));
        }
        if self.until == Some(0) {
            return Err(LearnError::config(format!("{field}.until"), "must be >= 1"));
        }
        Ok(())
    }
}

/// Values of the schedules at one step `t` (section IV). For the neural gas the widths are `λ`,
/// `λ'`, `λ_mix` (after the optional scaling with `N`); for the SOM `σ`, `σ'`, `σ_mix`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepParams {
    /// `ε`, rate of the input side, (3) / (12).
    pub eps: f64,
    /// `ε'`, rate of the output side, (4)-(5) / (13)-(14).
    pub eps_prime: f64,
    /// `λ` of `g` (6) or `σ` of `h` (15).
    pub width: f64,
    /// `λ'` of `g'` (6) or `σ'` of `h'` (15).
    pub width_prime: f64,
    /// `λ_mix` of `g_mix` (17) or `σ_mix` of `h_mix` (section II-B).
    pub width_mix: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn learn_schedule_paper_formula() {
        // lambda: 150 -> 1 over t_max = 4000.
        let s = Schedule::new(150.0, 1.0);
        assert_eq!(s.value(0, 4000), 150.0);
        // t = 2000: 150 * (1/150)^(1/2) = sqrt(150) = 12.247448713915890
        assert!(close(s.value(2000, 4000), 12.247_448_713_915_89));
        // t = 1000: 150 * (1/150)^(1/4) = 150^(3/4) = 42.86130...
        assert!(close(s.value(1000, 4000), 150f64.powf(0.75)));
        assert_eq!(s.value(4000, 4000), 1.0);
        // Beyond t_max the final value holds.
        assert_eq!(s.value(8000, 4000), 1.0);
        // eps' = 0.9 -> 0.9 is constant.
        assert_eq!(Schedule::constant(0.9).value(1234, 4000), 0.9);
    }

    #[test]
    fn learn_schedule_sigma_prime_special() {
        // sigma': 2.5 -> 0.5 at t = 2000, then constant, whatever t_max is.
        let s = Schedule::until(2.5, 0.5, 2000);
        assert_eq!(s.value(0, 4000), 2.5);
        // t = 1000: 2.5 * (0.2)^(1/2) = 2.5 * 0.4472135955 = 1.118033988749895
        assert!(close(s.value(1000, 4000), 1.118_033_988_749_895));
        assert_eq!(s.value(2000, 4000), 0.5);
        assert_eq!(s.value(3000, 4000), 0.5);
    }

    #[test]
    fn learn_schedule_validation() {
        assert!(Schedule::new(0.3, 0.05).validate("eps", 1.0).is_ok());
        assert!(
            Schedule::constant(0.0)
                .validate("lambda_prime", f64::MAX)
                .is_ok()
        );
        let e = Schedule::new(-0.1, 0.05).validate("eps", 1.0).unwrap_err();
        assert!(matches!(e, LearnError::InvalidConfig { ref field, .. } if field == "eps.initial"));
        let e = Schedule::new(0.3, 1.5).validate("eps", 1.0).unwrap_err();
        assert!(matches!(e, LearnError::InvalidConfig { ref field, .. } if field == "eps.final"));
        let e = Schedule::new(f64::NAN, 1.0)
            .validate("lambda", f64::MAX)
            .unwrap_err();
        assert!(
            matches!(e, LearnError::InvalidConfig { ref field, .. } if field == "lambda.initial")
        );
        let e = Schedule::new(150.0, 0.0)
            .validate("lambda", f64::MAX)
            .unwrap_err();
        assert!(matches!(e, LearnError::InvalidConfig { ref field, .. } if field == "lambda"));
        let e = Schedule::until(1.0, 0.5, 0)
            .validate("sigma_prime", f64::MAX)
            .unwrap_err();
        assert!(
            matches!(e, LearnError::InvalidConfig { ref field, .. } if field == "sigma_prime.until")
        );
    }

    #[test]
    fn learn_schedule_serde_names() {
        let s: Schedule = toml::from_str("initial = 2.5\nfinal = 0.5\nuntil = 2000").unwrap();
        assert_eq!(s, Schedule::until(2.5, 0.5, 2000));
        assert!(toml::from_str::<Schedule>("initial = 1\nfinal = 1\nfoo = 1").is_err());
        let json = serde_json::to_string(&Schedule::new(0.3, 0.05)).unwrap();
        assert_eq!(json, r#"{"initial":0.3,"final":0.05}"#);
    }
}
