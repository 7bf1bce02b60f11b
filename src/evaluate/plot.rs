//! Line charts with error bars, as the paper's Figures 5–7 need them: one or more panels side
//! by side, one curve per series (mean ± sd at each x), horizontal and vertical reference
//! lines, and one legend shared by all panels below them. Rendered to SVG text and to PNG
//! bytes with the embedded font ([`super::fonts`]), so the same figure always gives the same
//! bytes and no file is written here.

use plotters::coord::Shift;
use plotters::element::{Circle, ErrorBar, PathElement, Text};
use plotters::prelude::*;
use plotters::series::{DashedLineSeries, LineSeries};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::fonts::{self, FAMILY};
use crate::stats::MeanSd;

/// A failure to draw a figure.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw figure `{figure}`: {message}")]
pub struct PlotError {
    pub figure: String,
    pub message: String,
}

/// One curve: a label for the legend and its points in x order.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, MeanSd)>,
    /// Error bars from these (low, high) per point instead of mean ± sd (e.g. a binomial
    /// confidence interval); empty: mean ± sd.
    pub intervals: Vec<(f64, f64)>,
}

impl Series {
    /// A curve with mean ± sd error bars.
    pub fn new(label: impl Into<String>, points: Vec<(f64, MeanSd)>) -> Series {
        Series {
            label: label.into(),
            points,
            intervals: Vec::new(),
        }
    }

    /// The error bar of point `index`: its interval, or mean ± sd.
    fn bar(&self, index: usize) -> (f64, f64) {
        let y = self.points[index].1;
        self.intervals
            .get(index)
            .copied()
            .unwrap_or((y.mean - y.sd, y.mean + y.sd))
    }
}

/// A reference line across a panel (horizontal at y, or vertical at x).
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    pub label: String,
    pub value: f64,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Draw x decreasing from left to right (e.g. groups remaining during elimination).
    pub x_reversed: bool,
    /// Tick labels on x are integers (one per whole number).
    pub x_integer: bool,
    pub series: Vec<Series>,
    pub horizontal: Vec<RefLine>,
    pub vertical: Vec<RefLine>,
}

/// A figure: a title and its panels. `stem` names its files (`figures/<stem>.svg`, `.png`).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub stem: String,
    pub title: String,
    pub panels: Vec<Panel>,
}

/// Colours of the series (matplotlib's "tab20" order: "tab10", then its light shades, so the
/// first ten are the most distinguishable in print and for most colour vision); a series keeps
/// its colour and marker in every panel of a figure.
const PALETTE: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(174, 199, 232),
    RGBColor(255, 187, 120),
    RGBColor(152, 223, 138),
    RGBColor(255, 152, 150),
    RGBColor(197, 176, 213),
    RGBColor(196, 156, 148),
    RGBColor(247, 182, 210),
    RGBColor(199, 199, 199),
    RGBColor(219, 219, 141),
    RGBColor(158, 218, 229),
];

/// Marker shapes; series `i` gets colour `i mod 20` and marker `(i + i / 20) mod 4`, so no two
/// of the first 80 series share both, and neighbours in the legend differ in both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
}

impl Marker {
    fn of(index: usize) -> Marker {
        [
            Marker::Circle,
            Marker::Square,
            Marker::Triangle,
            Marker::Diamond,
        ][(index + index / PALETTE.len()) % 4]
    }

    /// Draws the marker at `at` (any coordinate system) on `area`.
    fn draw<DB: DrawingBackend, CT: CoordTranslate>(
        self,
        area: &DrawingArea<DB, CT>,
        at: CT::From,
        colour: RGBColor,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        CT::From: Clone + 'static,
    {
        let style = colour.filled();
        match self {
            Marker::Circle => area.draw(&Circle::new(at, 4, style)),
            Marker::Square => {
                area.draw(&(EmptyElement::at(at) + Rectangle::new([(-4, -4), (4, 4)], style)))
            }
            Marker::Triangle => area.draw(&TriangleMarker::new(at, 6, style)),
            Marker::Diamond => area.draw(
                &(EmptyElement::at(at)
                    + Polygon::new(vec![(0, -6), (6, 0), (0, 6), (-6, 0)], style)),
            ),
        }
    }
}
const REFERENCE_COLOUR: RGBColor = RGBColor(40, 40, 40);

const PANEL_WIDTH: u32 = 720;
const PANEL_HEIGHT: u32 = 560;
const TITLE_HEIGHT: u32 = 56;
const LEGEND_ROW_HEIGHT: u32 = 30;
const LEGEND_COLUMNS: usize = 3;
const TITLE_SIZE: f64 = 28.0;
const PANEL_TITLE_SIZE: f64 = 22.0;
const LABEL_SIZE: f64 = 19.0;
const TICK_SIZE: f64 = 16.0;
const LEGEND_SIZE: f64 = 17.0;

impl Figure {
    /// Width and height in pixels (SVG user units).
    pub fn size(&self) -> (u32, u32) {
        let panels = self.panels.len().max(1) as u32;
        let rows = self.legend_entries().len().div_ceil(self.legend_columns()) as u32;
        (
            PANEL_WIDTH * panels,
            TITLE_HEIGHT + PANEL_HEIGHT + 16 + rows * LEGEND_ROW_HEIGHT,
        )
    }

