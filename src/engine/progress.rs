//! Progress reporting that fits where output goes: an animated indicatif bar (counts, rate,
//! ETA) when stderr is a terminal, and plain log lines every ~10 % or ~10 s otherwise (CI,
//! pipes, files), e.g. `simulate: 1200/2700 attempts (44 %), 310/s, eta 5 s`.
//! Colour is dropped when `NO_COLOR` is set. [`StageProgress`] is `Sync`, so rayon workers
//! share one bar and call [`StageProgress::inc`] concurrently.
//!
//! Units found done (taken from a cache, or finished by an interrupted run) count in the
//! position but not in the rate or the ETA, which measure this run's work; the total may be
//! revised while the bar runs ([`StageProgress::set_total`]) when the work is only estimated.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicU64, Ordering};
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
        let now = Instant::now();
        let tally = Arc::new(Tally {
            total: AtomicU64::new(total),
            resumed: AtomicU64::new(0),
            started: now,
        });
        let (bar, log) = match &self.mode {
            Mode::Silent => (ProgressBar::hidden(), None),
            Mode::Log(sink) => (ProgressBar::hidden(), Some(sink.clone())),
            Mode::Terminal { color } => {
                let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
                bar.set_style(terminal_style(*color, Arc::clone(&tally)));
                bar.set_prefix(label.to_owned());
                bar.set_message(unit.to_owned());
                (bar, None)
            }
        };
        bar.set_length(total);
        StageProgress {
            bar,
            label: label.to_owned(),
            unit: unit.to_owned(),
            tally,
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

/// The bar's rate and ETA come from [`Tally`] rather than indicatif's own estimate, which
/// would count units found done as this run's work.
fn terminal_style(color: bool, tally: Arc<Tally>) -> ProgressStyle {
    let template = if color {
        COLOR_TEMPLATE
    } else {
        PLAIN_TEMPLATE
    };
    let for_eta = Arc::clone(&tally);
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key(
            "rate",
            move |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{}/s", format_rate(tally.rate(state.pos())));
            },
        )
        .with_key(
            "eta",
            move |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{}", for_eta.eta(state.pos()));
            },
        )
        .progress_chars("=> ")
}

/// What the rate and ETA need, shared by the bar and its terminal style.
#[derive(Debug)]
struct Tally {
    total: AtomicU64,
    /// Units found done rather than computed in this run.
    resumed: AtomicU64,
    started: Instant,
}

impl Tally {
    fn counts(&self, position: u64) -> Counts {
        Counts {
            position,
            total: self.total.load(Ordering::Relaxed),
            resumed: self.resumed.load(Ordering::Relaxed),
        }
    }

    fn rate(&self, position: u64) -> f64 {
        self.counts(position).rate(self.started.elapsed())
    }

