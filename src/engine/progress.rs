//! Progress reporting that fits where output goes: an animated indicatif bar (counts, rate,
//! ETA) when stderr is a terminal, and plain log lines every ~10 % or ~10 s otherwise (CI,
//! pipes, files), e.g. `simulate: 1200/2700 attempts (44 %), 310/s, eta 5 s`.
//! Colour is dropped when `NO_COLOR` is set. [`StageProgress`] is `Sync`, so rayon workers
//! share one bar and call [`StageProgress::inc`] concurrently.

use std::io::{IsTerminal, Write};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};

/// Longest silence between two plain log lines while work advances.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

/// Makes progress bars and note lines for one run, in the mode chosen at construction.
#[derive(Clone, Debug)]
pub struct ProgressFactory {
    mode: Mode,
}

#[derive(Clone, Debug)]
enum Mode {
    Silent,
    Terminal { color: bool },
    Log(LogSink),
}

#[derive(Clone, Debug)]
enum LogSink {
    Stderr,
    Buffer(Arc<Mutex<Vec<u8>>>),
}

impl LogSink {
    fn line(&self, text: &str) {
        match self {
            // A closed stderr must not abort the computation it reports on.
            LogSink::Stderr => {
                let _ = writeln!(std::io::stderr(), "{text}");
            }
            LogSink::Buffer(buffer) => {
                if let Ok(mut bytes) = buffer.lock() {
                    bytes.extend_from_slice(text.as_bytes());
                    bytes.push(b'\n');
                }
            }
        }
    }
}

/// Lines captured by [`ProgressFactory::capture`].
#[derive(Clone, Debug)]
pub struct CapturedLines(Arc<Mutex<Vec<u8>>>);

impl CapturedLines {
    pub fn text(&self) -> String {
        self.0
            .lock()
            .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
            .unwrap_or_default()
    }
}

impl ProgressFactory {
    /// Bars if stderr is a terminal (and `TERM` is not `dumb`), plain lines otherwise.
    pub fn from_env() -> ProgressFactory {
        let dumb = std::env::var("TERM").is_ok_and(|t| t == "dumb");
        let mode = if std::io::stderr().is_terminal() && !dumb {
            let color = std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
            Mode::Terminal { color }
        } else {
            Mode::Log(LogSink::Stderr)
        };
        ProgressFactory { mode }
    }

    /// Reports nothing (counting still works).
    pub fn silent() -> ProgressFactory {
        ProgressFactory { mode: Mode::Silent }
    }

    /// Plain log lines on stderr, whatever stderr is.
    pub fn log_lines() -> ProgressFactory {
        ProgressFactory {
            mode: Mode::Log(LogSink::Stderr),
        }
    }

    /// Plain log lines into memory, for tests and for embedding the log in a report.
    pub fn capture() -> (ProgressFactory, CapturedLines) {
        let buffer = Arc::new(Mutex::new(Vec::new()));
        let factory = ProgressFactory {
            mode: Mode::Log(LogSink::Buffer(Arc::clone(&buffer))),
        };
        (factory, CapturedLines(buffer))
    }

    /// A bar for `total` units of work (`unit` is a plural noun, e.g. "attempts").
    pub fn bar(&self, label: &str, unit: &str, total: u64) -> StageProgress {
        let (bar, log) = match &self.mode {
            Mode::Silent => (ProgressBar::hidden(), None),
            Mode::Log(sink) => (ProgressBar::hidden(), Some(sink.clone())),
            Mode::Terminal { color } => {
                let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
                bar.set_style(terminal_style(*color));
                bar.set_prefix(label.to_owned());
                bar.set_message(unit.to_owned());
                (bar, None)
            }
        };
        bar.set_length(total);
        let now = Instant::now();
        StageProgress {
            bar,
            label: label.to_owned(),
            unit: unit.to_owned(),
            total,
            resumed: 0,
            started: now,
            log: log.map(|sink| {
                (
                    sink,
                    Mutex::new(LogState {
                        logged_decile: 0,
                        last_line: now,
                    }),
                )
            }),
        }
    }

    /// A one-line message (e.g. "extract: cached"), shown in every mode but silent.
    pub fn note(&self, text: &str) {
        match &self.mode {
            Mode::Silent => {}
            Mode::Terminal { .. } => LogSink::Stderr.line(text),
            Mode::Log(sink) => sink.line(text),
        }
    }
}

const COLOR_TEMPLATE: &str =
    "{prefix:.cyan.bold} [{bar:30.green/white}] {pos}/{len} {msg} ({percent} %), {rate}, eta {eta}";
const PLAIN_TEMPLATE: &str =
    "{prefix} [{bar:30}] {pos}/{len} {msg} ({percent} %), {rate}, eta {eta}";

