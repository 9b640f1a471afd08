//! The README and the manual held to the binary and to the report they describe: their command
//! examples parse, the README's list of report parts is the report's, and its findings are the
//! report's numbers.

use std::path::Path;
use std::process::Command;

fn read(path: &str) -> String {
    let full = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Every line of a fenced shell block (```sh) that runs `grainpack` (after `VAR=value`
/// assignments), as its arguments, with the trailing `# comment` cut.
fn grainpack_lines(markdown: &str) -> Vec<(String, Vec<String>)> {
    let mut lines = Vec::new();
    let mut in_block = false;
    for line in markdown.lines() {
        if let Some(lang) = line.trim_start().strip_prefix("```") {
            in_block = !in_block && lang.trim() == "sh";
            continue;
        }
        if !in_block {
            continue;
        }
        let code = line.split(" #").next().unwrap_or("").trim();
        let mut words = code
            .split_whitespace()
            .skip_while(|w| w.contains('=') && !w.starts_with('-'));
        if words.next() == Some("grainpack") {
            lines.push((line.to_string(), words.map(String::from).collect()));
        }
    }
    lines
}

/// Runs the binary on `args` with `--help` last: clap parses every subcommand, flag and value
/// before it reaches the help, so a renamed command or flag, or a value of the wrong type, fails
/// with exit 2 while a line that parses prints its command's help and exits 0.
fn parses(args: &[String]) -> Result<(), String> {
    let out = Command::new(env!("CARGO_BIN_EXE_grainpack"))
        .args(args)
        .arg("--help")
        .output()
        .expect("the binary runs");
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

fn check_examples(path: &str, at_least: usize) {
    let lines = grainpack_lines(&read(path));
    assert!(
        lines.len() >= at_least,
        "{path}: {} grainpack lines found, expected at least {at_least}",
        lines.len()
    );
    let mut failures = Vec::new();
    for (line, args) in &lines {
        // Shell syntax would be passed to the binary as arguments: keep examples plain.
        assert!(
            !args
                .iter()
                .any(|a| a.contains(['|', '>', '<', '"', '\'', '$'])),
            "{path}: {line}: use no shell syntax in a command example"
        );
        if let Err(e) = parses(args) {
            failures.push(format!("{line}\n  {}", e.trim()));
        }
    }
    assert!(failures.is_empty(), "{path}:\n{}", failures.join("\n"));
}

#[test]
fn every_grainpack_command_in_the_readme_parses() {
    check_examples("README.md", 6);
}

#[test]
fn every_grainpack_command_in_the_manual_parses() {
    check_examples("docs/manual.md", 40);
}

#[test]
fn a_misspelt_flag_in_an_example_would_fail_the_check() {
    let args: Vec<String> = ["pack", "--grading", "A", "--seeds", "1"]
        .map(String::from)
        .to_vec();
    assert!(parses(&args).is_err());
    let args: Vec<String> = ["pack", "--grading", "A", "--seed", "1"]
        .map(String::from)
        .to_vec();
    assert_eq!(parses(&args), Ok(()));
}

/// The numbered parts of a Markdown text: `## 4. Speed against accuracy` in the report,
/// `4. Speed against accuracy` in the README's list.
fn numbered(lines: impl Iterator<Item = String>) -> Vec<String> {
    lines
        .filter_map(|l| {
            let (n, title) = l.split_once(". ")?;
            n.parse::<usize>().ok()?;
            Some(format!("{n}. {}", title.trim()))
        })
        .collect()
}

#[test]
fn the_readmes_list_of_report_parts_is_the_reports_own_headings() {
    let report = read("compare/paper/report.md");
    let headings = numbered(
        report
            .lines()
            .filter_map(|l| l.strip_prefix("## ").map(String::from)),
    );
    assert_eq!(headings.len(), 9, "{headings:?}");
    let readme = read("README.md");
    let list = &readme[readme.find("The report has nine parts:").expect("the list")..];
    let parts = numbered(
        list.lines()
            .skip(1)
            .skip_while(|l| l.is_empty())
            .take_while(|l| !l.is_empty())
            .map(String::from),
    );
    assert_eq!(parts, headings);
}

#[test]
fn the_readmes_findings_are_numbers_of_the_committed_report() {
    let readme = read("README.md");
    let start = readme.find("## What the comparison found").unwrap();
    let end = start + readme[start..].find("The report has").unwrap();
    let report = read("compare/paper/report.md");
    let findings = &readme[start..end];
    let mut numbers = 0;
    for token in findings.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '–')) {
        let token = token.trim_matches(['.', '–']);
        // Decimals and ranges only: part numbers, seed counts and the gradings' years are prose.
        if token.contains('.') || token.contains('–') {
            numbers += 1;
            assert!(
                report.contains(token),
                "README's {token:?} is not in compare/paper/report.md"
            );
        }
    }
    assert!(numbers >= 6, "{numbers} numbers in {findings}");
}
