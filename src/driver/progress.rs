//! The progress report of `rocksph run`: on a terminal a progress bar
//! (indicatif) over the predicted total steps ([`super::eta::predict`]), with the
//! phase (to the strain or time cap before the peak; the stress as a fraction of
//! the peak and the post-peak stop it heads for after it), the ETA and the rate
//! in particle-steps/s; when stderr is not a terminal (a log file, a pipe), one
//! plain line every [`PLAIN_EVERY_SECONDS`] s ([`PLAIN_EVERY_ENV`] changes it; 0
//! turns the lines off).

use super::eta::{Phase, Prediction};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Seconds between the plain progress lines when stderr is not a terminal.
pub const PLAIN_EVERY_SECONDS: f64 = 10.0;
/// The environment variable that sets the seconds between plain progress lines
/// (a number ≥ 0; 0: none).
pub const PLAIN_EVERY_ENV: &str = "ROCKSPH_PROGRESS_SECONDS";

/// How often the bar's message (phase, ETA, rate) is refreshed.
const BAR_MESSAGE_EVERY: Duration = Duration::from_millis(250);

enum Output {
    Off,
    Bar(ProgressBar),
    Plain(Duration),
}

pub struct Progress {
    out: Output,
    /// Wall clock and step at the start of this session of the run.
    start: (Instant, u64),
    last: Instant,
    particles: usize,
}

/// The seconds between plain lines: [`PLAIN_EVERY_ENV`] if set to a number ≥ 0,
/// else [`PLAIN_EVERY_SECONDS`].
fn plain_every() -> f64 {
    match std::env::var(PLAIN_EVERY_ENV) {
        Ok(v) => match v.trim().parse::<f64>() {
            Ok(s) if s.is_finite() && s >= 0.0 => s,
            _ => {
                eprintln!(
                    "warning: {PLAIN_EVERY_ENV}={v:?} is not a number of seconds >= 0; using {PLAIN_EVERY_SECONDS}"
                );
                PLAIN_EVERY_SECONDS
            }
        },
        Err(_) => PLAIN_EVERY_SECONDS,
    }
}

impl Progress {
    /// A progress report for a run of `particles` particles that starts (or
    /// resumes) at step `step`; silent unless `requested`.
    pub fn new(requested: bool, particles: usize, step: u64) -> Progress {
        let now = Instant::now();
        let out = if !requested {
            Output::Off
        } else if std::io::stderr().is_terminal() {
            let style = ProgressStyle::with_template("{bar:30} {pos}/{len} steps, {wide_msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            let bar = ProgressBar::new(1).with_style(style);
            bar.set_position(step);
            Output::Bar(bar)
        } else {
            match plain_every() {
                s if s > 0.0 => Output::Plain(Duration::from_secs_f64(s)),
                _ => Output::Off,
            }
        };
        Progress {
            out,
            start: (now, step),
            last: now,
            particles,
        }
    }

    /// Report step `step` at simulated time `time` (s) with the run's predicted
    /// length `p`.
    pub fn update(&mut self, step: u64, time: f64, p: &Prediction) {
        let every = match &self.out {
            Output::Off => return,
            Output::Bar(bar) => {
                bar.set_length(p.total_steps);
                bar.set_position(step);
                BAR_MESSAGE_EVERY
            }
            Output::Plain(every) => *every,
        };
        if self.last.elapsed() < every {
            return;
        }
        self.last = Instant::now();
        let wall = self.start.0.elapsed().as_secs_f64();
        let done = step.saturating_sub(self.start.1);
        let per_step = (done > 0).then(|| wall / done as f64);
        let rate = self.particles as f64 * done as f64 / wall.max(1e-9);
        let text = describe(step, time, p, per_step, rate);
        match &self.out {
            Output::Bar(bar) => bar.set_message(text),
            Output::Plain(_) => eprintln!(
                "progress: step {step} of ~{} ({:.0} %), {text}",
                p.total_steps,
                100.0 * step as f64 / p.total_steps.max(1) as f64
            ),
            Output::Off => {}
        }
    }

    /// Leave the bar on the terminal as it ends.
    pub fn finish(&mut self) {
        if let Output::Bar(bar) = &self.out {
            bar.abandon();
        }
    }
}

/// The progress text after the step counts: simulated time, phase, ETA (from
/// the wall time per step `per_step`, s, when known) and the rate.
pub fn describe(step: u64, time: f64, p: &Prediction, per_step: Option<f64>, rate: f64) -> String {
    let left = p.total_steps.saturating_sub(step) as f64;
    let eta = per_step.map_or("--:--:--".to_string(), |s| format_eta(s * left));
    let (phase, eta) = match p.phase {
        Phase::ToCap {
            stop_time,
            by,
            may_stop_sooner,
        } => (
            format!("to the {by} at {stop_time:.3e} s"),
            // With a post-peak stop in force the run may end sooner.
            format!("ETA {}{eta}", if may_stop_sooner { "≤ " } else { "" }),
        ),
        Phase::AfterPeak { fraction, target } => (
            format!("past the peak: stress {fraction:.2} of it, stops at {target}"),
            format!("ETA {eta}"),
        ),
    };
    format!("t = {time:.3e} s, {phase}, {eta}, {rate:.3e} particle-steps/s")
}

fn format_eta(s: f64) -> String {
    let s = if s.is_finite() { s.max(0.0) as u64 } else { 0 };
    format!("{:02}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}
