//! Progress of long work — sweeps, sessions, reports — with an ETA.
//!
//! On a terminal it is an `indicatif` bar redrawn in place; anywhere else
//! (a log file, CI, the launcher's pipe) the bar is hidden and the same
//! figures are printed as one plain line every `every` (and at the end), so
//! logs stay readable and never fill with redraws. One [`Progress`] may be
//! shared by many threads (it is a handle, cloned cheaply).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Debug, Clone)]
pub struct Progress {
    bar: ProgressBar,
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    label: String,
    unit: &'static str,
    tty: bool,
    every: Duration,
    last_line: Mutex<Instant>,
}

/// `1h 02m`, `3m 07s`, `12s`: a duration as people read an ETA.
pub fn human(d: Duration) -> String {
    let s = d.as_secs();
    match s {
        0..=59 => format!("{s}s"),
        60..=3599 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, (s % 3600) / 60),
    }
}

impl Progress {
    /// Progress over `total` `unit`s (e.g. "episodes"), labelled `label`.
    pub fn new(label: impl Into<String>, total: u64, unit: &'static str) -> Self {
        Self::with_target(label, total, unit, std::io::stderr().is_terminal(), Duration::from_secs(10))
    }

    /// As [`Progress::new`], choosing the form: a bar (`tty`) or a plain
    /// line at most every `every`.
    pub fn with_target(label: impl Into<String>, total: u64, unit: &'static str, tty: bool, every: Duration) -> Self {
        let label = label.into();
        let bar = if tty {
            let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            let template = format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed}}, ETA {{eta}} {{msg}}");
            if let Ok(style) = ProgressStyle::with_template(&template) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_prefix(label.clone());
            b
        } else {
            ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden())
        };
        Self { bar, inner: Arc::new(Inner { label, unit, tty, every, last_line: Mutex::new(Instant::now()) }) }
    }

    /// `n` more units done.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
        self.maybe_line(false);
    }

    /// Sets how many units are done.
    pub fn set(&self, done: u64) {
        self.bar.set_position(done);
        self.maybe_line(false);
    }

    /// A short note shown after the figures (e.g. the latest measure).
    pub fn set_message(&self, msg: impl Into<String>) {
        self.bar.set_message(msg.into());
    }

    /// Prints `line` above the bar (or as a plain line).
    pub fn println(&self, line: impl AsRef<str>) {
        if self.inner.tty {
            self.bar.println(line.as_ref());
        } else {
            tracing::info!(event = "note", "{}", line.as_ref());
        }
    }

    /// The figures as one line: `label: 120/400 episodes (30 %), 12s, ETA 28s, msg`.
    pub fn line(&self) -> String {
        let (pos, len) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let pct = if len == 0 { 100.0 } else { 100.0 * pos as f64 / len as f64 };
        let eta = if pos == 0 { "?".to_string() } else { human(self.bar.eta()) };
        let msg = self.bar.message();
        let msg = if msg.is_empty() { String::new() } else { format!(", {msg}") };
        format!(
            "{}: {pos}/{len} {} ({pct:.0} %), {}, ETA {eta}{msg}",
            self.inner.label,
            self.inner.unit,
            human(self.bar.elapsed())
        )
    }

    fn maybe_line(&self, force: bool) {
        if self.inner.tty {
            return;
        }
        let Ok(mut last) = self.inner.last_line.lock() else { return };
        if force || last.elapsed() >= self.inner.every {
            *last = Instant::now();
            let (done, total) = (self.bar.position(), self.bar.length().unwrap_or(0));
            tracing::info!(event = "progress", label = %self.inner.label, done, total, "{}", self.line());
        }
    }

    /// Ends the bar (leaving its last state on screen) or prints the last line.
    pub fn finish(&self) {
        if self.inner.tty {
            self.bar.abandon();
        } else {
            self.maybe_line(true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_people_say_them() {
        assert_eq!(human(Duration::from_secs(12)), "12s");
        assert_eq!(human(Duration::from_secs(187)), "3m 07s");
        assert_eq!(human(Duration::from_secs(3720)), "1h 02m");
    }

    #[test]
    fn the_plain_line_carries_the_figures() {
        let p = Progress::with_target("sweep", 400, "episodes", false, Duration::from_secs(3600));
        p.set(120);
        p.set_message("3/10 runs");
        let line = p.line();
        assert!(line.starts_with("sweep: 120/400 episodes (30 %), "), "{line}");
        assert!(line.contains("ETA ") && line.ends_with(", 3/10 runs"), "{line}");
    }
}
