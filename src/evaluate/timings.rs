//! The report's wall-time table: per stage, what it took in the run that wrote the report and
//! what its stored result cost to compute from nothing, with a total of each, from the stages'
//! run records.
//!
//! The two differ for a stage taken from the store (it took nothing in this run) and for a
//! simulate run that assembled cached attempts: the record of the run that re-assembled them
//! in 31 s still says what the attempts took when they were simulated (see
//! [`crate::simulate::tally`]), so the table never passes off the quick run as the cost.

use std::time::Instant;

use super::table::{Cell, Column, Table};
use crate::engine::{EngineError, StageContext, StageId, StageRecord};
use crate::simulate::tally::Cost;

/// One line of the table: a label, this run's seconds (`None`: taken from the store), the
/// seconds from scratch and when the stored result was finished.
struct Line {
    label: String,
    this_run: Option<f64>,
    from_scratch: f64,
    finished_at: String,
}

impl Line {
    fn cells(&self) -> Vec<Cell> {
        vec![
            Cell::text(&self.label),
            Cell::text(self.this_run.map_or("cached".to_owned(), seconds)),
            Cell::text(seconds(self.from_scratch)),
            Cell::text(&self.finished_at),
        ]
    }
}

fn seconds(value: f64) -> String {
    format!("{value:.2}")
}

/// The wall time of every earlier stage, from its record, and of the evaluate stage until the
/// table is made (`started` is when it began).
pub fn timings(ctx: &StageContext, started: Instant) -> anyhow::Result<Table> {
    let mut records = Vec::new();
    for stage in StageId::ALL.into_iter().filter(|s| *s < StageId::Evaluate) {
        let record = match ctx.input_record(stage) {
            Err(EngineError::NotAnInput { .. }) => continue,
            read => read?,
        };
        if let Some(record) = record {
            records.push((record, ctx.input_cached(stage)));
        }
    }
    Ok(timings_table(&records, started.elapsed().as_secs_f64()))
}

/// The table from `records` (each with whether this run took it from the store) and the
/// evaluate stage's seconds so far.
fn timings_table(records: &[(StageRecord, bool)], evaluate_s: f64) -> Table {
    let mut rows = Vec::new();
    let (mut this_run, mut from_scratch) = (0.0, 0.0);
    let mut stage_line = |line: Line, rows: &mut Vec<Vec<Cell>>| {
        this_run += line.this_run.unwrap_or(0.0);
        from_scratch += line.from_scratch;
        rows.push(line.cells());
    };
    for (record, cached) in records {
        let line = Line {
            label: record.stage.name().to_owned(),
            this_run: (!cached).then_some(record.wall_time_s),
            from_scratch: record.from_scratch_s(),
            finished_at: record.finished_at.clone(),
        };
        stage_line(line, &mut rows);
        // Parts of the stage's time, not added to the totals.
        let parts = [extra_seeds_part(record), attempts_part(record)];
        for mut part in parts.into_iter().flatten() {
            if *cached {
                part.this_run = None;
            }
            rows.push(part.cells());
        }
    }
    stage_line(
        Line {
            label: "evaluate (until this report)".to_owned(),
            this_run: Some(evaluate_s),
            from_scratch: evaluate_s,
            finished_at: "–".to_owned(),
        },
        &mut rows,
    );
    rows.push(vec![
        Cell::text("total"),
        Cell::text(seconds(this_run)),
        Cell::text(seconds(from_scratch)),
        Cell::text("–"),
    ]);
    Table {
        stem: "timings".into(),
        title: "Wall time per stage".into(),
        note: "This run: what each stage took in the run that wrote this report (`cached`: taken \
               from the store, no time). From scratch: what its stored result costs computed \
               from nothing, from its run record: the wall time of the run that computed it, \
               plus, for simulate, what the cached attempts it reused took when they were \
               simulated (each moment of simulating shared among the attempt pieces running \
               then). Rows starting `of which` are parts of the stage above, not in the totals."
            .into(),
        columns: vec![
            Column::new("Stage", "stage"),
            Column::new("This run (s)", "this_run_s"),
            Column::new("From scratch (s)", "from_scratch_s"),
            Column::new("Finished (UTC)", "finished_at"),
        ],
        rows,
    }
}