    fn eta(&self, position: u64) -> String {
        self.counts(position).eta(self.started.elapsed())
    }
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
    tally: Arc<Tally>,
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
        self.tally.resumed.store(done, Ordering::Relaxed);
        self.bar.set_position(done);
        self.bar.reset_eta();
        self.skip_logged_deciles();
    }

    /// Records `n` more units found done (read from a cache) rather than computed: they move
    /// the position, not the rate, and print no line of their own.
    pub fn inc_resumed(&self, n: u64) {
        self.tally.resumed.fetch_add(n, Ordering::Relaxed);
        self.bar.inc(n);
        self.skip_logged_deciles();
    }

    /// Revises the total, for work whose size is only estimated while it runs.
    pub fn set_total(&self, total: u64) {
        self.tally.total.store(total, Ordering::Relaxed);
        self.bar.set_length(total);
    }

    /// The current total.
    pub fn total(&self) -> u64 {
        self.tally.total.load(Ordering::Relaxed)
    }

    /// Units found done so far (see [`Self::inc_resumed`]).
    pub fn resumed(&self) -> u64 {
        self.tally.resumed.load(Ordering::Relaxed)
    }

    /// Marks the tenths reached so far as logged, so that units found done print no line.
    fn skip_logged_deciles(&self) {
        if let Some((_, state)) = &self.log
            && let Ok(mut state) = state.lock()
        {
            let decile = self.decile(self.bar.position());
            state.logged_decile = state.logged_decile.max(decile);
        }
    }

    fn decile(&self, position: u64) -> u64 {
        position
            .saturating_mul(10)
            .checked_div(self.total())
            .unwrap_or(0)
    }

    /// Records `n` more units done.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
        let Some((sink, state)) = &self.log else {
            return;
        };
        let position = self.bar.position();
        let total = self.total();
        if total == 0 || position >= total {
            return; // the final line comes from `finish`
        }
        let decile = self.decile(position);
        let Ok(mut state) = state.lock() else {
            return;
        };
        let now = Instant::now();
        if decile > state.logged_decile || now.duration_since(state.last_line) >= LOG_INTERVAL {
            state.logged_decile = state.logged_decile.max(decile);
            state.last_line = now;
            sink.line(&self.line(position, now.duration_since(self.tally.started)));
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

    /// Ends the bar; when `reused` units were read rather than computed (counted as resumed),
    /// the closing line names `source` and is printed in bar mode too, so a forced stage that
    /// reused work says so.
    pub fn finish_reusing(&self, reused: u64, source: &str) {
        // `abandon`, not `finish`: finish would jump the count to the total.
        self.bar.abandon();
        let counts = self.tally.counts(self.bar.position());
        let elapsed = self.tally.started.elapsed();
        let mut line = closing_line(&self.label, &self.unit, counts, elapsed);
        if reused > 0 {
            line += &format!(" ({source})");
        }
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
            self.tally.counts(position),
            elapsed,
        )
    }
}

/// The closing log line: how many units this run computed, how fast, and how many it found
/// done (`360 attempts from the cache` when it computed none).
pub fn closing_line(label: &str, unit: &str, counts: Counts, elapsed: Duration) -> String {
    let Counts {
        position,
        total,
        resumed,
    } = counts;
    if resumed >= position && position > 0 {
        return format!("{label}: {position} {unit} from the cache");
    }
    let from_cache = if resumed > 0 {
        format!(" ({resumed} from the cache)")
    } else {
        String::new()
    };
    if position > total {
        // The total was an estimate, passed: no "820/788".
        return format!(
            "{label}: {position} {unit} done in {} (estimated {total}), {}/s{from_cache}",
            format_duration(elapsed.as_secs_f64()),
            format_rate(counts.rate(elapsed)),
        );
    }
    format!(
        "{label}: {position}/{total} {unit} done in {}, {}/s{from_cache}",
        format_duration(elapsed.as_secs_f64()),
        format_rate(counts.rate(elapsed)),
    )
}

/// Where a bar stands: units done (including `resumed`, those found done rather than
/// computed) of `total`.
#[derive(Clone, Copy, Debug)]
pub struct Counts {
    pub position: u64,
    pub total: u64,
    pub resumed: u64,
}

impl Counts {
    /// This run's units per second (`position − resumed` over `elapsed`).
    pub fn rate(self, elapsed: Duration) -> f64 {
        rate(self.position.saturating_sub(self.resumed), elapsed)
    }

    /// The time the units still missing take at [`Self::rate`] (`?` before any was computed).
    pub fn eta(self, elapsed: Duration) -> String {
        let per_sec = self.rate(elapsed);
        if per_sec > 0.0 {
            format_duration(self.total.saturating_sub(self.position) as f64 / per_sec)
        } else {
            "?".to_owned()
        }
    }
}

/// `label: pos/total unit (pct %), rate/s, eta t` — the plain-text progress line. The rate
/// counts only this run's units (`position − resumed`).
pub fn progress_line(label: &str, unit: &str, counts: Counts, elapsed: Duration) -> String {
    let Counts {
        position, total, ..
    } = counts;
    let percent = position
        .saturating_mul(100)
        .checked_div(total)
        .unwrap_or(100);
    format!(
        "{label}: {position}/{total} {unit} ({percent} %), {}/s, eta {}",
        format_rate(counts.rate(elapsed)),
        counts.eta(elapsed)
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