    /// As many legend columns (at most [`LEGEND_COLUMNS`]) as the longest label allows.
    fn legend_columns(&self) -> usize {
        let width = PANEL_WIDTH * self.panels.len().max(1) as u32;
        // DejaVu Sans averages about 0.6 em per character; 46 px of sample, 30 px of gap.
        let widest = self
            .legend_entries()
            .iter()
            .map(|e| e.label.chars().count() as f64 * LEGEND_SIZE * 0.6 + 76.0)
            .fold(1.0, f64::max);
        ((f64::from(width) - 80.0) / widest)
            .floor()
            .clamp(1.0, LEGEND_COLUMNS as f64) as usize
    }

    /// Legend entries in first-appearance order: series (with their colour index) and
    /// reference lines.
    fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut entries: Vec<LegendEntry> = Vec::new();
        for panel in &self.panels {
            for series in &panel.series {
                if !entries
                    .iter()
                    .any(|e| e.label == series.label && !e.reference)
                {
                    let colour = entries.iter().filter(|e| !e.reference).count();
                    entries.push(LegendEntry {
                        label: series.label.clone(),
                        colour,
                        reference: false,
                    });
                }
            }
        }
        for panel in &self.panels {
            for line in panel.horizontal.iter().chain(&panel.vertical) {
                if !entries.iter().any(|e| e.label == line.label && e.reference) {
                    entries.push(LegendEntry {
                        label: line.label.clone(),
                        colour: 0,
                        reference: true,
                    });
                }
            }
        }
        entries
    }

