//! `report.json` (everything deterministic) and `timings.json` (wall-clock times), apart so that
//! two runs can be compared byte for byte.

use crate::compare::{ComparisonReport, Timings};

/// `report.json`: the comparison report as pretty JSON with a final newline.
pub fn report_json(report: &ComparisonReport) -> String {
    let mut text = serde_json::to_string_pretty(report).expect("reports serialise");
    text.push('\n');
    text
}

/// `timings.json`: the wall-clock times as pretty JSON with a final newline.
pub(crate) fn timings_json(timings: &Timings) -> String {
    let mut text = serde_json::to_string_pretty(timings).expect("timings serialise");
    text.push('\n');
    text
}
