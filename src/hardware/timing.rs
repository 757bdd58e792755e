//! Cycle timing: the controller's tick periods and the host's answer times, as median and 99th
//! percentile.

use crate::stats::{Rule, quantile};
use serde::Serialize;
use std::collections::VecDeque;

/// Order statistics of a set of durations (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JitterStats {
    pub samples: usize,
    pub median: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    pub max: f64,
}

impl JitterStats {
    /// Statistics of `samples`; `None` if there are none.
    pub fn of(samples: impl IntoIterator<Item = f64>) -> Option<JitterStats> {
        let mut v: Vec<f64> = samples.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let rank = |p: f64| quantile(&v, p, Rule::NearestRank);
        Some(JitterStats {
            samples: v.len(),
            median: rank(0.5)?,
            p99: rank(0.99)?,
            max: v[v.len() - 1],
        })
    }
}

/// Timing of one side of the link.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimingReport {
    /// The nominal tick period (s).
    pub nominal_period: f64,
    /// Intervals between consecutive ticks (controller: tick starts; host: arrivals of feedback
    /// frames with consecutive tick numbers) (s).
    pub period: Option<JitterStats>,
    /// |interval - nominal period| (s).
    pub jitter: Option<JitterStats>,
    /// Host: time from receiving a feedback frame to sending its command. Controller: how late
    /// each tick started after its scheduled time (s).
    pub latency: Option<JitterStats>,
}

/// A bounded record of the latest samples.
#[derive(Debug, Clone)]
pub(crate) struct Samples {
    cap: usize,
    v: VecDeque<f64>,
}

impl Samples {
    pub(crate) fn new(cap: usize) -> Self {
        Samples {
            cap,
            v: VecDeque::with_capacity(cap.min(4096)),
        }
    }
    pub(crate) fn push(&mut self, x: f64) {
        if self.v.len() == self.cap {
            self.v.pop_front();
        }
        self.v.push_back(x);
    }
    pub(crate) fn clear(&mut self) {
        self.v.clear();
    }
    pub(crate) fn iter(&self) -> impl Iterator<Item = f64> + '_ {
        self.v.iter().copied()
    }
}

/// The last `SAMPLE_CAP` periods and latencies of one side.
#[derive(Debug, Clone)]
pub(crate) struct CycleTimer {
    pub(crate) nominal: f64,
    pub(crate) periods: Samples,
    pub(crate) latencies: Samples,
}

/// Samples kept per series (at 20 ms, about 5.5 minutes).
pub(crate) const SAMPLE_CAP: usize = 16_384;

impl CycleTimer {
    pub(crate) fn new(nominal: f64) -> Self {
        CycleTimer {
            nominal,
            periods: Samples::new(SAMPLE_CAP),
            latencies: Samples::new(SAMPLE_CAP),
        }
    }
    pub(crate) fn clear(&mut self) {
        self.periods.clear();
        self.latencies.clear();
    }
    pub(crate) fn report(&self) -> TimingReport {
        TimingReport {
            nominal_period: self.nominal,
            period: JitterStats::of(self.periods.iter()),
            jitter: JitterStats::of(self.periods.iter().map(|p| (p - self.nominal).abs())),
            latency: JitterStats::of(self.latencies.iter()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let s = JitterStats::of((1..=100).map(|i| i as f64)).unwrap();
        assert_eq!(
            (s.median, s.p99, s.max, s.samples),
            (50.0, 99.0, 100.0, 100)
        );
        assert!(JitterStats::of([]).is_none());
        assert_eq!(JitterStats::of([3.0]).unwrap().p99, 3.0);
    }
}
