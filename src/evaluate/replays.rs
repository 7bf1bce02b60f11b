//! The report's replay section: how often our simulation, started from the measured start
//! poses (the simulate stage's `replays.parquet`), gives the outcome the real grasp had, beside
//! the reference simulator's replay of the same trials.

use serde::Serialize;

use super::table::{Cell, Column, Table};
use crate::simulate::replay::ReplayOutcome;

/// Agreement counts for summary.json.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplaySummary {
    pub replayed: usize,
    pub real_successes: usize,
    pub simulated_successes: usize,
    /// Replays whose simulated outcome is the real one.
    pub agree_with_real: usize,
    /// Trials the reference simulator replayed too, and how many of its outcomes are the real one.
    pub reference_compared: usize,
    pub reference_agree_with_real: usize,
    /// Replays where the open hand had to back off to clear the object.
    pub backed_off: usize,
}

impl ReplaySummary {
    pub fn of(outcomes: &[&ReplayOutcome]) -> ReplaySummary {
        let count = |f: &dyn Fn(&ReplayOutcome) -> bool| outcomes.iter().filter(|o| f(o)).count();
        ReplaySummary {
            replayed: outcomes.len(),
            real_successes: count(&|o| o.real_success),
            simulated_successes: count(&|o| o.success),
            agree_with_real: count(&|o| o.success == o.real_success),
            reference_compared: count(&|o| o.reference_success.is_some()),
            reference_agree_with_real: count(&|o| o.reference_success == Some(o.real_success)),
            backed_off: count(&|o| o.back_off > 0.0),
        }
    }
}

fn fraction(part: usize, whole: usize) -> Cell {
    if whole == 0 {
        Cell::Empty
    } else {
        Cell::text(format!(
            "{part} / {whole} ({:.0} %)",
            100.0 * part as f64 / whole as f64
        ))
    }
}

fn row(label: String, s: &ReplaySummary) -> Vec<Cell> {
    vec![
        Cell::text(label),
        Cell::Integer(s.replayed as u64),
        Cell::Integer(s.real_successes as u64),
        Cell::Integer(s.simulated_successes as u64),
        fraction(s.agree_with_real, s.replayed),
        fraction(s.reference_agree_with_real, s.reference_compared),
        Cell::Integer(s.backed_off as u64),
    ]
}

/// The replay table (per shape and size, in the file's order of first appearance, then all) and
/// the summary of all rows.
pub fn replay_table(outcomes: &[ReplayOutcome], closing_speed: f64) -> (Table, ReplaySummary) {
    let mut objects = Vec::new();
    for o in outcomes {
        if !objects.contains(&(o.shape, o.size)) {
            objects.push((o.shape, o.size));
        }
    }
    let mut rows: Vec<Vec<Cell>> = objects
        .iter()
        .map(|&(shape, size)| {
            let of: Vec<&ReplayOutcome> = outcomes
                .iter()
                .filter(|o| (o.shape, o.size) == (shape, size))
                .collect();
            row(
                format!("{} {}", size.name(), shape.name()),
                &ReplaySummary::of(&of),
            )
        })
        .collect();
    let all = ReplaySummary::of(&outcomes.iter().collect::<Vec<_>>());
    rows.push(row("all".to_owned(), &all));
    let table = Table {
        stem: "replays".into(),
        title: "Replaying the measured start poses in our simulation".into(),
        note: format!(
            "Each row of `[simulate.replay] dataset` kept by its filter: our object placed where the grasp found it relative to the open palm (obj_pos.x, obj_pos.y; standing on the table), the hand in the row's orientation without tilt, every finger closing at {closing_speed} rad/s, then the design's protocol (save after the measured motion, grasp completion, lift to the success height). *Agrees* counts replays whose simulated outcome is the real one; the reference simulator's column compares its replay of the same trial (rows of `reference_filter`, matched by shape, size and trial) with the real outcome. *Backed off*: replays where the measured pose put the open hand inside our object, so the hand started just clear of it. Per-row results: `replays.parquet` beside this report (a run's Parquet files are not committed). Always predicting success would agree on {} of {}.",
            all.real_successes, all.replayed
        ),
        columns: vec![
            Column::new("Object", "object"),
            Column::new("Replayed", "replayed"),
            Column::new("Real successes", "real_successes"),
            Column::new("Our successes", "simulated_successes"),
            Column::new("Ours agrees with real", "agree_with_real"),
            Column::new("Reference simulator agrees", "reference_agree_with_real"),
            Column::new("Backed off", "backed_off"),
        ],
        rows,
    };
    (table, all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocabulary::{Shape, Size};

    fn outcome(shape: Shape, real: bool, ours: bool, reference: Option<bool>) -> ReplayOutcome {
        ReplayOutcome {
            shape,
            size: Size::Large,
            real_success: real,
            reference_success: reference,
            success: ours,
            back_off: if ours { 0.0 } else { 0.002 },
        }
    }

    #[test]
    fn agreement_is_counted_per_object_and_overall() {
        let outcomes = [
            outcome(Shape::Box, true, true, Some(true)),
            outcome(Shape::Box, false, true, Some(false)),
            outcome(Shape::Vase, true, false, None),
            outcome(Shape::Vase, false, false, Some(true)),
        ];
        let (table, all) = replay_table(&outcomes, 0.3);
        assert_eq!(
            all,
            ReplaySummary {
                replayed: 4,
                real_successes: 2,
                simulated_successes: 2,
                agree_with_real: 2,
                reference_compared: 3,
                reference_agree_with_real: 2,
                backed_off: 2,
            }
        );
        assert_eq!(table.rows.len(), 3);
        assert_eq!(table.rows[0][0], Cell::text("large box"));
        assert_eq!(table.rows[0][4], Cell::text("1 / 2 (50 %)"));
        assert_eq!(table.rows[1][5], Cell::text("0 / 1 (0 %)"));
        assert_eq!(table.rows[2][4], Cell::text("2 / 4 (50 %)"));
    }
}
