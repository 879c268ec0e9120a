//! Per-tick latency: from the moment a tick's observations start going out
//! (the world's step and their publication included) to the moment its last
//! action arrives (or its deadline passes).
//!
//! Latencies go into an HDR histogram (the maintained `hdrhistogram`
//! crate): three significant digits from 1 ns to an hour, so a session of
//! any length takes the same few kilobytes, and every percentile is within
//! 0.1 % of the exact one.

use hdrhistogram::Histogram;
use serde::Serialize;
use std::time::Duration;

/// The longest latency recorded as itself (longer ones count as this).
const MAX_NS: u64 = 3_600_000_000_000;

#[derive(Debug, Clone)]
pub struct TickTiming {
    latencies_ns: Histogram<u64>,
    pub wall: Duration,
}

impl Default for TickTiming {
    fn default() -> Self {
        let latencies_ns = match Histogram::new_with_bounds(1, MAX_NS, 3) {
            Ok(h) => h,
            Err(e) => unreachable!("fixed, valid bounds: {e}"),
        };
        Self { latencies_ns, wall: Duration::ZERO }
    }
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
        let ns = u64::try_from(d.as_nanos()).unwrap_or(MAX_NS).clamp(1, MAX_NS);
        self.latencies_ns.saturating_record(ns);
    }

    pub fn summary(&self) -> TimingSummary {
        let h = &self.latencies_ns;
        let ticks = h.len();
        let us = |ns: u64| if ticks == 0 { 0.0 } else { ns as f64 / 1000.0 };
        let secs = self.wall.as_secs_f64();
        TimingSummary {
            ticks,
            ticks_per_s: if secs > 0.0 { ticks as f64 / secs } else { 0.0 },
            median_us: us(h.value_at_quantile(0.5)),
            p99_us: us(h.value_at_quantile(0.99)),
            max_us: us(h.max()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_sample() {
        let mut t = TickTiming::default();
        assert_eq!(t.summary().median_us, 0.0, "no ticks, no latency");
        for us in 1..=100 {
            t.push(Duration::from_micros(us));
        }
        t.wall = Duration::from_secs(1);
        let s = t.summary();
        let near = |got: f64, want: f64| (got - want).abs() <= want * 1e-3;
        assert_eq!(s.ticks, 100);
        assert!(near(s.median_us, 50.0), "the 50th of 100: {}", s.median_us);
        assert!(near(s.p99_us, 99.0), "{}", s.p99_us);
        assert!(near(s.max_us, 100.0), "{}", s.max_us);
        assert_eq!(s.ticks_per_s, 100.0);
    }

    #[test]
    fn a_long_session_takes_no_more_memory_and_an_outlier_is_kept() {
        let mut t = TickTiming::default();
        for i in 0..1_000_000u64 {
            t.push(Duration::from_nanos(200_000 + i % 1000));
        }
        t.push(Duration::from_secs(7200));
        let s = t.summary();
        assert_eq!(s.ticks, 1_000_001);
        assert!((s.median_us - 200.5).abs() < 0.5, "{}", s.median_us);
        assert!(s.max_us >= 3.6e9 * 0.999, "an over-long tick counts as the longest: {}", s.max_us);
    }
}