fn terminal_style(color: bool) -> ProgressStyle {
    let template = if color {
        COLOR_TEMPLATE
    } else {
        PLAIN_TEMPLATE
    };
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key(
            "rate",
            |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{}/s", format_rate(state.per_sec()));
            },
        )
        .progress_chars("=> ")
}

struct LogState {
    logged_decile: u64,
    last_line: Instant,
}

/// Progress of one unit of work; cheap to `inc` from many threads.
#[derive(Debug)]
pub struct StageProgress {
    bar: ProgressBar,
    label: String,
    unit: String,
    total: u64,
    /// Units done before this run (a resumed stage): counted, but not in the rate or ETA.
    resumed: u64,
    started: Instant,
    log: Option<(LogSink, Mutex<LogState>)>,
}

impl std::fmt::Debug for LogState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogState")
            .field("logged_decile", &self.logged_decile)
            .finish()
    }
}

impl StageProgress {
    /// Starts the count at `done` units finished by an earlier, interrupted run, so that the
    /// rate and the ETA reflect only this run's work. Call before the first [`Self::inc`].
    pub fn resume_from(&mut self, done: u64) {
        self.resumed = done;
        self.bar.set_position(done);
        self.bar.reset_eta();
        if let Some((_, state)) = &self.log
            && let Ok(mut state) = state.lock()
        {
            state.logged_decile = done.saturating_mul(10).checked_div(self.total).unwrap_or(0);
        }
    }

    /// Records `n` more units done.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
        let Some((sink, state)) = &self.log else {
            return;
        };
        let position = self.bar.position();
        if self.total == 0 || position >= self.total {
            return; // the final line comes from `finish`
        }
        let decile = position.saturating_mul(10) / self.total;
        let Ok(mut state) = state.lock() else {
            return;
        };
        let now = Instant::now();
        if decile > state.logged_decile || now.duration_since(state.last_line) >= LOG_INTERVAL {
            state.logged_decile = state.logged_decile.max(decile);
            state.last_line = now;
            sink.line(&self.line(position, now.duration_since(self.started)));
        }
    }

    /// Units done so far.
    pub fn position(&self) -> u64 {
        self.bar.position()
    }

    /// A message that does not garble the bar.
    pub fn println(&self, text: &str) {
        match &self.log {
            Some((sink, _)) => sink.line(text),
            None => self.bar.println(text),
        }
    }

    /// Ends the bar; in log mode prints the closing line with the total time.
    pub fn finish(&self) {
        self.finish_reusing(0, "");
    }

    /// Ends the bar, saying that `reused` further units were not computed but read (from
    /// `source`, e.g. a cache): the closing line then counts them apart from the work done and
    /// is printed in bar mode too, so a forced stage that reused work says so.
    pub fn finish_reusing(&self, reused: u64, source: &str) {
        // `abandon`, not `finish`: finish would jump the count to the total.
        self.bar.abandon();
        let elapsed = self.started.elapsed();
        let position = self.bar.position();
        let line = if reused > 0 {
            format!(
                "{}: {position} {} computed in {}, {reused} reused {source}",
                self.label,
                self.unit,
                format_duration(elapsed.as_secs_f64()),
            )
        } else if position > self.total {
            // The total was an estimate, passed: no "820/788".
            format!(
                "{}: {position} {} done in {} (estimated {}), {}/s",
                self.label,
                self.unit,
                format_duration(elapsed.as_secs_f64()),
                self.total,
                format_rate(rate(position.saturating_sub(self.resumed), elapsed)),
            )
        } else {
            format!(
                "{}: {position}/{} {} done in {}, {}/s",
                self.label,
                self.total,
                self.unit,
                format_duration(elapsed.as_secs_f64()),
                format_rate(rate(position.saturating_sub(self.resumed), elapsed)),
            )
        };
        match &self.log {
            Some((sink, _)) => sink.line(&line),
            None if reused > 0 => self.bar.println(&line),
            None => {}
        }
    }

    fn line(&self, position: u64, elapsed: Duration) -> String {
        progress_line(
            &self.label,
            &self.unit,
            Counts {
                position,
                total: self.total,
                resumed: self.resumed,
            },
            elapsed,
        )
    }
}

/// Where a bar stands: units done (including `resumed`, those an earlier run finished) of
/// `total`.
#[derive(Clone, Copy, Debug)]
pub struct Counts {
    pub position: u64,
    pub total: u64,
    pub resumed: u64,
}

