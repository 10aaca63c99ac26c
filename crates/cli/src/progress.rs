//! Progress on stderr: an indicatif bar with ETA on a terminal, plain lines every 10 % otherwise.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// A thread-safe progress reporter over `total` units of work.
#[derive(Debug)]
pub struct Progress {
    bar: Option<ProgressBar>,
    name: String,
    total: u64,
    done: AtomicU64,
    last_decile: AtomicU64,
    start: Instant,
}

impl Progress {
    /// A reporter named `name`; `quiet` prints nothing.
    pub fn new(name: &str, total: u64, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(total);
            if let Ok(style) =
                ProgressStyle::with_template("{msg:20} [{bar:40}] {pos}/{len} chunks, eta {eta}")
            {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_message(name.to_string());
            b
        });
        Self {
            bar,
            name: if quiet { String::new() } else { name.into() },
            total: total.max(1),
            done: AtomicU64::new(0),
            last_decile: AtomicU64::new(0),
            start: Instant::now(),
        }
    }

    /// Adds `n` finished units.
    pub fn add(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        if let Some(b) = &self.bar {
            b.set_position(done);
            return;
        }
        if self.name.is_empty() {
            return;
        }
        let decile = done * 10 / self.total;
        if self.last_decile.fetch_max(decile, Ordering::Relaxed) < decile {
            let t = self.start.elapsed().as_secs_f64();
            let eta = t * (self.total.saturating_sub(done)) as f64 / done.max(1) as f64;
            eprintln!(
                "{}: {}% ({done}/{}) after {t:.1} s, eta {eta:.0} s",
                self.name,
                decile * 10,
                self.total
            );
        }
    }

    /// Ends the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
