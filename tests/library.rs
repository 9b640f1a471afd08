//! grainpack as a dependency sees it: strategies by name, defaults, errors by cause.

use grainpack::analysis::default_contact_tolerance;
use grainpack::io::command_line::flag_message;
use grainpack::prelude::*;

use crate::common::{grainpack, stderr, words};

/// `n` draws of preset A for the paper's box, the same for every strategy.
fn draws_a(seed: u64, n: usize) -> Vec<Draw> {
    let grading = Grading::preset("A").expect("a preset");
    DrawSource::new(grading, Seed::Pcg(seed), BoxSpec::default().width)
        .expect("pcg draws")
        .take(n)
        .collect::<Result<_>>()
        .expect("draws")
}

#[test]
fn every_strategy_is_found_by_its_name_and_its_packings_record_its_method() {
    let draws = draws_a(3, 6);
    for kind in StrategyKind::ALL {
        assert_eq!(kind.name().parse::<StrategyKind>().unwrap(), kind);
        let json = serde_json::to_string(&kind).expect("serialises");
        assert_eq!(
            json,
            format!("\"{}\"", kind.name()),
            "scenarios use the same name"
        );
        let mut strategy = kind.build_default().expect("defaults are valid");
        assert_eq!(strategy.name(), kind.method().name());
        assert_eq!(packing_method(kind), kind.method());
        let packing = deposit(
            &mut strategy,
            &BoxSpec::default(),
            &draws,
            &StopRule::default(),
        )
        .expect("deposits");
        assert_eq!(packing.method, kind.method().name());
        assert_eq!(packing.particles.len(), 6);
        if let Some(bound) = kind.overlap_bound() {
            let report = check_geometry(&packing, 0.0);
            assert!(
                report.max_overlap <= bound,
                "{kind}: {}",
                report.max_overlap
            );
        }
    }
    // A method, not a strategy: the error lists the strategies.
    let err = "rapier".parse::<StrategyKind>().unwrap_err();
    assert_eq!(err.parameter(), Some(Parameter::Strategy));
    for kind in StrategyKind::ALL {
        assert!(err.to_string().contains(kind.name()), "{err}");
    }
    let err = "Envelope".parse::<Method>().unwrap_err();
    assert_eq!(err.parameter(), Some(Parameter::Method));
    assert!(
        err.to_string()
            .contains("envelope, rapier, rolling, lammps"),
        "{err}"
    );
    let err = Grading::preset("D").unwrap_err();
    assert!(err.to_string().contains("A, B, C"), "{err}");
}

fn packing_method(kind: StrategyKind) -> Method {
    kind.method()
        .name()
        .parse()
        .expect("a method parses from its name")
}

#[test]
fn a_packings_contact_tolerance_is_the_one_its_strategy_names() {
    let params = StrategyParams {
        envelope: EnvelopeParams { dx: 0.25 },
        ..StrategyParams::default()
    };
    for kind in [StrategyKind::Envelope, StrategyKind::Rolling] {
        let mut strategy = kind.build(&params).expect("valid");
        let packing = deposit(
            &mut strategy,
            &BoxSpec::default(),
            draws_a(1, 8),
            &StopRule::default(),
        )
        .expect("deposits");
        assert_eq!(
            default_contact_tolerance(&packing),
            kind.contact_tolerance(&params)
        );
    }
    assert_eq!(StrategyKind::Envelope.contact_tolerance(&params), 0.25);
}

#[test]
fn the_rigid_body_strategies_take_their_pile_from_their_name() {
    let params = StrategyParams {
        rigid_body: RigidBodyParams {
            pile: PileMode::Dynamic,
            ..RigidBodyParams::default()
        },
        ..StrategyParams::default()
    };
    let strategy = StrategyKind::RapierFixed.build(&params).expect("valid");
    assert_eq!(strategy.parameters()["pile"], "fixed");
    assert_eq!(
        StrategyKind::of(Method::Rapier, PileMode::Dynamic, false),
        StrategyKind::RapierDynamic
    );
    assert_eq!(
        StrategyKind::of(Method::Envelope, PileMode::Dynamic, true),
        StrategyKind::EnvelopeReference
    );
}

#[test]
fn pack_method_offers_the_methods_of_the_registry() {
    let dir = tempfile::tempdir().unwrap();
    let out = grainpack(dir.path(), &["pack", "--method", "nope"]);
    assert_eq!(out.status.code(), Some(2));
    let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    assert!(
        stderr(&out).contains(&format!("[possible values: {}]", names.join(", "))),
        "{}",
        stderr(&out)
    );
}

