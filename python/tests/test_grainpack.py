"""The Python package against the command line: the same packings byte for byte, the arrays the
file's numbers, the same verdicts; errors as exceptions naming the parameter; Ctrl-C."""

import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import grainpack

HERE = pathlib.Path(__file__).resolve().parent
HAS_LAMMPS = shutil.which("lmp") is not None

# Every strategy by its registry name, with the keywords that keep each run short (LAMMPS
# integrates every disk, minutes for a whole box here), and the same run as `pack`'s flags.
CASES = [
    ("envelope", {}, []),
    ("rapier-fixed", {}, ["--pile", "fixed"]),
    ("rapier-dynamic", {"max_particles": 25}, ["--pile", "dynamic", "--max-particles", 25]),
    ("rolling", {}, []),
    ("envelope-reference", {}, ["--reference"]),
    pytest.param(
        "lammps", {"max_particles": 5}, ["--max-particles", 5],
        marks=pytest.mark.skipif(not HAS_LAMMPS, reason="LAMMPS (lmp) is not installed"),
    ),
]


def method_flag(name):
    return {"rapier-fixed": "rapier", "rapier-dynamic": "rapier", "envelope-reference": "envelope"}.get(name, name)


def test_every_strategy_is_tested():
    assert sorted(c.values[0] if hasattr(c, "values") else c[0] for c in CASES) == sorted(grainpack.STRATEGIES)


