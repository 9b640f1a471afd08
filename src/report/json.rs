//! `report.json` (everything deterministic) and `timings.json` (wall-clock times), apart so that
//! two runs can be compared byte for byte.

use crate::compare::{ComparisonReport, Timings};

pub fn report_json(report: &ComparisonReport) -> String {
    let mut text = serde_json::to_string_pretty(report).expect("reports serialise");
    text.push('\n');
    text
}

pub fn timings_json(timings: &Timings) -> String {
    let mut text = serde_json::to_string_pretty(timings).expect("timings serialise");
    text.push('\n');
    text
}