/// A rolling packing of preset A in the paper's box.
fn rolling_packing(seed: u64) -> Packing {
    let mut strategy = StrategyKind::Rolling.build_default().expect("valid");
    let grading = Grading::preset("A").expect("a preset");
    let draws = DrawSource::new(grading, Seed::Pcg(seed), 250.0).expect("draws");
    deposit(
        &mut strategy,
        &BoxSpec::default(),
        draws,
        &StopRule::default(),
    )
    .expect("deposits")
}

/// `packing` written to `dir/name`.
fn write(dir: &std::path::Path, name: &str, packing: &Packing) -> std::path::PathBuf {
    let path = dir.join(name);
    let mut file = std::fs::File::create(&path).unwrap();
    grainpack::io::write_packing_json(packing, &mut file).unwrap();
    path
}

#[test]
fn the_library_checks_physics_as_check_physics_does_by_default() {
    use grainpack::validate::{check_physics, PhysicsCheckParams};
    let packing = rolling_packing(1);
    let report = check_physics(&packing, &PhysicsCheckParams::default()).unwrap();
    assert!(report.passes(), "{}", report.verdict());
    assert_eq!(PhysicsCheckParams::default().pile, PileMode::Fixed);
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "p.json", &packing);
    let out = grainpack(dir.path(), &["check", "--physics", "p.json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(
        crate::common::stdout(&out),
        format!("{}\n", report.verdict())
    );
}

#[test]
fn the_library_gives_checks_whole_verdict_unsettled_disks_included() {
    use grainpack::validate::{check, DEFAULT_CHECK_TOLERANCE};
    let dir = tempfile::tempdir().unwrap();
    let mut packing = rolling_packing(2);
    let fine = check(&packing, DEFAULT_CHECK_TOLERANCE).unwrap();
    assert!(fine.passes(), "{}", fine.verdict());
    packing.unsettled = vec![packing.particles[3].draw];
    let report = check(&packing, DEFAULT_CHECK_TOLERANCE).unwrap();
    assert!(report.geometry.passes() && !report.passes());
    write(dir.path(), "p.json", &packing);
    let out = grainpack(dir.path(), &["check", "p.json"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(crate::common::stdout(&out), report.verdict());
    assert!(report
        .verdict()
        .contains("FAIL: 1 disk(s) did not come to rest"));
}

#[test]
fn draws_made_for_a_wider_box_are_refused_naming_the_draw() {
    let grading = Grading::preset("A").unwrap();
    let draws = DrawSource::new(grading, Seed::Pcg(1), 500.0).unwrap();
    let mut strategy = StrategyKind::Envelope.build_default().unwrap();
    let err = deposit(
        &mut strategy,
        &BoxSpec::default(),
        draws,
        &StopRule::default(),
    )
    .unwrap_err();
    match err {
        Error::DrawOutsideBox { drop_x, width, .. } => {
            assert!(
                drop_x > 250.0 && drop_x <= 500.0 && width == 250.0,
                "{drop_x}"
            )
        }
        other => panic!("not refused for the box: {other}"),
    }
}

#[test]
fn a_disk_wider_than_the_box_is_matched_as_not_fitting_and_the_command_line_names_width() {
    for kind in StrategyKind::ALL {
        let mut strategy = kind.build_default().unwrap();
        let draws = [Draw {
            diameter: 300.0,
            drop_x: 100.0,
        }];
        let err = deposit(
            &mut strategy,
            &BoxSpec::default(),
            draws,
            &StopRule::default(),
        )
        .unwrap_err();
        match &err {
            Error::Deposition {
                draw: Some(0),
                cause: DepositionFailure::DoesNotFit { radius, width },
            } => assert_eq!((*radius, *width), (150.0, 250.0), "{kind}"),
            other => panic!("{kind}: not matched as not fitting: {other:?}"),
        }
        assert_eq!(err.parameter(), Some(Parameter::Width));
        assert!(err.to_string().ends_with("(width 250)"), "{err}");
        assert!(flag_message(&err).ends_with("(--width 250)"), "{err}");
    }
    // Each fixed-pile strategy checks what it is given when called without the driver.
    let pile = Pile::empty(BoxSpec::default());
    for kind in [
        StrategyKind::Envelope,
        StrategyKind::RapierFixed,
        StrategyKind::Rolling,
    ] {
        let mut strategy = kind.build_default().unwrap();
        let settle = strategy.fixed_pile().unwrap().settle(&pile, 130.0, 100.0);
        assert!(
            matches!(
                settle,
                Err(Error::Deposition {
                    cause: DepositionFailure::DoesNotFit { .. }
                        | DepositionFailure::NoGridPoint { .. },
                    ..
                })
            ),
            "{kind}: {settle:?}"
        );
    }
}

#[test]
fn a_drop_point_that_is_not_a_number_is_matched_by_its_cause() {
    let pile = Pile::empty(BoxSpec::default());
    let err = RollingDeposition::default()
        .settle(&pile, 5.0, f64::NAN)
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Deposition {
                draw: None,
                cause: DepositionFailure::DropNotFinite { drop_x },
            } if drop_x.is_nan()
        ),
        "{err:?}"
    );
}

