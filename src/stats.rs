//! Order statistics: the one quantile function of the crate; and the mean with its 95%
//! confidence interval over seeds ([`mean_ci95`], Student's t).
//!
//! Every median, percentile and quantile of the crate (the claims table of `report`, the cycle
//! timing of `hardware`, the benches and examples) is [`quantile`] with one of two [`Rule`]s.
//! Two rules survive because each one's values are fixed elsewhere: the reports and the README
//! quote medians and 90th percentiles by [`Rule::Rounded`], and the hardware timing reports
//! (and its test) use the nearest rank, [`Rule::NearestRank`]. Neither interpolates: the
//! result is always one of the samples.
//!
//! (`crate::learn` keeps a median of its own in its tests, `v[n / 2]` of the sorted values,
//! which equals [`Rule::Rounded`] at `p = 0.5`: `learn` depends on nothing of this crate.)

use std::borrow::Cow;

/// Which sample a quantile picks from the `n` sorted values `v[0] <= ... <= v[n - 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// `v[round(p (n - 1))]`, with halves rounded away from zero: the sample nearest to the
    /// position of the linearly interpolated quantile. The median of an even count is the
    /// upper of the two middle values. Used by the reports (the claims table's median and
    /// 90%), the benches and the examples.
    Rounded,
    /// The nearest rank: `v[ceil(p n) - 1]` (rank at least 1), the smallest sample with at
    /// least a fraction `p` of the samples at or below it. The median of an even count is the
    /// lower of the two middle values. Used by the hardware cycle timing (median and 99th
    /// percentile).
    NearestRank,
}

/// The `p`-quantile (`0 <= p <= 1`; values outside are clamped) of `values` by `rule`, or
/// `None` if there are no values.
///
/// `values` may come sorted or not: if they are not in ascending order by
/// [`f64::total_cmp`], a sorted copy is used (so NaN counts as larger than every number, as
/// in that order). Sorted input is not copied.
pub fn quantile(values: &[f64], p: f64, rule: Rule) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let sorted: Cow<'_, [f64]> = if values.is_sorted_by(|a, b| a.total_cmp(b).is_le()) {
        Cow::Borrowed(values)
    } else {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Cow::Owned(v)
    };
    let n = sorted.len();
    let p = p.clamp(0.0, 1.0);
    let i = match rule {
        Rule::Rounded => ((n - 1) as f64 * p).round() as usize,
        Rule::NearestRank => ((p * n as f64).ceil() as usize).clamp(1, n) - 1,
    };
    Some(sorted[i.min(n - 1)])
}

/// Two-sided 95% quantiles of Student's t distribution, `t_{0.975}(df)` for `df = 1..=30`
/// (the standard table, e.g. Abramowitz & Stegun 1964, Table 26.10, to 4 decimals).
const T975: [f64; 30] = [
    12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281, 2.2010,
    2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860, 2.0796, 2.0739, 2.0687,
    2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423,
];

/// `t_{0.975}(df)`, the quantile of Student's t distribution with `df` degrees of freedom
/// (`df >= 1`) that a two-sided 95% interval uses: the table for `df <= 30`, above it the
/// Cornish-Fisher expansion around the normal quantile `z = 1.959964` (Abramowitz & Stegun
/// 1964, 26.7.5, three terms), which is within 1e-4 of the exact value there.
pub fn t975(df: usize) -> f64 {
    if df == 0 {
        return f64::INFINITY;
    }
    if df <= T975.len() {
        return T975[df - 1];
    }
    let z: f64 = 1.959_964;
    let v = df as f64;
    let g1 = (z.powi(3) + z) / 4.0;
    let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
    let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
    z + g1 / v + g2 / (v * v) + g3 / (v * v * v)
}

/// The mean of `values` and its two-sided 95% confidence interval by Student's t:
/// `mean ± t_{0.975}(n - 1) s / sqrt(n)`, with `s` the sample standard deviation (divisor
/// `n - 1`). It assumes the values (one per seed) are independent draws of a roughly normal
/// quantity. `None` for no values; for one value the interval is `None` (no spread to
/// estimate).
pub fn mean_ci95(values: &[f64]) -> Option<(f64, Option<(f64, f64)>)> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some((mean, None));
    }
    let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = t975(n - 1) * (var / n as f64).sqrt();
    Some((mean, Some((mean - half, mean + half))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_t_interval_of_four_known_values() {
        // 1.51, 1.60, 1.55, 1.69: mean 1.5875, s = 0.077621 (sum of squared deviations
        // 0.018075 / 3 = 0.006025), s / sqrt(4) = 0.038810, t(3) = 3.1824: half width 0.12351.
        let (m, ci) = mean_ci95(&[1.51, 1.60, 1.55, 1.69]).unwrap();
        let (lo, hi) = ci.unwrap();
        assert!((m - 1.5875).abs() < 1e-12, "{m}");
        assert!((lo - (1.5875 - 0.12351)).abs() < 1e-4, "{lo}");
        assert!((hi - (1.5875 + 0.12351)).abs() < 1e-4, "{hi}");
        assert_eq!(mean_ci95(&[2.0]), Some((2.0, None)));
        assert_eq!(mean_ci95(&[]), None);
        // Equal values: an interval of zero width.
        assert_eq!(mean_ci95(&[3.0; 5]), Some((3.0, Some((3.0, 3.0)))));
    }

    #[test]
    fn the_t_quantile_beyond_the_table_joins_it_and_tends_to_the_normal() {
        // The expansion at df = 30 agrees with the table's last entry, and at 60 and 120 with
        // the table values 2.0003 and 1.9799.
        assert!((t975(30) - 2.0423).abs() < 1e-9);
        assert!((t975(31) - 2.0395).abs() < 2e-4, "{}", t975(31));
        assert!((t975(60) - 2.0003).abs() < 2e-4, "{}", t975(60));
        assert!((t975(120) - 1.9799).abs() < 2e-4, "{}", t975(120));
        assert!(t975(100_000) > 1.95996 && t975(100_000) < 1.9601);
    }

    #[test]
    fn the_two_rules() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5, Rule::NearestRank), Some(50.0));
        assert_eq!(quantile(&v, 0.99, Rule::NearestRank), Some(99.0));
        assert_eq!(quantile(&v, 0.5, Rule::Rounded), Some(51.0));
        assert_eq!(quantile(&v, 0.9, Rule::Rounded), Some(90.0));
        assert_eq!(quantile(&v, 1.0, Rule::Rounded), Some(100.0));
        assert_eq!(quantile(&v, 0.0, Rule::NearestRank), Some(1.0));
        assert_eq!(quantile(&[], 0.5, Rule::Rounded), None);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5, Rule::Rounded), Some(2.0));
    }
}
