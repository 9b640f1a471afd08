//! Figures and reports of analyses and comparisons, one file per output. Figures are SVG drawn
//! with `plotters`; write them with [`crate::io::command_line::write_atomically`].

mod comparison;
pub mod figures;
mod friction;
mod grading_plot;
mod json;
pub mod markdown;
mod rose;
pub mod scaling;
pub mod statics;

pub use comparison::{comparison_files, write_comparison};
pub use friction::{friction_svg, FRICTION_FIGURE};
pub use grading_plot::{grading_plot_svg, GradingPlotOptions, GradingSeries};
pub use json::report_json;
pub use markdown::report_markdown;
pub use rose::{rose_svg, RoseOptions, RoseSeries};
pub use scaling::{write_scaling, SCALING_FILES};

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::CoordTranslate;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::{Color, DrawingBackend, WHITE};
use plotters::style::RGBColor;

/// Series colours shared by the figures, so one strategy has one colour in every figure of a
/// report: a muted blue, a brick red, then green and purple.
pub(crate) const PALETTE: [RGBColor; 4] = [
    RGBColor(52, 101, 164),
    RGBColor(204, 85, 51),
    RGBColor(78, 154, 6),
    RGBColor(117, 80, 123),
];

/// [`PALETTE`] as SVG colour strings, for the packing renderer's outlines.
pub(crate) const PALETTE_HEX: [&str; 4] = ["#3465a4", "#cc5533", "#4e9a06", "#75507b"];

/// The message of the one way drawing to an in-memory SVG can fail.
pub(crate) const SVG_INFALLIBLE: &str =
    "drawing into an in-memory SVG string with plotters' naive font layout does not fail";

/// The smallest font size a figure asks plotters for: its SVG backend writes 0.806 of the size
/// it is given, so 15 is 12.1 px, the least that reads at a page's width (about 900 px, which
/// every figure is sized for).
pub(crate) const TEXT_SIZE: u32 = 15;

/// The legend box of every figure: white, thin grey border, [`TEXT_SIZE`] labels, at `position`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", TEXT_SIZE))
        .draw()
}

/// `n` and its noun, singular for one: "1 disk moves", "2 disks move" read as written.
pub(crate) fn counted(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `text` broken at spaces into lines of at most `chars` characters (a longer word alone).
pub(crate) fn wrap(text: &str, chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= chars => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}
