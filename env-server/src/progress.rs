//! Progress output for long runs: one line rewritten in place on a
//! terminal, plain periodic lines otherwise (logs, CI, the launcher's pipe).

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

#[derive(Debug)]
pub struct Progress {
    label: String,
    total: u64,
    tty: bool,
    started: Instant,
    last: Instant,
    every: Duration,
    drawn: bool,
}

impl Progress {
    pub fn new(label: impl Into<String>, total: u64) -> Self {
        let tty = std::io::stderr().is_terminal();
        let now = Instant::now();
        Self {
            label: label.into(),
            total,
            tty,
            started: now,
            last: now,
            every: if tty { Duration::from_millis(100) } else { Duration::from_secs(2) },
            drawn: false,
        }
    }

    /// Reports `done` of `total`, with `detail`; throttled.
    pub fn update(&mut self, done: u64, detail: &str) {
        let now = Instant::now();
        if done < self.total && now.duration_since(self.last) < self.every {
            return;
        }
        self.last = now;
        let secs = now.duration_since(self.started).as_secs_f64();
        let line = format!("{}: {done}/{} episodes, {secs:.1} s, {detail}", self.label, self.total);
        // One write per line, so lines of other processes sharing the
        // terminal never land inside it.
        let text = if self.tty {
            self.drawn = true;
            format!("\r\x1b[2K{line}")
        } else {
            format!("{line}\n")
        };
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(text.as_bytes());
        let _ = err.flush();
    }

    /// Ends the in-place line so the next output starts on its own line.
    pub fn finish(&mut self) {
        if self.tty && self.drawn {
            eprintln!();
            self.drawn = false;
        }
    }
}
