//! What a reader meets first: the picture `render` draws, the messages of a near-miss flag, the
//! help text, and what `pack` prints where.

use std::fs;

use grainpack::compare::agreement::Disagreement;
use grainpack::compare::ProgressMode;
use grainpack::io::command_line::{check_terminal_output, MAX_TERMINAL_DISKS};
use grainpack::io::read_packing;
use tempfile::TempDir;

use crate::common::{grainpack, stderr, stdout, words};

fn ok(dir: &TempDir, args: &[&str]) -> String {
    let out = grainpack(dir.path(), args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    stdout(&out)
}

fn error_line(dir: &TempDir, args: &[&str]) -> String {
    let out = grainpack(dir.path(), args);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    err
}

#[test]
fn render_names_how_the_packing_was_made_and_keys_its_sizes_scale_and_lids() {
    let dir = TempDir::new().unwrap();
    ok(&dir, &words("pack --grading A --seed 1 -o a.json"));
    ok(&dir, &["render", "a.json", "-o", "a.svg"]);
    let svg = fs::read_to_string(dir.path().join("a.svg")).unwrap();
    assert!(svg.contains("envelope, grading A, seed 1 (pcg)"), "{svg}");
    assert!(svg.contains("50 mm (scale)"));
    assert!(svg.contains("disk diameter (shading)"));
    for d in ["20 mm", "30 mm", "40 mm", "50 mm"] {
        assert!(svg.contains(&format!(">{d}</text>")), "size key {d}");
    }
    // The lids `check` and the report count, each ringed, and the ring in the legend.
    let packing = read_packing(&dir.path().join("a.json")).unwrap();
    let lids = grainpack::validate::unsupported_disks(
        &packing,
        grainpack::analysis::default_contact_tolerance(&packing),
    );
    assert!(!lids.is_empty(), "seed 1 of grading A has envelope lids");
    assert!(svg.contains(&format!("{} lid disks, ringed", lids.len())));
    let rings = svg.matches(r##"fill="none" stroke="#d6007c""##).count();
    assert_eq!(
        rings,
        lids.len() + 1,
        "one ring per lid and one in the legend"
    );
    assert!(svg.contains(grainpack::render::LID_LEGEND));
}

#[test]
fn render_of_a_moving_pile_says_it_has_no_lid_count() {
    let dir = TempDir::new().unwrap();
    ok(
        &dir,
        &words(
            "pack --method rapier --pile dynamic --grading C --seed 2 --max-particles 8 -o d.json",
        ),
    );
    ok(&dir, &["render", "d.json", "-o", "d.svg"]);
    let svg = fs::read_to_string(dir.path().join("d.svg")).unwrap();
    assert!(
        svg.contains("rapier (dynamic pile), grading C, seed 2"),
        "{svg}"
    );
    assert!(svg.contains("no lid count: the pile moved"));
    assert!(
        !svg.contains(grainpack::render::LID_LEGEND),
        "no legend entry without marks"
    );
}

#[test]
fn pack_with_a_grading_and_no_seed_names_the_missing_seed() {
    let dir = TempDir::new().unwrap();
    let err = error_line(&dir, &["pack", "--grading", "A"]);
    assert!(err.starts_with("error: --seed:"), "{err}");
}

#[test]
fn a_preset_grading_in_the_wrong_case_gets_a_tip() {
    let dir = TempDir::new().unwrap();
    let err = error_line(&dir, &words("pack --grading a --seed 1"));
    assert!(err.contains("--grading"), "{err}");
    assert!(err.contains("a similar value exists: 'A'"), "{err}");
    // A name near no preset gets none.
    let err = error_line(&dir, &words("pack --grading nothing --seed 1"));
    assert!(!err.contains("similar"), "{err}");
}

#[test]
fn check_help_says_the_default_physics_check_frees_each_disk_alone() {
    let dir = TempDir::new().unwrap();
    let help = ok(&dir, &["check", "--help"]);
    assert!(!help.contains("every disk dynamic"), "{help}");
    assert!(help.contains("each alone"), "{help}");
}

#[test]
fn pack_off_a_terminal_keeps_a_heartbeat_and_a_short_run_prints_nothing() {
    assert_eq!(
        ProgressMode::quiet_unless_terminal(false),
        ProgressMode::Heartbeat
    );
    assert_eq!(
        ProgressMode::quiet_unless_terminal(true),
        ProgressMode::Bars
    );
    let dir = TempDir::new().unwrap();
    let out = grainpack(dir.path(), &words("pack --grading A --seed 1 -o a.json"));
    assert!(out.status.success());
    assert_eq!(stderr(&out), "", "scripts read pack's stderr");
}

#[test]
fn a_large_packing_is_refused_on_a_terminal_and_the_refusal_names_o() {
    let err = check_terminal_output(MAX_TERMINAL_DISKS + 1, true)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("--output:"), "{err}");
    assert!(err.contains("-o FILE"), "{err}");
    assert!(check_terminal_output(MAX_TERMINAL_DISKS, true).is_ok());
    assert!(
        check_terminal_output(MAX_TERMINAL_DISKS + 1, false).is_ok(),
        "a pipe or file"
    );
}

#[test]
fn every_disagreement_class_is_labelled_by_what_happened_not_only_by_its_key() {
    assert!(Disagreement::Grid.label().contains("crest tie"));
    for class in Disagreement::ALL {
        assert!(class.label().contains(' '), "{}", class.label());
    }
}

#[test]
fn pack_refuses_to_print_a_large_packing_on_a_terminal_and_names_o() {
    let dir = TempDir::new().unwrap();
    let bin = env!("CARGO_BIN_EXE_grainpack");
    let n = MAX_TERMINAL_DISKS + 1;
    // `script` gives the run a terminal; where it is missing there is nothing to test with.
    let Ok(out) = std::process::Command::new("script")
        .current_dir(dir.path())
        .args(["-qec"])
        .arg(format!(
            "'{bin}' pack --grading C --seed 1 --width 5000 --height 2000 --max-particles {n}"
        ))
        .arg("/dev/null")
        .output()
    else {
        return;
    };
    let shown = stdout(&out);
    assert_eq!(out.status.code(), Some(2), "{shown}");
    assert!(shown.contains("-o FILE"), "{shown}");
    assert!(
        !shown.contains("\"particles\""),
        "nothing of the packing printed"
    );
}

/// GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces as hyphens.
fn heading_anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

#[test]
fn every_link_of_the_readme_and_docs_resolves_inside_the_repository() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md")];
    for entry in fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            pages.push(path);
        }
    }
    let mut broken = Vec::new();
    let mut links = 0;
    // The team's notes folder beside the checkout, which a clone does not have; the name is
    // assembled so that the repository itself names no such path.
    let notes_folder = ["shared", "/"].concat();
    for page in &pages {
        let text = fs::read_to_string(page).unwrap();
        assert!(
            !text.contains(&notes_folder),
            "{}: names a file outside the repository",
            page.display()
        );
        for (start, _) in text.match_indices("](") {
            let rest = &text[start + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if target.starts_with("http") || target.contains(' ') {
                continue;
            }
            links += 1;
            let (file, anchor) = target.split_once('#').unwrap_or((target, ""));
            let file = if file.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(file)
            };
            let Ok(linked) = fs::read_to_string(&file) else {
                if !file.exists() {
                    broken.push(format!("{}: {target}", page.display()));
                }
                continue;
            };
            let found = anchor.is_empty()
                || linked
                    .lines()
                    .filter_map(|l| l.strip_prefix('#'))
                    .map(|h| heading_anchor(h.trim_start_matches('#')))
                    .any(|a| a == anchor);
            if !found {
                broken.push(format!("{}: {target}", page.display()));
            }
        }
    }
    assert!(links > 20, "the pages link to one another ({links} links)");
    assert!(broken.is_empty(), "links that lead nowhere: {broken:#?}");
}