#[test]
fn a_grid_too_coarse_for_a_disk_between_the_walls_is_matched_by_its_cause_naming_dx() {
    let pile = Pile::empty(BoxSpec {
        width: 21.0,
        ..BoxSpec::default()
    });
    let mut strategy = EnvelopeDeposition::new(EnvelopeParams { dx: 4.0 }).unwrap();
    let err = strategy.settle(&pile, 10.2, 10.0).unwrap_err();
    match &err {
        Error::Deposition {
            cause: DepositionFailure::NoGridPoint { radius, width, dx },
            ..
        } => assert_eq!((*radius, *width, *dx), (10.2, 21.0, 4.0)),
        other => panic!("{other:?}"),
    }
    assert_eq!(err.parameter(), Some(Parameter::Dx));
    assert!(err.to_string().contains("(width 21, dx 4)"), "{err}");
    assert!(flag_message(&err).contains("(--width 21, --dx 4)"), "{err}");
}

/// A strategy that puts every disk on the floor at the middle: its disks never rise.
struct Floor;

impl Deposition for Floor {
    fn name(&self) -> &'static str {
        "floor"
    }

    fn settle(&mut self, pile: &Pile, r: Mm, _drop_x: Mm) -> Result<Rest> {
        Ok(Rest::at(Point::new(pile.box_spec.width / 2.0, r)))
    }

    /// Any overlap: so that the driver's last guard, the covered area, is what stops it.
    fn overlap_bound(&self) -> Mm {
        f64::INFINITY
    }
}

/// Where a contract-breaking strategy puts a disk of radius r dropped at x, on a pile.
type BreakingRest = fn(&Pile, Mm, Mm) -> Rest;

/// A strategy that breaks the contract in one of the ways the driver checks, at its third disk.
struct Breaks(BreakingRest);

impl Deposition for Breaks {
    fn name(&self) -> &'static str {
        "breaks"
    }

    fn settle(&mut self, pile: &Pile, r: Mm, drop_x: Mm) -> Result<Rest> {
        let x = pile.box_spec.clamp_to_walls(drop_x, r);
        Ok(if pile.len() < 2 {
            // Side by side on the floor, each far from the last.
            Rest::at(Point::new(30.0 + 100.0 * pile.len() as f64, r))
        } else {
            (self.0)(pile, r, x)
        })
    }
}

#[test]
fn a_strategy_whose_rest_breaks_the_contract_fails_with_a_typed_error_naming_the_draw() {
    let cases: [(BreakingRest, &str); 5] = [
        (
            |_, _, _| Rest::at(Point::new(f64::NAN, f64::NAN)),
            "not finite",
        ),
        (
            |_, r, x| Rest::at(Point::new(x, r - 0.5)),
            "through the floor",
        ),
        (
            |p, r, _| Rest::at(Point::new(p.box_spec.width - r + 0.5, 60.0)),
            "through a wall",
        ),
        (
            |p, r, _| {
                let d = p.disks()[1];
                Rest::at(Point::new(d.x, d.y + d.r + r - 3.0))
            },
            "into a disk",
        ),
        (
            |_, r, x| Rest::at(Point::new(x, r + 200.0)).unsettled(),
            "in the air, unsettled: allowed",
        ),
    ];
    for (rest, what) in cases {
        let draws = DrawSource::new(Grading::preset("A").unwrap(), Seed::Pcg(1), 250.0).unwrap();
        let stop = StopRule {
            max_particles: Some(3),
            ..StopRule::default()
        };
        let result = deposit(&mut Breaks(rest), &BoxSpec::default(), draws, &stop);
        if what.ends_with("allowed") {
            assert!(result.is_ok(), "{what}: {result:?}");
            continue;
        }
        match &result {
            Err(Error::Deposition {
                draw: Some(2),
                cause:
                    DepositionFailure::BrokenContract {
                        strategy: "breaks",
                        breach,
                        ..
                    },
            }) => {
                let expected = match what {
                    "not finite" => matches!(breach, Breach::NotFinite),
                    "into a disk" => {
                        matches!(breach, Breach::Overlaps { pile_disk: 1, depth, .. } if (*depth - 3.0).abs() < 1e-9)
                    }
                    _ => {
                        matches!(breach, Breach::OutsideBox { depth, .. } if (*depth - 0.5).abs() < 1e-9)
                    }
                };
                assert!(expected, "{what}: {breach:?}");
            }
            other => panic!("{what}: not refused as a broken contract: {other:?}"),
        }
        let message = result.unwrap_err().to_string();
        assert!(
            message.starts_with("draw 2: breaks broke the deposition contract"),
            "{message}"
        );
    }
}