/// The part of the select stage's time that its extra search seeds took (the survival study),
/// when it ran more than one.
fn extra_seeds_part(record: &StageRecord) -> Option<Line> {
    let extra = record.extra.as_ref()?;
    let seeds = extra.get("search_seeds")?.as_u64()?;
    let seconds = extra.get("extra_seeds_seconds")?.as_f64()?;
    (record.stage == StageId::Select && seeds > 1).then(|| Line {
        label: if seeds == 2 {
            "select: of which search seed 1 (survival study)".to_owned()
        } else {
            format!(
                "select: of which search seeds 1–{} (survival study)",
                seeds - 1
            )
        },
        this_run: Some(seconds),
        from_scratch: seconds,
        finished_at: "–".to_owned(),
    })
}

/// The simulate stage's attempts: how many, how many came from the cache, how fast they went
/// (per second of simulating, and per thread) and their steps.
fn attempts_part(record: &StageRecord) -> Option<Line> {
    let cost = record.extra.as_ref()?.get("cost")?;
    let part =
        |name: &str| -> Option<Cost> { serde_json::from_value(cost.get(name)?.clone()).ok() };
    let (simulated, reused) = (part("simulated")?, part("reused")?);
    let all = simulated.plus(reused);
    let timed = all.attempts.saturating_sub(all.untimed) as f64;
    let rate = |seconds: f64| {
        if seconds > 0.0 {
            format!("{:.2}/s", timed / seconds)
        } else {
            "–".to_owned()
        }
    };
    let mut label = format!(
        "simulate: of which simulating {} attempts ({} this run, {} from the cache): {}, {} per \
         thread",
        all.attempts,
        simulated.attempts,
        reused.attempts,
        rate(all.wall_s),
        rate(all.thread_s),
    );
    if all.attempts > 0 {
        label += &format!(
            ", {:.0} steps per attempt",
            all.steps as f64 / all.attempts as f64
        );
    }
    if all.untimed > 0 {
        label += &format!(
            "; {} cached by an older graspx without their time (not in the seconds)",
            all.untimed
        );
    }
    Some(Line {
        label,
        this_run: Some(simulated.wall_s),
        from_scratch: all.wall_s,
        finished_at: "–".to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Key;
    use serde_json::json;

    fn record(
        stage: StageId,
        wall: f64,
        from_scratch: f64,
        extra: serde_json::Value,
    ) -> StageRecord {
        StageRecord {
            stage,
            key: Key::from_bytes([0; 32]),
            code_version: 1,
            inputs: Default::default(),
            parameters: json!({}),
            rows: Default::default(),
            artifacts: Default::default(),
            extra: Some(extra),
            wall_time_s: wall,
            from_scratch: Some(from_scratch),
            graspx_version: "0".into(),
            finished_at: "2025-01-01T00:00:00Z".into(),
            served_from: None,
        }
    }

    #[test]
    fn cached_stages_cost_nothing_now_and_keep_their_cost_from_scratch() {
        let cost = |attempts, wall_s, thread_s| Cost {
            attempts,
            steps: attempts * 1000,
            thread_s,
            wall_s,
            untimed: 0,
        };
        let simulate = record(
            StageId::Simulate,
            31.5,
            3331.5,
            json!({ "cost": { "simulated": cost(10, 100.0, 200.0), "reused": cost(90, 3200.0, 6400.0) } }),
        );
        let extract = record(StageId::Extract, 20.0, 20.0, json!({}));
        let table = timings_table(&[(simulate, false), (extract, true)], 5.0);
        let text = table.to_markdown();
        let row = |label: &str| {
            table
                .rows
                .iter()
                .find(|r| r[0].markdown().starts_with(label))
                .map(|r| r.iter().map(Cell::markdown).collect::<Vec<_>>())
                .unwrap_or_else(|| panic!("no row {label}: {text}"))
        };
        assert_eq!(row("simulate")[1..3], ["31.50", "3331.50"]);
        assert_eq!(row("extract")[1..3], ["cached", "20.00"]);
        assert_eq!(row("total")[1..3], ["36.50", "3356.50"], "{text}");
        let attempts = row("simulate: of which");
        assert_eq!(attempts[1..3], ["100.00", "3300.00"]);
        assert!(
            attempts[0].contains("100 attempts (10 this run, 90 from the cache): 0.03/s, 0.02/s per thread, 1000 steps per attempt"),
            "{}",
            attempts[0]
        );
    }

    #[test]
    fn an_older_record_counts_its_wall_time_from_scratch() {
        let mut old = record(StageId::Noise, 12.0, 0.0, json!({}));
        old.from_scratch = None;
        let table = timings_table(&[(old, true)], 1.0);
        assert_eq!(table.rows[0][2].markdown(), "12.00");
        assert_eq!(table.rows.last().unwrap()[2].markdown(), "13.00");
    }
}