    /// The colour and marker of series `label`.
    fn style_of(&self, label: &str) -> (RGBColor, Marker) {
        let index = self
            .legend_entries()
            .iter()
            .find(|e| !e.reference && e.label == label)
            .map_or(0, |e| e.colour);
        (PALETTE[index % PALETTE.len()], Marker::of(index))
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        self.prepare()?;
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, self.size()).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(|e| self.error(e))?;
        }
        Ok(text)
    }

    /// The figure as PNG bytes (8-bit RGB).
    pub fn to_png(&self) -> Result<Vec<u8>, PlotError> {
        self.prepare()?;
        let (width, height) = self.size();
        let mut pixels = vec![0u8; width as usize * height as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(|e| self.error(e))?;
        }
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Default);
        let mut writer = encoder.write_header().map_err(|e| self.error(e))?;
        writer
            .write_image_data(&pixels)
            .map_err(|e| self.error(e))?;
        writer.finish().map_err(|e| self.error(e))?;
        Ok(bytes)
    }

    fn prepare(&self) -> Result<(), PlotError> {
        fonts::ensure_registered().map_err(|e| self.error(e))
    }

    fn error(&self, error: impl std::fmt::Display) -> PlotError {
        PlotError {
            figure: self.stem.clone(),
            message: error.to_string(),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(|e| self.error(e))?;
        let (width, height) = self.size();
        let (title, rest) = root.split_vertically(TITLE_HEIGHT);
        title
            .draw(&Text::new(
                self.title.clone(),
                (width as i32 / 2, TITLE_HEIGHT as i32 / 2),
                font(TITLE_SIZE).pos(Pos::new(HPos::Center, VPos::Center)),
            ))
            .map_err(|e| self.error(e))?;
        let (plots, legend) = rest.split_vertically(PANEL_HEIGHT);
        let columns = plots.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&columns) {
            self.draw_panel(panel, area)?;
        }
        self.draw_legend(&legend, width, height - TITLE_HEIGHT - PANEL_HEIGHT)
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        panel: &Panel,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let (x_range, y_range) = panel.ranges();
        let sign = if panel.x_reversed { -1.0 } else { 1.0 };
        let (x_low, x_high) = if panel.x_reversed {
            (-x_range.1, -x_range.0)
        } else {
            x_range
        };
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, font(PANEL_TITLE_SIZE))
            .margin(14)
            .x_label_area_size(58)
            .y_label_area_size(78)
            .build_cartesian_2d(x_low..x_high, y_range.0..y_range.1)
            .map_err(|e| self.error(e))?;
        let x_decimals = tick_decimals(x_range.1 - x_range.0);
        let x_format = |x: &f64| {
            let shown = sign * *x;
            if panel.x_integer {
                format!("{}", shown.round() as i64)
            } else {
                format!("{shown:.x_decimals$}")
            }
        };
        let y_decimals = tick_decimals(y_range.1 - y_range.0);
        let y_format = |y: &f64| format!("{y:.y_decimals$}");
        let x_ticks = if panel.x_integer {
            ((x_range.1 - x_range.0).round() as usize + 1).min(20)
        } else {
            10
        };
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .axis_desc_style(font(LABEL_SIZE))
            .label_style(font(TICK_SIZE))
            .x_labels(x_ticks)
            .y_labels(8)
            .x_label_formatter(&x_format)
            .y_label_formatter(&y_format)
            .max_light_lines(4)
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| self.error(e))?;

        let reference = ShapeStyle::from(REFERENCE_COLOUR).stroke_width(2);
        for line in &panel.horizontal {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x_low, line.value), (x_high, line.value)],
                    10,
                    6,
                    reference,
                ))
                .map_err(|e| self.error(e))?;
        }
        for line in &panel.vertical {
            chart
                .draw_series(DashedLineSeries::new(
                    [
                        (sign * line.value, y_range.0),
                        (sign * line.value, y_range.1),
                    ],
                    4,
                    5,
                    ShapeStyle::from(RGBColor(120, 120, 120)).stroke_width(2),
                ))
                .map_err(|e| self.error(e))?;
        }

        // Curves are dodged sideways a little so that error bars at the same x stay apart.
        let dodge = (x_range.1 - x_range.0) * 0.006;
        let centre = (panel.series.len() as f64 - 1.0) / 2.0;
        for (index, series) in panel.series.iter().enumerate() {
            let (colour, marker) = self.style_of(&series.label);
            let shift = (index as f64 - centre) * dodge;
            let points: Vec<(f64, MeanSd)> = series
                .points
                .iter()
                .map(|(x, y)| (sign * (*x + shift), *y))
                .collect();
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|(x, y)| (*x, y.mean)),
                    ShapeStyle::from(colour).stroke_width(2),
                ))
                .map_err(|e| self.error(e))?;
            let bars: Vec<(f64, f64, f64, f64)> = (0..points.len())
                .map(|i| {
                    let (low, high) = series.bar(i);
                    (points[i].0, low, points[i].1.mean, high)
                })
                .filter(|(_, low, _, high)| high > low)
                .collect();
            chart
                .draw_series(bars.iter().map(|&(x, low, mean, high)| {
                    ErrorBar::new_vertical(
                        x,
                        low,
                        mean,
                        high,
                        ShapeStyle::from(colour).stroke_width(2),
                        8,
                    )
                }))
                .map_err(|e| self.error(e))?;
            let area = chart.plotting_area();
            for (x, y) in &points {
                marker
                    .draw(area, (*x, y.mean), colour)
                    .map_err(|e| self.error(e))?;
            }
        }
        Ok(())
    }

    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        width: u32,
        _height: u32,
    ) -> Result<(), PlotError> {
        let entries = self.legend_entries();
        let columns = self.legend_columns();
        let column_width = (width as i32 - 80) / columns as i32;
        for (index, entry) in entries.iter().enumerate() {
            let x = 40 + (index % columns) as i32 * column_width;
            let y = 8
                + (index / columns) as i32 * LEGEND_ROW_HEIGHT as i32
                + LEGEND_ROW_HEIGHT as i32 / 2;
            let sample = [(x, y), (x + 36, y)];
            if entry.reference {
                area.draw(&PathElement::new(
                    sample,
                    ShapeStyle::from(REFERENCE_COLOUR).stroke_width(2),
                ))
                .map_err(|e| self.error(e))?;
            } else {
                let colour = PALETTE[entry.colour % PALETTE.len()];
                area.draw(&PathElement::new(
                    sample,
                    ShapeStyle::from(colour).stroke_width(2),
                ))
                .map_err(|e| self.error(e))?;
                Marker::of(entry.colour)
                    .draw(area, (x + 18, y), colour)
                    .map_err(|e| self.error(e))?;
            }
            area.draw(&Text::new(
                entry.label.clone(),
                (x + 46, y),
                font(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(|e| self.error(e))?;
        }
        Ok(())
    }
}

struct LegendEntry {
    label: String,
    colour: usize,
    reference: bool,
}

impl Panel {
    /// Data ranges with a margin: x spans the points (± half a step for integer axes), y the
    /// error bars and reference lines.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let (mut x_min, mut x_max) = min_max(xs.chain(self.vertical.iter().map(|l| l.value)));
        let x_margin = if self.x_integer {
            0.5
        } else {
            ((x_max - x_min) * 0.04).max(1e-3)
        };
        x_min -= x_margin;
        x_max += x_margin;
        let ys = self.series.iter().flat_map(|s| {
            (0..s.points.len()).flat_map(|i| {
                let (low, high) = s.bar(i);
                [low, high]
            })
        });
        let (y_min, y_max) = min_max(ys.chain(self.horizontal.iter().map(|l| l.value)));
        let span = (y_max - y_min).max(0.02);
        ((x_min, x_max), (y_min - span * 0.08, y_max + span * 0.08))
    }
}

/// Decimals that tell apart ticks about a fifth of `span` apart.
fn tick_decimals(span: f64) -> usize {
    let step = span / 5.0;
    if step <= 0.0 || !step.is_finite() {
        return 0;
    }
    (-step.log10().floor()).max(0.0) as usize
}

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (low, high) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if low.is_finite() {
        (low, high)
    } else {
        (0.0, 1.0)
    }
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font()).color(&BLACK)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(x: f64, mean: f64, sd: f64) -> (f64, MeanSd) {
        (x, MeanSd { mean, sd, n: 3 })
    }

    fn figure() -> Figure {
        let panel = |title: &str| Panel {
            title: title.into(),
            x_label: "Noise level (%)".into(),
            y_label: "Accuracy (%)".into(),
            x_reversed: false,
            x_integer: false,
            series: vec![
                Series::new("a", vec![point(0.0, 95.0, 0.5), point(10.0, 90.0, 1.0)]),
                Series::new("b", vec![point(0.0, 93.0, 0.5), point(10.0, 80.0, 2.0)]),
            ],
            horizontal: vec![RefLine {
                label: "always predict failure".into(),
                value: 76.0,
            }],
            vertical: vec![],
        };
        Figure {
            stem: "test".into(),
            title: "Test figure".into(),
            panels: vec![panel("left"), panel("right")],
        }
    }

    #[test]
    fn svg_has_the_titles_labels_and_legend() {
        let svg = figure().to_svg().unwrap();
        for text in [
            "Test figure",
            "left",
            "right",
            "Noise level (%)",
            "Accuracy (%)",
            "always predict failure",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert!(svg.contains("sans-serif"));
    }

    #[test]
    fn png_is_deterministic_and_has_text_pixels() {
        let first = figure().to_png().unwrap();
        assert_eq!(first, figure().to_png().unwrap());
        let decoder = png::Decoder::new(first.as_slice());
        let mut reader = decoder.read_info().unwrap();
        let mut pixels = vec![0; reader.output_buffer_size()];
        reader.next_frame(&mut pixels).unwrap();
        assert_eq!((reader.info().width, reader.info().height), figure().size());
        // The title band must contain dark (text) pixels: fonts rendered without the system.
        let width = figure().size().0 as usize;
        let title_band = &pixels[..width * 3 * TITLE_HEIGHT as usize];
        assert!(
            title_band
                .chunks(3)
                .filter(|p| p.iter().all(|c| *c < 100))
                .count()
                > 100
        );
    }

    #[test]
    fn tick_decimals_follow_the_span() {
        assert_eq!(tick_decimals(30.0), 0);
        assert_eq!(tick_decimals(8.0), 0);
        assert_eq!(tick_decimals(3.0), 1);
        assert_eq!(tick_decimals(0.07), 2);
    }

    #[test]
    fn twenty_five_series_differ_in_colour_or_marker_and_neighbours_in_both() {
        let styles: Vec<(usize, Marker)> = (0..25)
            .map(|i| (i % PALETTE.len(), Marker::of(i)))
            .collect();
        for (i, a) in styles.iter().enumerate() {
            for b in &styles[i + 1..] {
                assert_ne!(a, b);
            }
        }
        // The paper run's Figure 6 has 11 series: all of distinct colours.
        assert_eq!(Marker::of(10), Marker::Triangle);
        assert_ne!(PALETTE[0], PALETTE[10]);
        for i in 0..24 {
            assert_ne!(Marker::of(i), Marker::of(i + 1));
        }
    }

    #[test]
    fn intervals_replace_the_sd_bars_and_widen_the_axis() {
        let mut series = Series::new("a", vec![point(0.0, 70.0, 5.0)]);
        assert_eq!(series.bar(0), (65.0, 75.0));
        series.intervals = vec![(59.0, 79.0)];
        assert_eq!(series.bar(0), (59.0, 79.0));
        let panel = Panel {
            series: vec![series],
            ..figure().panels[0].clone()
        };
        let (_, (low, high)) = panel.ranges();
        assert!(low < 59.0 && high > 79.0);
    }

    #[test]
    fn series_keep_their_colour_across_panels() {
        let figure = figure();
        assert_eq!(figure.style_of("b"), (PALETTE[1], Marker::Square));
        let entries = figure.legend_entries();
        assert_eq!(entries.len(), 3);
        assert!(entries[2].reference);
    }
}