#[test]
fn a_strategy_that_never_reaches_the_ceiling_still_stops() {
    let grading = Grading::preset("A").unwrap();
    let draws = DrawSource::new(grading, Seed::Pcg(1), 250.0).unwrap();
    let err = deposit(&mut Floor, &BoxSpec::default(), draws, &StopRule::default()).unwrap_err();
    match &err {
        Error::Overfilled {
            strategy, box_area, ..
        } => {
            assert_eq!(*strategy, "floor");
            assert_eq!(*box_area, 250.0 * 135.0);
        }
        other => panic!("not stopped by the box: {other}"),
    }
}

#[test]
fn a_bad_parameter_is_matched_by_its_name_and_the_command_line_names_its_flag() {
    let params = StrategyParams {
        envelope: EnvelopeParams { dx: -1.0 },
        ..StrategyParams::default()
    };
    let err = StrategyKind::Envelope
        .build(&params)
        .err()
        .expect("refused");
    match &err {
        Error::InvalidParameter {
            parameter, reason, ..
        } => {
            assert_eq!(*parameter, Parameter::Dx);
            assert_eq!(
                reason.to_string(),
                "must be a positive number of mm, got -1"
            );
        }
        other => panic!("another cause: {other}"),
    }
    assert_eq!(
        err.to_string(),
        "dx: must be a positive number of mm, got -1"
    );
    // A parameter no flag sets is described; an argument of the command line's own is spelt
    // as it is and is no library parameter.
    let dt = RigidBodyParams {
        dt: -1.0,
        ..RigidBodyParams::default()
    };
    let dt = RigidBodyDeposition::new(dt).err().expect("refused");
    assert_eq!(dt.parameter(), Some(Parameter::Dt));
    assert!(dt.to_string().starts_with("dt: "), "{dt}");
    assert!(
        flag_message(&dt).starts_with("rigid-body parameter dt: "),
        "{dt}"
    );
    let not_a_flag = Error::command_line("RAYON_NUM_THREADS", "must be a count");
    assert_eq!(not_a_flag.parameter(), None);
    assert_eq!(
        flag_message(&not_a_flag),
        "RAYON_NUM_THREADS: must be a count"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = grainpack(dir.path(), &words("pack --grading A --seed 1 --dx -1"));
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out), format!("error: {}\n", flag_message(&err)));
    assert_eq!(
        stderr(&out),
        "error: --dx: must be a positive number of mm, got -1\n"
    );
}

/// The values `pack` offers for `flag`, from its refusal of a bad one.
fn possible_values(flag: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let out = grainpack(
        dir.path(),
        &["pack", "--grading", "A", "--seed", "1", flag, "nope"],
    );
    let err = stderr(&out);
    let list = err
        .split("[possible values: ")
        .nth(1)
        .and_then(|rest| rest.split(']').next())
        .unwrap_or_else(|| panic!("{flag}: {err}"));
    list.split(", ").map(str::to_string).collect()
}

#[test]
fn the_command_lines_choices_are_the_names_files_use_for_the_library_types() {
    use grainpack::deposition::RollOff;
    fn names<T: serde::de::DeserializeOwned + serde::Serialize>(flag: &str) -> usize {
        let values = possible_values(flag);
        for v in &values {
            let parsed: T = serde_json::from_value(serde_json::json!(v))
                .unwrap_or_else(|e| panic!("{flag} {v}: {e}"));
            assert_eq!(serde_json::to_value(&parsed).unwrap(), serde_json::json!(v));
        }
        values.len()
    }
    assert_eq!(names::<RngKind>("--rng"), 2);
    assert_eq!(names::<PileMode>("--pile"), 2);
    assert_eq!(names::<RollOff>("--roll-off"), 2);
    assert_eq!(names::<Method>("--method"), Method::ALL.len());
}

