//! Natural and recorded success rates, from `episodes.parquet`: every simulated attempt keeps
//! its `recorded` flag (the class balance's verdict), so the natural rate is over all
//! attempts and the recorded rate over the data set. One table by orientation, shape and
//! size (with each shape's share of the analysis rows), one per configuration.

use std::collections::BTreeMap;

use serde::Serialize;

use super::table::{Cell, Column, Format, Table};
use crate::engine::{Table as Frame, TableError};
use crate::vocabulary::{Orientation, Shape, Size};

/// One simulated attempt, as the rates need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attempt {
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
    pub recorded: bool,
    /// Recorded and stable: an analysis row.
    pub analysed: bool,
    pub success: bool,
    /// At the saved state: a finger link touches the object (MuJoCo contacts).
    pub touching: bool,
    /// At the saved state: a distal link is within the near-contact distance of the object.
    pub near: bool,
}

/// Reads the attempts of `episodes.parquet`; a saved state is near when a distal link is within
/// `near_contact_distance` (m, the manifest's `[simulate]` value) of the object.
pub fn read_attempts(
    table: &Frame<'_>,
    near_contact_distance: f64,
) -> Result<Vec<Attempt>, TableError> {
    let (shape, size) = (table.strings("shape")?, table.strings("size")?);
    let orientation = table.strings("orientation")?;
    let success = table.bools(crate::dataset::measured::LABEL_COLUMN)?;
    let unstable = table.bools("unstable")?;
    let recorded = table.bools("recorded")?;
    let finger_contacts = table.u32s("closed.finger_contacts")?;
    let distal_gap = table.f64s("closed.distal_gap")?;
    (0..table.rows())
        .map(|row| {
            let recorded = recorded.get(row)?;
            Ok(Attempt {
                shape: shape.parse(row)?,
                size: size.parse(row)?,
                orientation: orientation.parse(row)?,
                recorded,
                analysed: recorded && !unstable.get(row)?,
                success: success.get(row)?,
                touching: finger_contacts.get(row)? > 0,
                near: distal_gap.get(row)? < near_contact_distance,
            })
        })
        .collect()
}

/// The counts `summary.json` keeps.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SimulatedCounts {
    /// Every attempt simulated, recorded or not.
    pub simulated: usize,
    pub recorded: usize,
    /// Successes among every simulated attempt.
    pub natural_success_rate: f64,
    /// Of the analysis rows' saved states: the share with a finger touching the object, and
    /// with a distal link within 5 cm of it (the paper's "near" and "not yet grasping").
    pub touching_fraction: f64,
    pub near_fraction: f64,
}

#[derive(Default)]
struct Tally {
    attempts: usize,
    successes: usize,
    recorded: usize,
    recorded_successes: usize,
    analysed: usize,
}

impl Tally {
    fn add(&mut self, attempt: &Attempt) {
        self.attempts += 1;
        self.successes += usize::from(attempt.success);
        if attempt.recorded {
            self.recorded += 1;
            self.recorded_successes += usize::from(attempt.success);
        }
        self.analysed += usize::from(attempt.analysed);
    }

    fn cells(&self, analysed_total: usize) -> Vec<Cell> {
        let rate = |k: usize, n: usize| {
            if n == 0 {
                Cell::Empty
            } else {
                Cell::Number(k as f64 / n as f64, Format::Percent)
            }
        };
        vec![
            Cell::Integer(self.attempts as u64),
            Cell::Integer(self.successes as u64),
            rate(self.successes, self.attempts),
            Cell::Integer(self.recorded as u64),
            rate(self.recorded_successes, self.recorded),
            Cell::Integer(self.analysed as u64),
            rate(self.analysed, analysed_total),
        ]
    }
}

fn count_columns() -> Vec<Column> {
    vec![
        Column::new("Attempts", "attempts"),
        Column::new("Successes", "successes"),
        Column::new("Natural success rate", "natural_success_rate"),
        Column::new("Recorded", "recorded"),
        Column::new("Recorded success rate", "recorded_success_rate"),
        Column::new("Analysis rows", "analysed"),
        Column::new("Share of the analysis rows", "share_of_analysed"),
    ]
}

