//! Order statistics: the one quantile function of the crate.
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

#[cfg(test)]
mod tests {
    use super::*;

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