#[test]
fn the_library_example_runs_every_strategy_and_matches_errors_by_cause() {
    // `cargo test` builds the examples beside this binary's folder (target/<profile>/examples).
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .and_then(|deps| deps.parent())
        .unwrap()
        .join("examples")
        .join(format!("library{}", std::env::consts::EXE_SUFFIX));
    assert!(
        example.is_file(),
        "{} not built: run the whole `cargo test --release`",
        example.display()
    );
    let out = std::process::Command::new(&example).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // LAMMPS takes minutes on the example's box: it runs it only when named.
    for kind in StrategyKind::ALL
        .into_iter()
        .filter(|&k| k != StrategyKind::Lammps)
    {
        assert!(
            text.lines().any(|l| l.starts_with(kind.name())),
            "{kind} in:\n{text}"
        );
    }
    for needle in [
        "refused: draw 1",
        "refused: the grid spacing",
        "failed: draw",
        "(a strategy of this example's own), check: ok",
        "contacts (",
        "admissible from μ* = ",
        "refused: friction: ",
    ] {
        assert!(text.contains(needle), "{needle} in:\n{text}");
    }
}

#[test]
fn the_pack_flags_of_each_strategy_make_the_packing_the_library_makes() {
    let dir = tempfile::tempdir().unwrap();
    let draws = draws_a(1, 4);
    for kind in StrategyKind::ALL {
        let mut args = words("pack --grading A --seed 1 --max-particles 4");
        args.extend(kind.pack_flags());
        args.extend(["-o", "p.json"]);
        let out = grainpack(dir.path(), &args);
        assert!(out.status.success(), "{kind}: {}", stderr(&out));
        let file = grainpack::io::read_packing(&dir.path().join("p.json")).unwrap();
        let mut strategy = kind.build_default().unwrap();
        let stop = StopRule {
            max_particles: Some(4),
            ..StopRule::default()
        };
        let packing = deposit(&mut strategy, &BoxSpec::default(), &draws, &stop).unwrap();
        assert_eq!(file.method, kind.method().name(), "{kind}");
        assert_eq!(file.particles, packing.particles, "{kind}");
    }
    // Without --method, the library's default method.
    let out = grainpack(
        dir.path(),
        &words("pack --grading A --seed 1 --max-particles 1 -o d.json"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let file = grainpack::io::read_packing(&dir.path().join("d.json")).unwrap();
    assert_eq!(file.method, Method::default().name());
}

/// The default `grainpack <command> --help` gives `flag`.
fn help_default(command: &str, flag: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let help = crate::common::stdout(&grainpack(dir.path(), &[command, "--help"]));
    let entry = help
        .split(&format!("      {flag} "))
        .nth(1)
        .unwrap_or_else(|| panic!("{flag} in {help}"));
    // Up to the next flag, long ("      --x") or short ("  -o, --x").
    let end = ["\n      -", "\n  -"]
        .iter()
        .filter_map(|next| entry.find(next))
        .min()
        .unwrap_or(entry.len());
    let entry = &entry[..end];
    entry
        .split("[default: ")
        .nth(1)
        .and_then(|rest| rest.split(']').next())
        .unwrap_or_else(|| panic!("{flag} has no default: {entry}"))
        .to_string()
}

#[test]
fn the_command_lines_defaults_are_the_librarys() {
    use grainpack::statics::ForceParams;
    assert_eq!(help_default("pack", "--method"), Method::default().name());
    assert_eq!(help_default("pack", "--rng"), RngKind::default().name());
    assert_eq!(help_default("sample", "--rng"), RngKind::default().name());
    let forces = ForceParams::default();
    assert_eq!(
        help_default("forces", "--friction"),
        forces.friction.to_string()
    );
    assert_eq!(
        help_default("forces", "--density"),
        forces.density.to_string()
    );
    assert_eq!(
        help_default("render", "--friction"),
        forces.friction.to_string()
    );
    let box_spec = BoxSpec::default();
    assert!(help_default("pack", "--width").starts_with(&format!("{}, ", box_spec.width)));
    assert_eq!(
        help_default("pack", "--height"),
        box_spec.height.to_string()
    );
    // Flags left unset take the library's parameters; their help says what those are.
    let name = |v: serde_json::Value| v.as_str().unwrap().to_string();
    let rigid = RigidBodyParams::default();
    let rolling = RollingParams::default();
    for (flag, default) in [
        ("--dx", EnvelopeParams::default().dx.to_string()),
        ("--friction", rigid.friction.to_string()),
        ("--pile", name(serde_json::to_value(rigid.pile).unwrap())),
        ("--max-steps", rigid.max_steps.to_string()),
        (
            "--roll-off",
            name(serde_json::to_value(rolling.roll_off).unwrap()),
        ),
        ("--max-events", rolling.max_events.to_string()),
    ] {
        assert_eq!(help_default("pack", flag), default, "{flag}");
    }
}