/// `success_rates` (all, by orientation, shape and size) and `success_rates_by_configuration`,
/// and the counts for `summary.json`.
pub fn success_rate_tables(attempts: &[Attempt]) -> (Table, Table, SimulatedCounts) {
    let analysed_total = attempts.iter().filter(|a| a.analysed).count();
    let mut all = Tally::default();
    let mut by_orientation: BTreeMap<Orientation, Tally> = BTreeMap::new();
    let mut by_shape: BTreeMap<Shape, Tally> = BTreeMap::new();
    let mut by_size: BTreeMap<Size, Tally> = BTreeMap::new();
    // Orientation None: the whole (shape, size) file, which the class balance fills.
    let mut by_configuration: BTreeMap<(Shape, Size, Option<Orientation>), Tally> = BTreeMap::new();
    for attempt in attempts {
        all.add(attempt);
        by_orientation
            .entry(attempt.orientation)
            .or_default()
            .add(attempt);
        by_shape.entry(attempt.shape).or_default().add(attempt);
        by_size.entry(attempt.size).or_default().add(attempt);
        for orientation in [None, Some(attempt.orientation)] {
            by_configuration
                .entry((attempt.shape, attempt.size, orientation))
                .or_default()
                .add(attempt);
        }
    }
    let row = |grouping: &str, value: &str, tally: &Tally| {
        let mut cells = vec![Cell::text(grouping), Cell::text(value)];
        cells.extend(tally.cells(analysed_total));
        cells
    };
    let mut rows = vec![row("all", "all", &all)];
    rows.extend(
        by_orientation
            .iter()
            .map(|(o, t)| row("orientation", o.name(), t)),
    );
    rows.extend(by_shape.iter().map(|(s, t)| row("shape", s.name(), t)));
    rows.extend(by_size.iter().map(|(s, t)| row("size", s.name(), t)));
    let mut columns = vec![
        Column::new("Grouping", "grouping"),
        Column::new("Value", "value"),
    ];
    columns.extend(count_columns());
    let overview = Table {
        stem: "success_rates".into(),
        title: "Success rates: natural (every simulated attempt) and recorded (the class balance's data set)".into(),
        note: "From episodes.parquet, which keeps every simulated attempt with its `recorded` flag. Analysis rows are the recorded attempts whose simulation stayed stable; the share is of all analysis rows. Per (shape, size, orientation): tables/success_rates_by_configuration.md.".into(),
        columns,
        rows,
    };
    let mut columns = vec![
        Column::new("Shape", "shape"),
        Column::new("Size", "size"),
        Column::new("Orientation", "orientation"),
    ];
    columns.extend(count_columns());
    let configurations = Table {
        stem: "success_rates_by_configuration".into(),
        title: "Success rates per configuration".into(),
        note: "As tables/success_rates.md, per (shape, size) file (orientation `all`: the unit the class balance fills) and per (shape, size, orientation).".into(),
        columns,
        rows: by_configuration
            .iter()
            .map(|((shape, size, orientation), tally)| {
                let mut cells = vec![
                    Cell::text(shape.name()),
                    Cell::text(size.name()),
                    Cell::text(orientation.map_or("all", Orientation::name)),
                ];
                cells.extend(tally.cells(analysed_total));
                cells
            })
            .collect(),
    };
    let analysed_share = |keep: fn(&Attempt) -> bool| {
        attempts.iter().filter(|a| a.analysed && keep(a)).count() as f64
            / analysed_total.max(1) as f64
    };
    let counts = SimulatedCounts {
        simulated: all.attempts,
        recorded: all.recorded,
        natural_success_rate: all.successes as f64 / all.attempts.max(1) as f64,
        touching_fraction: analysed_share(|a| a.touching),
        near_fraction: analysed_share(|a| a.near),
    };
    (overview, configurations, counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_natural_over_all_and_recorded_over_the_data_set() {
        let attempt = |shape, success, recorded| Attempt {
            shape,
            size: Size::Large,
            orientation: Orientation::Normal,
            recorded,
            analysed: recorded,
            success,
            touching: success,
            near: shape == Shape::Box,
        };
        let attempts = [
            attempt(Shape::Box, true, true),
            attempt(Shape::Box, false, false),
            attempt(Shape::Box, false, false),
            attempt(Shape::Box, false, true),
            attempt(Shape::RoundedBowl, false, true),
        ];
        let (overview, configurations, counts) = success_rate_tables(&attempts);
        assert_eq!(
            counts,
            SimulatedCounts {
                simulated: 5,
                recorded: 3,
                natural_success_rate: 0.2,
                // Of the 3 analysis rows: one success (touching), two boxes (near).
                touching_fraction: 1.0 / 3.0,
                near_fraction: 2.0 / 3.0,
            }
        );
        let csv = overview.to_csv();
        assert!(
            csv.contains("\nall,all,5,1,0.2,3,0.3333333333333333,3,1\n"),
            "{csv}"
        );
        assert!(
            csv.contains("\nshape,box,4,1,0.25,2,0.5,2,0.6666666666666666\n"),
            "{csv}"
        );
        assert!(
            csv.contains("\nshape,rounded_bowl,1,0,0,1,0,1,0.3333333333333333\n"),
            "{csv}"
        );
        // Each file once whole, once per orientation.
        let csv = configurations.to_csv();
        assert_eq!(configurations.rows.len(), 4, "{csv}");
        assert!(csv.contains("\nbox,large,all,4,1,0.25,"), "{csv}");
    }
}