/// `label: pos/total unit (pct %), rate/s, eta t` — the plain-text progress line. The rate
/// counts only this run's units (`position − resumed`).
pub fn progress_line(label: &str, unit: &str, counts: Counts, elapsed: Duration) -> String {
    let Counts {
        position,
        total,
        resumed,
    } = counts;
    let percent = position
        .saturating_mul(100)
        .checked_div(total)
        .unwrap_or(100);
    let per_sec = rate(position.saturating_sub(resumed), elapsed);
    let eta = if per_sec > 0.0 {
        format_duration(total.saturating_sub(position) as f64 / per_sec)
    } else {
        "?".to_owned()
    };
    format!(
        "{label}: {position}/{total} {unit} ({percent} %), {}/s, eta {eta}",
        format_rate(per_sec)
    )
}

fn rate(position: u64, elapsed: Duration) -> f64 {
    let seconds = elapsed.as_secs_f64();
    if seconds > 0.0 {
        position as f64 / seconds
    } else {
        0.0
    }
}

fn format_rate(per_sec: f64) -> String {
    if per_sec >= 100.0 {
        format!("{per_sec:.0}")
    } else {
        format!("{per_sec:.1}")
    }
}

fn format_duration(seconds: f64) -> String {
    let whole = seconds.round() as u64;
    match whole {
        0..=59 if seconds < 10.0 => format!("{seconds:.1} s"),
        0..=59 => format!("{whole} s"),
        60..=3599 => format!("{} min {} s", whole / 60, whole % 60),
        _ => format!("{} h {} min", whole / 3600, whole % 3600 / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_line_has_counts_percent_rate_and_eta() {
        let counts = |position, total, resumed| Counts {
            position,
            total,
            resumed,
        };
        let line = progress_line(
            "simulate",
            "attempts",
            counts(1200, 2700, 0),
            Duration::from_secs(4),
        );
        assert_eq!(
            line,
            "simulate: 1200/2700 attempts (44 %), 300/s, eta 5.0 s"
        );
        let stalled = progress_line("extract", "episodes", counts(0, 10, 0), Duration::ZERO);
        assert_eq!(stalled, "extract: 0/10 episodes (0 %), 0.0/s, eta ?");
    }

    #[test]
    fn a_resumed_bar_rates_only_this_runs_work() {
        let line = progress_line(
            "simulate",
            "attempts",
            Counts {
                position: 1500,
                total: 2700,
                resumed: 1200,
            },
            Duration::from_secs(10),
        );
        assert_eq!(
            line,
            "simulate: 1500/2700 attempts (55 %), 30.0/s, eta 40 s"
        );
        let (factory, lines) = ProgressFactory::capture();
        let mut bar = factory.bar("simulate", "attempts", 100);
        bar.resume_from(60);
        for _ in 0..40 {
            bar.inc(1);
        }
        bar.finish();
        let text = lines.text();
        assert_eq!(bar.position(), 100);
        assert_eq!(
            text.lines().filter(|l| l.contains("eta")).count(),
            3,
            "one line per new tenth (70, 80, 90 %), none for the resumed ones: {text}"
        );
    }

    #[test]
    fn durations_read_naturally() {
        assert_eq!(format_duration(3.25), "3.2 s");
        assert_eq!(format_duration(42.0), "42 s");
        assert_eq!(format_duration(200.0), "3 min 20 s");
        assert_eq!(format_duration(7300.0), "2 h 1 min");
    }

    #[test]
    fn log_mode_prints_every_tenth_and_a_closing_line() {
        let (factory, lines) = ProgressFactory::capture();
        let bar = factory.bar("simulate", "attempts", 1000);
        for _ in 0..1000 {
            bar.inc(1);
        }
        bar.finish();
        let text = lines.text();
        let progress_lines = text.lines().filter(|l| l.contains("eta")).count();
        assert_eq!(progress_lines, 9, "{text}");
        let last = text.lines().last().unwrap();
        assert!(
            last.starts_with("simulate: 1000/1000 attempts done in"),
            "{last}"
        );
        assert_eq!(bar.position(), 1000);
    }

    #[test]
    fn concurrent_increments_from_rayon_are_all_counted() {
        use rayon::prelude::*;
        let (factory, lines) = ProgressFactory::capture();
        let bar = factory.bar("extract", "episodes", 5000);
        (0..5000).into_par_iter().for_each(|_| bar.inc(1));
        assert_eq!(bar.position(), 5000);
        assert!(lines.text().lines().count() <= 9);
    }

    #[test]
    fn terminal_templates_are_valid() {
        for template in [COLOR_TEMPLATE, PLAIN_TEMPLATE] {
            assert!(ProgressStyle::with_template(template).is_ok(), "{template}");
        }
    }

    #[test]
    fn silent_mode_counts_without_output() {
        let bar = ProgressFactory::silent().bar("noise", "trees", 5);
        bar.inc(3);
        bar.finish();
        assert_eq!(bar.position(), 3);
    }
}