@pytest.mark.parametrize("name,keywords,flags", CASES)
def test_a_packing_is_the_command_lines_byte_for_byte(tmp_path, cli, name, keywords, flags):
    ours, theirs = tmp_path / "python.json", tmp_path / "cli.json"
    packing = grainpack.pack(grading="A", seed=1, method=name, **keywords)
    packing.to_json(ours)
    cli("pack", "--grading", "A", "--seed", 1, "--method", method_flag(name), *flags, "-o", theirs)
    assert ours.read_bytes() == theirs.read_bytes()
    # The arrays are the file's numbers, exactly.
    data = json.loads(theirs.read_text())
    particles = data["particles"]
    for field in ["x", "y", "r", "drop_x", "draw"]:
        np.testing.assert_array_equal(getattr(packing, field), [p[field] for p in particles])
    assert packing.method == data["method"]
    assert packing.box == data["box"]
    assert packing.parameters == data["run"]["parameters"]
    assert packing.draws == data["run"]["draws"]
    np.testing.assert_array_equal(packing.discarded, data["discarded"])
    # Read back, it is the same packing and writes the same bytes.
    again = grainpack.read(theirs)
    np.testing.assert_array_equal(again.x, packing.x)
    again.to_json(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == theirs.read_bytes()


@pytest.mark.parametrize(
    "keywords,flags",
    [
        ({"method": "envelope", "dx": 1.0}, ["--method", "envelope", "--dx", 1.0]),
        ({"method": "rolling", "roll_off": "left"}, ["--method", "rolling", "--roll-off", "left"]),
        ({"method": "rapier", "pile": "fixed", "friction": 0.3, "max_steps": 5000},
         ["--method", "rapier", "--pile", "fixed", "--friction", 0.3, "--max-steps", 5000]),
        ({"grading": "B", "rng": "konishi", "seed": "123457,654321", "method": "rolling"},
         ["--grading", "B", "--rng", "konishi", "--seed", "123457,654321", "--method", "rolling"]),
        ({"method": "rolling", "width": 600.0, "height": 60.0, "overfill": 5.0},
         ["--method", "rolling", "--width", 600, "--height", 60, "--overfill", 5]),
        ({"method": "rolling", "max_discards": 3, "max_particles": 30, "contacts": True},
         ["--method", "rolling", "--max-discards", 3, "--max-particles", 30, "--contacts"]),
    ],
)
def test_the_flags_are_keywords(tmp_path, cli, keywords, flags):
    keywords = {"grading": "A", "seed": 2, **keywords}
    ours, theirs = tmp_path / "python.json", tmp_path / "cli.json"
    grainpack.pack(**keywords).to_json(ours)
    draws = [] if "--grading" in flags else ["--grading", keywords["grading"], "--seed", keywords["seed"]]
    cli("pack", *draws, *flags, "-o", theirs)
    assert ours.read_bytes() == theirs.read_bytes()


def test_a_draws_file_is_consumed_as_pack_does(tmp_path, cli):
    draws = tmp_path / "draws.json"
    cli("sample", "--grading", "C", "--seed", 5, "--count", 80, "-o", draws)
    ours, theirs = tmp_path / "python.json", tmp_path / "cli.json"
    grainpack.pack(draws=draws, method="rolling").to_json(ours)
    cli("pack", "--draws", draws, "--method", "rolling", "-o", theirs)
    assert ours.read_bytes() == theirs.read_bytes()


def test_defaults_are_the_command_lines(tmp_path, cli):
    theirs = tmp_path / "cli.json"
    cli("pack", "--grading", "A", "--seed", 1, "-o", theirs)
    packing = grainpack.pack(grading="A", seed=1)
    packing.to_json(tmp_path / "python.json")
    assert (tmp_path / "python.json").read_bytes() == theirs.read_bytes()
    assert packing.method == "envelope"


@pytest.fixture(scope="module")
def rolling(tmp_path_factory):
    path = tmp_path_factory.mktemp("rolling") / "a1.json"
    packing = grainpack.pack(grading="A", seed=1, method="rolling")
    packing.to_json(path)
    return packing, path


def test_analysis_is_analyzes(rolling, cli):
    packing, path = rolling
    assert packing.analyze() == json.loads(cli("analyze", path, "--json").stdout)
    window = (10.0, 0.0, 200.0, 100.0)
    assert packing.analyze(window=window, tolerance=0.1) == json.loads(
        cli("analyze", path, "--json", "--window", "10,0,200,100", "--contact-tolerance", 0.1).stdout
    )


def test_contacts_are_arrays(rolling):
    packing, _ = rolling
    contacts = packing.contacts()
    n = len(contacts["a"])
    assert n > len(packing)
    assert contacts["normal"].shape == (n, 2)
    np.testing.assert_allclose(np.hypot(contacts["normal"][:, 0], contacts["normal"][:, 1]), 1.0)
    assert np.all(np.abs(contacts["gap"]) <= contacts["tolerance"])
    assert np.any(contacts["b"] == grainpack.FLOOR)
    pairs = contacts["b"] >= 0
    assert np.all(contacts["a"][pairs] < contacts["b"][pairs])


def test_check_is_checks(rolling, cli):
    packing, path = rolling
    report = packing.check()
    assert report["passes"]
    assert report["verdict"] == cli("check", path).stdout


def test_forces_and_mu_star_are_forces(rolling, cli, tmp_path):
    packing, path = rolling
    frictionless = packing.forces()
    shown = cli("forces", path, "-o", tmp_path / "f.json", check=False).stdout
    assert frictionless["verdict"] + "\n" == shown
    least = packing.forces(least_friction=True)
    cli("forces", path, "--least-friction", "-o", tmp_path / "l.json", check=False)
    data = json.loads((tmp_path / "l.json").read_text())
    assert least["summary"] == data["summary"]
    assert least["mu_star"] == data["summary"]["least_friction"]["mu"]
    assert least["feasible"] == data["summary"]["feasible"]
    for key in ["normal_force", "tangential_force", "at_limit", "a"]:
        np.testing.assert_array_equal(least[key], [c[key] for c in data["contacts"]])
    np.testing.assert_array_equal(least["gap"], [c["gap_mm"] for c in data["contacts"]])
    np.testing.assert_array_equal(least["normal"], [c["normal"] for c in data["contacts"]])
    np.testing.assert_array_equal(least["load"], [d["load"] for d in data["disks"]])
    np.testing.assert_array_equal(least["weight"], [d["weight"] for d in data["disks"]])


def test_contacts_are_contacts(rolling, cli, tmp_path):
    packing, path = rolling
    contacts = packing.contacts()
    cli("contacts", path, "-o", tmp_path / "c.json")
    listed = json.loads((tmp_path / "c.json").read_text())["contacts"]
    codes = {"floor": grainpack.FLOOR, "left": grainpack.LEFT, "right": grainpack.RIGHT}
    np.testing.assert_array_equal(contacts["a"], [c["a"] for c in listed])
    np.testing.assert_array_equal(contacts["b"], [codes.get(c["b"], c["b"]) for c in listed])
    np.testing.assert_array_equal(contacts["gap"], [c["gap"] for c in listed])


def test_check_physics_is_checks(rolling, cli):
    packing, path = rolling
    report = packing.check_physics(time_limit=1.0)
    assert report["passes"]
    assert report["verdict"] + "\n" == cli("check", "--physics", "--time-limit", 1, path).stdout


def test_arrays_view_the_packing_without_a_copy(rolling):
    packing, _ = rolling
    x = packing.x
    assert not x.flags.writeable
    assert not x.flags.owndata
    assert x.strides == (40,)  # one particle: x, y, r, drop_x, draw
    with pytest.raises(ValueError):
        x[0] = 1.0
    del packing  # the array keeps the packing alive
    assert np.isfinite(x).all()


@pytest.mark.parametrize(
    "keywords,parameter",
    [
        ({"dx": -1.0}, "dx"),
        ({"method": "rolling", "dx": 1.0}, "dx"),
        ({"method": "nonesuch"}, "method"),
        ({"pile": "sideways", "method": "rapier"}, "pile"),
        ({"method": "rolling", "max_events": 1}, "max_events"),
        ({"width": -5.0}, "width"),
        ({"seed": None}, "seed"),
        ({"grading": None, "seed": None}, "grading"),
        ({"rng": "mersenne"}, "rng"),
        ({"max_discards": 0}, "max_discards"),
    ],
)
def test_bad_input_names_its_parameter(keywords, parameter):
    keywords = {"grading": "A", "seed": 1, **keywords}
    with pytest.raises(grainpack.ParameterError) as raised:
        grainpack.pack(**keywords)
    assert raised.value.parameter == parameter
    assert isinstance(raised.value, ValueError)


def test_errors_of_files_and_forces(rolling, tmp_path):
    packing, _ = rolling
    with pytest.raises(grainpack.ParameterError) as raised:
        packing.forces(friction=-0.5)
    assert raised.value.parameter == "friction"
    with pytest.raises(FileNotFoundError):
        grainpack.read(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"format": "grainpack-packing/1"}')
    with pytest.raises(grainpack.InputError):
        grainpack.read(tmp_path / "bad.json")
    with pytest.raises(grainpack.GrainpackError):
        grainpack.pack(grading=tmp_path / "bad.json", seed=1)


def test_the_gil_is_released_during_deposition():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.monotonic()
    grainpack.pack(grading="C", seed=3, method="rolling", width=3000.0, height=300.0)
    elapsed = time.monotonic() - start
    done.set()
    counter.join()
    # The other thread ran through the call: about one tick a millisecond, not none.
    assert len(ticks) > 0.2 * elapsed * 1000


def interrupted(call, after=1.5, setup="pass"):
    """Runs ``setup`` then ``call`` (Python source using ``grainpack``) in a child interpreter,
    sends it SIGINT ``after`` seconds into the call, and returns how long after the signal
    KeyboardInterrupt came."""
    script = textwrap.dedent(
        f"""
        import pathlib, signal, sys, time, grainpack
        # Ctrl-C as at a terminal, whatever the test runner inherited (a job started in the
        # background of a shell without job control ignores SIGINT, and so would the child).
        signal.signal(signal.SIGINT, signal.default_int_handler)
        {setup}
        print("ready", flush=True)
        try:
            {call}
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
            sys.exit(0)
        print("finished 0", flush=True)
        """
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "ready"
    time.sleep(after)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=60)
    assert child.returncode == 0, out
    word, when = out.split()
    assert word == "interrupted", "the call finished before the signal"
    return float(when) - sent


def test_ctrl_c_interrupts_a_long_deposition_within_a_second():
    call = 'grainpack.pack(grading="C", seed=1, method="rolling", width=200000.0, height=20000.0)'
    assert interrupted(call) < 1.0


def test_ctrl_c_interrupts_forces_within_a_second():
    # The frictionless forces of 10⁶ disks: about 2 s of contact detection and split.
    setup = (
        'p = grainpack.pack(grading="A", seed=1, method="rolling", width=25000.0, height=1e6, '
        "max_particles=1000000)"
    )
    assert interrupted("p.forces()", after=0.5, setup=setup) < 1.0


def test_ctrl_c_stops_a_comparison_and_writes_no_report(tmp_path):
    scenario = HERE.parents[1] / "compare" / "tiny.toml"
    out = tmp_path / "tiny"
    assert interrupted(f'grainpack.compare(r"{scenario}", r"{out}")', after=1.0) < 1.0
    assert not out.exists()


def test_compare_writes_the_report(tmp_path):
    report = grainpack.compare(HERE.parents[1] / "compare" / "tiny.toml", tmp_path / "tiny")
    assert pathlib.Path(report) == tmp_path / "tiny" / "report.md"
    assert "rolling" in pathlib.Path(report).read_text()


def test_the_example_script_runs(tmp_path):
    picture = tmp_path / "packing.png"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    run = subprocess.run(
        [sys.executable, str(HERE.parent / "examples" / "pack_and_draw.py"), str(picture)],
        capture_output=True, text=True, env=env, cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert "μ*" in run.stdout or "mu" in run.stdout.lower()
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
