//! Per-tick latency: from the moment a tick's observations start going out
//! (the world's step and their publication included) to the moment its last
//! action arrives (or its deadline passes).

use serde::Serialize;
use std::time::Duration;

#[derive(Debug, Default, Clone)]
pub struct TickTiming {
    latencies_ns: Vec<u64>,
    pub wall: Duration,
}

/// Summary figures of a run's tick latencies.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct TimingSummary {
    pub ticks: u64,
    pub ticks_per_s: f64,
    pub median_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

impl TickTiming {
    pub fn push(&mut self, d: Duration) {
        self.latencies_ns.push(d.as_nanos() as u64);
    }

    pub fn summary(&self) -> TimingSummary {
        let mut v = self.latencies_ns.clone();
        v.sort_unstable();
        let q = |p: f64| protocol::stats::quantile_sorted(&v, p).map_or(0.0, |ns| ns as f64 / 1000.0);
        let secs = self.wall.as_secs_f64();
        TimingSummary {
            ticks: v.len() as u64,
            ticks_per_s: if secs > 0.0 { v.len() as f64 / secs } else { 0.0 },
            median_us: q(0.5),
            p99_us: q(0.99),
            max_us: q(1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_sample() {
        let mut t = TickTiming::default();
        for us in 1..=100 {
            t.push(Duration::from_micros(us));
        }
        t.wall = Duration::from_secs(1);
        let s = t.summary();
        assert_eq!(s.ticks, 100);
        assert_eq!(s.median_us, 51.0);
        assert_eq!(s.p99_us, 99.0);
        assert_eq!(s.max_us, 100.0);
        assert_eq!(s.ticks_per_s, 100.0);
    }
}
