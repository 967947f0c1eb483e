//! A one-line progress report on a terminal (step, simulated time, ETA,
//! particle-steps per second); silent when stderr is not a terminal.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

pub struct Progress {
    enabled: bool,
    start: Instant,
    last: Instant,
    particles: usize,
    printed: bool,
}

impl Progress {
    pub fn new(requested: bool, particles: usize) -> Progress {
        let now = Instant::now();
        Progress {
            enabled: requested && std::io::stderr().is_terminal(),
            start: now,
            last: now,
            particles,
            printed: false,
        }
    }

    pub fn update(&mut self, step: u64, time: f64, end_time: f64) {
        if !self.enabled || self.last.elapsed() < Duration::from_millis(500) {
            return;
        }
        self.last = Instant::now();
        let wall = self.start.elapsed().as_secs_f64();
        let frac = (time / end_time).clamp(1e-12, 1.0);
        let eta = wall * (1.0 - frac) / frac;
        let rate = self.particles as f64 * step as f64 / wall.max(1e-9);
        eprint!(
            "\rstep {step:>9}  t = {time:.4e} s ({:5.1} %)  ETA {}  {rate:.3e} particle-steps/s   ",
            100.0 * frac,
            format_eta(eta)
        );
        let _ = std::io::stderr().flush();
        self.printed = true;
    }

    pub fn finish(&mut self) {
        if self.printed {
            eprintln!();
        }
    }
}

fn format_eta(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{:02}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}
