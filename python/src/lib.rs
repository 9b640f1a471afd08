//! `grainpack._grainpack`, the native half of the Python package `grainpack`: each function a
//! thin call of the Rust library, its results handed over as numpy arrays and plain Python
//! values. The Python half (`python/grainpack/`) holds the exceptions and re-exports these.
//!
//! Every long call (deposition, forces, physics checks, comparisons) runs on a worker thread
//! while the calling thread waits with the GIL released and polls Python's signal handlers, so
//! that Ctrl-C raises `KeyboardInterrupt` at once ([`interruptible`]).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use grainpack::analysis::{analyze, analyze_detected, default_contact_tolerance, Window};
use grainpack::compare::{run_scenario, PhaseDisplay, Progress, ProgressMode, Scenario};
use grainpack::deposition::{
    deposit_with, radii_of, EnvelopeParams, LammpsDepositionParams, Method, PileMode,
    RigidBodyParams, RollOff, RollingParams, StopRule, StrategyKind, StrategyParams, MAX_DISCARDS,
};
use grainpack::draws::{Draw, DrawOrigin};
use grainpack::error::{num, Error};
use grainpack::packing::{scaled_discards, BoxSpec, ContactTarget, Particle};
use grainpack::rng::{RngKind, Seed};
use grainpack::serde_json::{self, Value};
use grainpack::statics::{forces, ForceParams};
use grainpack::validate::{check, check_physics, PhysicsCheckParams, DEFAULT_CHECK_TOLERANCE};
use grainpack::Mm;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// How often a waiting call looks for Ctrl-C: well within the second the issue allows, and
/// rare enough that taking the GIL for it costs nothing measurable.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Worker threads get the main thread's usual stack (8 MiB), on which the binary runs the same
/// code: std's default of 2 MiB is not what the library was exercised on.
const WORKER_STACK_BYTES: usize = 8 << 20;

/// The payload a cancelled run unwinds with (by `resume_unwind`, which runs no panic hook).
struct Cancelled;

/// Set when the caller stopped waiting (Ctrl-C): the work polls it where the library lets it
/// (between trials of a deposition, between phases of a comparison) and stops.
#[derive(Clone, Default)]
struct Cancel(Arc<AtomicBool>);

impl Cancel {
    fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// An error of the work: the library's, or one already a Python exception.
enum Failure {
    Library(Error),
    Python(PyErr),
    /// A keyword checked by the bindings themselves (`draws`, `rng`, `threads`, a keyword that
    /// belongs to another method), named as Python spells it.
    Keyword {
        keyword: &'static str,
        reason: String,
    },
}

/// A `ParameterError` about the bindings' own keyword `keyword`.
fn keyword(keyword: &'static str, reason: impl Into<String>) -> Failure {
    Failure::Keyword {
        keyword,
        reason: reason.into(),
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Library(e)
    }
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Failure::Python(e)
    }
}

type Outcome<T> = std::result::Result<T, Failure>;

/// Runs `work` on a worker thread and waits for it with the GIL released, looking for signals
/// every [`SIGNAL_POLL`]: a Ctrl-C raises the signal handler's exception (`KeyboardInterrupt`)
/// at once, and the work is told to stop through its [`Cancel`] (a forces solve, which has no
/// such point, finishes in the background and its result is dropped).
fn interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce(&Cancel) -> Outcome<T> + Send + 'static,
{
    let cancel = Cancel::default();
    let (send, receive) = mpsc::channel();
    let flag = cancel.clone();
    std::thread::Builder::new()
        .name("grainpack".into())
        .stack_size(WORKER_STACK_BYTES)
        .spawn(move || {
            let result = catch_unwind(AssertUnwindSafe(|| work(&flag)));
            let _ = send.send(result);
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    // The GIL is taken back only to run the signal handlers, every SIGNAL_POLL.
    let waited = py.detach(move || loop {
        match receive.recv_timeout(SIGNAL_POLL) {
            Ok(result) => return Ok(result),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    cancel.0.store(true, Ordering::SeqCst);
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the grainpack worker thread vanished",
                ))
            }
        }
    })?;
    match waited {
        Ok(result) => result.map_err(|f| to_py(py, f)),
        Err(payload) => {
            if payload.is::<Cancelled>() {
                return Err(PyKeyboardInterrupt::new_err(()));
            }
            let what = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            Err(PyRuntimeError::new_err(format!(
                "grainpack failed inside (a bug, please report it): {what}"
            )))
        }
    }
}

/// The Python exception of a failure: `ParameterError` (a `ValueError`) naming the parameter in
/// Python's spelling, `InputError` (a `ValueError`) for a file, grading or packing that is not
/// usable, `OSError` (its errno's subclass, e.g. `FileNotFoundError`) for the operating system's
/// errors, `GrainpackError` for the rest (a deposition that failed, LAMMPS, the solver's limits).
fn to_py(py: Python<'_>, failure: Failure) -> PyErr {
    let e = match failure {
        Failure::Python(e) => return e,
        Failure::Keyword { keyword, reason } => {
            return raise(
                py,
                "ParameterError",
                format!("{keyword}: {reason}"),
                Some(keyword.to_string()),
            )
        }
        Failure::Library(e) => e,
    };
    let message = e.to_string();
    // `to_string` whatever `parameter()` returns (a name, or a typed parameter that displays as
    // one), in Python's snake_case.
    if let Some(parameter) = e.parameter().map(|p| p.to_string().replace('-', "_")) {
        return raise(py, "ParameterError", message, Some(parameter));
    }
    match e {
        Error::Io { path, source } => match source.raw_os_error() {
            Some(errno) => {
                PyOSError::new_err((errno, source.to_string(), path.display().to_string()))
            }
            None => PyOSError::new_err(message),
        },
        Error::InvalidFile { .. } | Error::InvalidGrading { .. } | Error::InvalidPacking { .. } => {
            raise(py, "InputError", message, None)
        }
        _ => raise(py, "GrainpackError", message, None),
    }
}

/// An instance of `grainpack._errors.<class>` (defined in Python for their multiple bases).
fn raise(py: Python<'_>, class: &str, message: String, parameter: Option<String>) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let class = py.import("grainpack._errors")?.getattr(class)?;
        let instance = match parameter {
            Some(p) => class.call1((message.clone(), p))?,
            None => class.call1((message.clone(),))?,
        };
        Ok(PyErr::from_value(instance))
    })();
    made.unwrap_or_else(|e| e)
}

/// A JSON tree as Python values: objects as dicts, arrays as lists, numbers as int or float.
fn to_python(py: Python<'_>, value: &Value) -> PyResult<Py<PyAny>> {
    Ok(match value {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any().unbind(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any().unbind(),
            _ => n.as_f64().into_pyobject(py)?.into_any().unbind(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any().unbind()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any().unbind()
        }
    })
}

/// A library result as Python values, through its JSON form (its keys are the files' keys).
fn serialized(py: Python<'_>, value: &impl serde::Serialize) -> PyResult<Py<PyAny>> {
    let tree = serde_json::to_value(value)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot convert a result: {e}")))?;
    to_python(py, &tree)
}

/// A value of one of the library's named enums (`pile`, `roll_off`, `rng`, `engine`), by the
/// name its files use (the enum's serde name); another is a `ParameterError` listing them.
fn named<T: serde::Serialize + Copy>(
    parameter: &'static str,
    value: &str,
    all: &[T],
) -> Outcome<T> {
    let name = |t: &T| {
        serde_json::to_value(t)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
    };
    all.iter()
        .copied()
        .find(|t| name(t).as_deref() == Some(value))
        .ok_or_else(|| {
            let names: Vec<String> = all.iter().filter_map(name).collect();
            keyword(
                parameter,
                format!(
                    "unknown {parameter} '{value}'; expected one of {}",
                    names.join(", ")
                ),
            )
        })
}

/// A packing of disks in a box, as `grainpack pack` writes it (`Packing.to_json`) and
/// `grainpack.read` reads it.
///
/// `x`, `y`, `r`, `drop_x` (mm) and `draw` are read-only numpy arrays viewing the packing's own
/// particles, one entry per disk in deposition order: no copy is made.
#[pyclass(frozen, module = "grainpack", name = "Packing")]
struct PyPacking {
    inner: Arc<grainpack::packing::Packing>,
}

// The arrays view `Vec<Particle>` with a stride of one particle, which must hold whole f64s.
const _: () = assert!(std::mem::size_of::<Particle>().is_multiple_of(8));
const _: () = assert!(std::mem::size_of::<usize>() == 8);

/// numpy's names of the element types (`__array_interface__`'s typestr), little-endian.
const F64: &str = "<f8";
const USIZE: &str = "<u8";
const I64: &str = "<i8";
const BOOL: &str = "|b1";

/// Memory numpy may view in place: `numpy.asarray` of it is an array over `address` (its
/// `__array_interface__`), read-only, whose base is this object, which holds the memory's
/// `owner` (a vector, or the packing). The arrays are made without the numpy C API, so the one
/// abi3 wheel works with every numpy.
#[pyclass(frozen, module = "grainpack")]
struct Column {
    address: usize,
    shape: Vec<usize>,
    /// Bytes between elements per axis; `None`: packed.
    strides: Option<Vec<usize>>,
    typestr: &'static str,
    /// Never read: held so that the memory lives as long as the arrays over it.
    #[allow(dead_code)]
    owner: Box<dyn std::any::Any + Send + Sync>,
}

/// A vector's element type as numpy names it.
trait Element: Send + Sync + 'static {
    const TYPESTR: &'static str;
}
impl Element for f64 {
    const TYPESTR: &'static str = F64;
}
impl Element for i64 {
    const TYPESTR: &'static str = I64;
}
impl Element for usize {
    const TYPESTR: &'static str = USIZE;
}
impl Element for bool {
    const TYPESTR: &'static str = BOOL;
}

impl Column {
    /// The vector, handed over whole (no copy).
    fn of<T: Element>(values: Vec<T>) -> Column {
        Column {
            address: values.as_ptr() as usize,
            shape: vec![values.len()],
            strides: None,
            typestr: T::TYPESTR,
            owner: Box::new(values),
        }
    }

    /// `numpy.asarray(self)`.
    fn into_array(self, py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
        let column = Bound::new(py, self)?;
        py.import("numpy")?.getattr("asarray")?.call1((column,))
    }
}

#[pymethods]
impl Column {
    /// numpy's array interface (version 3): the memory, its shape, strides and type.
    #[getter]
    fn __array_interface__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("version", 3)?;
        d.set_item("shape", PyTuple::new(py, &self.shape)?)?;
        d.set_item("typestr", self.typestr)?;
        // Read-only: the packing is shared (a forces run may be reading it on another thread).
        d.set_item("data", (self.address, true))?;
        match &self.strides {
            Some(s) => d.set_item("strides", PyTuple::new(py, s)?)?,
            None => d.set_item("strides", py.None())?,
        }
        Ok(d)
    }
}

impl PyPacking {
    /// A read-only array viewing one 8-byte field (`offset` bytes into a particle) of every
    /// particle, in place.
    fn field<'py>(
        &self,
        py: Python<'py>,
        offset: usize,
        typestr: &'static str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let particles = &self.inner.particles;
        let column = Column {
            address: particles.as_ptr() as usize + offset,
            shape: vec![particles.len()],
            strides: Some(vec![std::mem::size_of::<Particle>()]),
            typestr,
            owner: Box::new(self.inner.clone()),
        };
        column.into_array(py)
    }

    fn run(&self) -> Option<&grainpack::packing::RunInfo> {
        self.inner.run.as_ref()
    }
}

#[pymethods]
impl PyPacking {
    /// Centre x of every disk, mm (0 at the left wall).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, std::mem::offset_of!(Particle, x), F64)
    }

    /// Centre y of every disk, mm (0 at the floor).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, std::mem::offset_of!(Particle, y), F64)
    }

    /// Radius of every disk, mm.
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, std::mem::offset_of!(Particle, r), F64)
    }

    /// The drop point of every disk's draw, mm (before snapping and the wall rule).
    #[getter]
    fn drop_x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, std::mem::offset_of!(Particle, drop_x), F64)
    }

    /// The index of every disk's draw in the draw sequence (discarded trials count).
    #[getter]
    fn draw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, std::mem::offset_of!(Particle, draw), USIZE)
    }

    /// Draw indices of the discarded trials.
    #[getter]
    fn discarded<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Column::of(self.inner.discarded.clone()).into_array(py)
    }

    /// Draw indices of the disks that did not come to rest (rigid-body strategies).
    #[getter]
    fn unsettled<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Column::of(self.inner.unsettled.clone()).into_array(py)
    }

    /// The box: a dict of `width`, `height` (H) and `overfill` (ΔH), mm.
    #[getter]
    #[pyo3(name = "box")]
    fn box_spec(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        serialized(py, &self.inner.box_spec)
    }

    /// The method that made it (`envelope`, `rapier`, `rolling`, `lammps`), as the file records.
    #[getter]
    fn method(&self) -> String {
        self.inner.method.clone()
    }

    /// The strategy's parameters as the file records them (a dict), or None for a packing
    /// without its run.
    #[getter]
    fn parameters(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match self.run() {
            Some(run) => to_python(py, &run.parameters),
            None => Ok(py.None()),
        }
    }

    /// Where the draws came from (a dict of `grading`, `rng`, `seed`, `width`), or None when not
    /// known (a draws file without its origin, a hand-built packing).
    #[getter]
    fn draws(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match self.run().and_then(|r| r.draws.as_ref()) {
            Some(origin) => serialized(py, origin),
            None => Ok(py.None()),
        }
    }

    /// The whole run as the file records it (a dict: generator, draws, stop rule, parameters,
    /// stop reason, trials), or None for a packing without one.
    #[getter]
    fn run_info(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match self.run() {
            Some(run) => serialized(py, run),
            None => Ok(py.None()),
        }
    }

    /// Number of disks.
    fn __len__(&self) -> usize {
        self.inner.particles.len()
    }

    /// `<grainpack.Packing: N disks by METHOD in a W x H mm box>`.
    fn __repr__(&self) -> String {
        let b = &self.inner.box_spec;
        format!(
            "<grainpack.Packing: {} disks by {} in a {} x {} mm box>",
            self.inner.particles.len(),
            self.inner.method,
            num(b.width),
            num(b.height)
        )
    }

    /// Void ratio, contacts, coordination, fabric and grading (`grainpack analyze`), as a dict
    /// of plain numbers, lists and dicts under the keys of `analyze`'s JSON.
    ///
    /// `window`: `(x0, y0, x1, y1)` mm inside the box (default: the box). `tolerance`: detect
    /// contacts geometrically at this gap, mm; by default the file's contacts when it has them,
    /// else detected at the method's tolerance (as `analyze` does).
    #[pyo3(signature = (window=None, tolerance=None))]
    fn analyze(
        &self,
        py: Python<'_>,
        window: Option<(Mm, Mm, Mm, Mm)>,
        tolerance: Option<Mm>,
    ) -> PyResult<Py<PyAny>> {
        let packing = &*self.inner;
        let window = match window {
            Some((x0, y0, x1, y1)) => Window { x0, y0, x1, y1 },
            None => Window::of_box(&packing.box_spec),
        };
        let analysis = match tolerance {
            Some(t) => analyze_detected(packing, &window, t),
            None => analyze(packing, &window, default_contact_tolerance(packing)),
        }
        .map_err(|e| to_py(py, e.into()))?;
        serialized(py, &analysis)
    }

    /// The contacts (disk pairs, floor, walls) at `tolerance` mm (default: the method's, as
    /// `grainpack contacts`), as a dict of arrays: `a` (particle index), `b` (particle index,
    /// or FLOOR, LEFT, RIGHT: -1, -2, -3), `normal` (n × 2, unit, from a towards b), `gap` (mm,
    /// negative: overlap); and `tolerance`.
    #[pyo3(signature = (tolerance=None))]
    fn contacts(&self, py: Python<'_>, tolerance: Option<Mm>) -> PyResult<Py<PyAny>> {
        let packing = &*self.inner;
        let tolerance = tolerance.unwrap_or_else(|| default_contact_tolerance(packing));
        let contacts = grainpack::analysis::detect_contacts(packing, tolerance)
            .map_err(|e| to_py(py, e.into()))?;
        let dict = PyDict::new(py);
        let a: Vec<i64> = contacts.iter().map(|c| c.a as i64).collect();
        let b: Vec<i64> = contacts.iter().map(|c| target_code(c.b)).collect();
        let normal: Vec<[f64; 2]> = contacts.iter().map(|c| c.normal).collect();
        let gap: Vec<f64> = contacts.iter().map(|c| c.gap).collect();
        dict.set_item("a", Column::of(a).into_array(py)?)?;
        dict.set_item("b", Column::of(b).into_array(py)?)?;
        dict.set_item("normal", pairs(py, normal)?)?;
        dict.set_item("gap", Column::of(gap).into_array(py)?)?;
        dict.set_item("tolerance", tolerance)?;
        Ok(dict.into_any().unbind())
    }

    /// `grainpack check`'s verdict: is the packing overlap-free (to `tolerance` mm, default
    /// 1e-6), inside its box and finished? A dict: `passes` (bool), `verdict` (the lines `check`
    /// prints), `geometry` and `unsettled` (the report's JSON).
    #[pyo3(signature = (tolerance=None))]
    fn check(&self, py: Python<'_>, tolerance: Option<Mm>) -> PyResult<Py<PyAny>> {
        let report = check(&self.inner, tolerance.unwrap_or(DEFAULT_CHECK_TOLERANCE))
            .map_err(|e| to_py(py, e.into()))?;
        let dict = serialized(py, &report)?;
        let d = dict.bind(py).cast::<PyDict>()?;
        d.set_item("passes", report.passes())?;
        d.set_item("verdict", report.verdict())?;
        Ok(dict)
    }

    /// `grainpack check --physics`: does every disk stand when freed under gravity (rapier, or
    /// LAMMPS with `engine="lammps"`)? Keywords as the flags, defaults the library's
    /// (`PhysicsCheckParams`). Returns the report's JSON as a dict with `passes` and `verdict`.
    /// The GIL is released; Ctrl-C raises KeyboardInterrupt (the check finishes unseen).
    #[pyo3(signature = (*, engine=None, friction=None, wall_friction=None, threshold=None,
        time_limit=None, nudge=None, pile=None, ranks=None))]
    #[allow(clippy::too_many_arguments)]
    fn check_physics(
        &self,
        py: Python<'_>,
        engine: Option<&str>,
        friction: Option<f64>,
        wall_friction: Option<f64>,
        threshold: Option<Mm>,
        time_limit: Option<f64>,
        nudge: Option<Mm>,
        pile: Option<&str>,
        ranks: Option<usize>,
    ) -> PyResult<Py<PyAny>> {
        use grainpack::validate::Engine;
        let build = || -> Outcome<PhysicsCheckParams> {
            let defaults = PhysicsCheckParams::default();
            let engine = match engine {
                Some(e) => named("engine", e, &[Engine::Rapier, Engine::Lammps])?,
                None => defaults.engine,
            };
            if engine == Engine::Rapier && ranks.is_some_and(|n| n != 1) {
                return Err(keyword("ranks", "applies to engine lammps only"));
            }
            let params = PhysicsCheckParams {
                engine,
                friction: friction.unwrap_or(defaults.friction),
                wall_friction: wall_friction.or(defaults.wall_friction),
                threshold: threshold.unwrap_or(defaults.threshold),
                time_limit: time_limit.unwrap_or(defaults.time_limit),
                nudge: nudge.unwrap_or(defaults.nudge),
                pile: match pile {
                    Some(p) => named("pile", p, &[PileMode::Fixed, PileMode::Dynamic])?,
                    None => defaults.pile,
                },
                lammps: grainpack::lammps::LammpsParams {
                    ranks: ranks.unwrap_or(defaults.lammps.ranks),
                    ..defaults.lammps
                },
                ..defaults
            };
            params.validate()?;
            Ok(params)
        };
        let params = build().map_err(|f| to_py(py, f))?;
        let packing = self.inner.clone();
        let report = interruptible(py, move |_| Ok(check_physics(&packing, &params)?))?;
        let dict = serialized(py, &report)?;
        let d = dict.bind(py).cast::<PyDict>()?;
        d.set_item("passes", report.passes())?;
        d.set_item("verdict", report.verdict())?;
        Ok(dict)
    }

    /// Contact forces under self-weight (`grainpack forces`): can the pile stand, and on what
    /// friction? Keywords as the flags, defaults the library's (`ForceParams`: frictionless,
    /// quartz). With `least_friction=True`, searches μ*, the least friction at which it stands.
    ///
    /// Returns a dict: `feasible`, `verdict`, `mu_star` (None unless found), `summary` (the
    /// file's summary), and arrays per contact `a`, `b` (as `contacts`), `normal`, `gap`,
    /// `normal_force`, `tangential_force` (N/m), `at_limit`, and per disk `weight`, `load`.
    /// The GIL is released; Ctrl-C raises KeyboardInterrupt (the solve finishes unseen).
    #[pyo3(signature = (friction=None, least_friction=false, *, wall_friction=None,
        density=None, tolerance=None, max_iterations=None))]
    #[allow(clippy::too_many_arguments)]
    fn forces(
        &self,
        py: Python<'_>,
        friction: Option<f64>,
        least_friction: bool,
        wall_friction: Option<f64>,
        density: Option<f64>,
        tolerance: Option<Mm>,
        max_iterations: Option<u32>,
    ) -> PyResult<Py<PyAny>> {
        let defaults = ForceParams::default();
        let params = ForceParams {
            friction: friction.unwrap_or(defaults.friction),
            wall_friction: wall_friction.or(defaults.wall_friction),
            least_friction,
            density: density.unwrap_or(defaults.density),
            tolerance: tolerance.or(defaults.tolerance),
            max_iterations: max_iterations.unwrap_or(defaults.max_iterations),
        };
        let packing = self.inner.clone();
        let result = interruptible(py, move |_| Ok(forces(&packing, &params)?))?;
        let dict = PyDict::new(py);
        let summary = &result.summary;
        dict.set_item("feasible", summary.feasible)?;
        dict.set_item("verdict", &summary.verdict)?;
        dict.set_item("mu_star", summary.least_friction.as_ref().map(|l| l.mu))?;
        dict.set_item("summary", serialized(py, summary)?)?;
        let c = &result.contacts;
        let a: Vec<i64> = c.iter().map(|f| f.a as i64).collect();
        let b: Vec<i64> = c.iter().map(|f| target_code(f.b)).collect();
        dict.set_item("a", Column::of(a).into_array(py)?)?;
        dict.set_item("b", Column::of(b).into_array(py)?)?;
        dict.set_item("normal", pairs(py, c.iter().map(|f| f.normal).collect())?)?;
        let column = |f: fn(&grainpack::statics::ContactForce) -> f64| -> Vec<f64> {
            c.iter().map(f).collect()
        };
        dict.set_item("gap", Column::of(column(|f| f.gap_mm)).into_array(py)?)?;
        dict.set_item(
            "normal_force",
            Column::of(column(|f| f.normal_force)).into_array(py)?,
        )?;
        dict.set_item(
            "tangential_force",
            Column::of(column(|f| f.tangential_force)).into_array(py)?,
        )?;
        let at_limit: Vec<bool> = c.iter().map(|f| f.at_limit).collect();
        dict.set_item("at_limit", Column::of(at_limit).into_array(py)?)?;
        let weight: Vec<f64> = result.disks.iter().map(|d| d.weight).collect();
        let load: Vec<f64> = result.disks.iter().map(|d| d.load).collect();
        dict.set_item("weight", Column::of(weight).into_array(py)?)?;
        dict.set_item("load", Column::of(load).into_array(py)?)?;
        Ok(dict.into_any().unbind())
    }

    /// Writes the packing as `grainpack pack -o FILE` does (the same bytes for the same run).
    fn to_json(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let packing = self.inner.clone();
        py.detach(move || write_json(&packing, &path))
            .map_err(|e| to_py(py, e.into()))
    }
}

/// Writes `packing`'s JSON to `path` through the library's writer.
fn write_json(packing: &grainpack::packing::Packing, path: &Path) -> grainpack::error::Result<()> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(file);
    grainpack::io::write_packing_json(packing, &mut w).map_err(io)?;
    use std::io::Write;
    w.flush().map_err(io)?;
    w.into_inner()
        .map_err(|e| io(e.into_error()))?
        .sync_all()
        .map_err(io)
}

/// A contact's `b` as one integer: the particle's index, or FLOOR, LEFT, RIGHT (-1, -2, -3).
fn target_code(b: ContactTarget) -> i64 {
    match b {
        ContactTarget::Particle(j) => j as i64,
        ContactTarget::Floor => -1,
        ContactTarget::Left => -2,
        ContactTarget::Right => -3,
    }
}

/// An n × 2 array of `[x, y]` pairs: the vector's memory, handed over whole.
fn pairs(py: Python<'_>, pairs: Vec<[f64; 2]>) -> PyResult<Bound<'_, PyAny>> {
    let column = Column {
        address: pairs.as_ptr() as usize,
        shape: vec![pairs.len(), 2],
        strides: None,
        typestr: F64,
        owner: Box::new(pairs),
    };
    column.into_array(py)
}

/// The draws a run consumes: generated from a grading and a seed, or read from a draws file
/// (as `pack --draws`), with where they came from.
struct DrawInput {
    draws: Vec<Draw>,
    source: Option<grainpack::draws::DrawSource>,
    origin: Option<DrawOrigin>,
    draws_file: Option<String>,
    width: Mm,
}

/// `pack`'s draws and box width from its keywords, as the command line's `open_draws`: a
/// width given must be the draws file's; a file without its origin must fit the box.
fn open_draws(
    grading: Option<&str>,
    seed: Option<String>,
    rng: RngKind,
    draws: Option<&Path>,
    width: Option<Mm>,
) -> Outcome<DrawInput> {
    let default_width = BoxSpec::default().width;
    if let Some(w) = width {
        Error::check_length(grainpack::Parameter::Width, w, false)?;
    }
    if let Some(path) = draws {
        if grading.is_some() || seed.is_some() {
            return Err(keyword(
                "draws",
                "give grading and seed, or draws, not both",
            ));
        }
        let file = grainpack::io::read_draws(path)?;
        let width = file.width_for(path, width, default_width)?;
        file.check_drop_points(path, width)?;
        return Ok(DrawInput {
            draws: file.draws,
            source: None,
            origin: file.origin,
            draws_file: Some(path.display().to_string()),
            width,
        });
    }
    let width = width.unwrap_or(default_width);
    let (grading, seed) = match (grading, seed) {
        (Some(g), Some(s)) => (g, s),
        (Some(_), None) => {
            return Err(keyword(
                "seed",
                "grading needs a seed (N for rng pcg, \"X0,X1\" for rng konishi)",
            ))
        }
        _ => return Err(keyword("grading", "give grading and seed, or draws")),
    };
    let grading = grainpack::grading::Grading::from_preset_or_file_for_width(grading, width)?;
    let seed = Seed::parse(rng, &seed)?;
    let source = grainpack::draws::DrawSource::new(grading, seed, width)?;
    Ok(DrawInput {
        draws: Vec::new(),
        origin: Some(source.origin().clone()),
        source: Some(source),
        draws_file: None,
        width,
    })
}

/// `pack`'s keywords besides the draws: each `None` is the library's default, as a flag not
/// given is on the command line.
#[derive(Clone)]
struct PackOptions {
    method: String,
    pile: Option<PileMode>,
    reference: bool,
    height: Option<Mm>,
    overfill: Option<Mm>,
    max_discards: Option<usize>,
    max_particles: Option<usize>,
    dx: Option<Mm>,
    friction: Option<f64>,
    time_limit: Option<f64>,
    max_steps: Option<usize>,
    roll_off: Option<RollOff>,
    max_events: Option<usize>,
    contacts: bool,
}

impl PackOptions {
    /// The strategy the keywords name: a registry name (`rapier-dynamic`), or a method
    /// (`rapier`) with `pile` and `reference` choosing among its strategies as the flags do.
    fn kind(&self) -> Outcome<StrategyKind> {
        if let Ok(kind) = self.method.parse::<StrategyKind>() {
            let pile = match kind {
                StrategyKind::RapierFixed => Some(PileMode::Fixed),
                StrategyKind::RapierDynamic => Some(PileMode::Dynamic),
                _ => None,
            };
            if let (Some(named), Some(given)) = (pile, self.pile) {
                if named != given {
                    return Err(keyword(
                        "pile",
                        format!("contradicts method '{}'", self.method),
                    ));
                }
            }
            if self.reference && kind != StrategyKind::Envelope {
                return Err(keyword("reference", "applies to method envelope only"));
            }
            return Ok(if self.reference {
                StrategyKind::EnvelopeReference
            } else {
                kind
            });
        }
        let method: Method = self.method.parse().map_err(|_| {
            let names: Vec<&str> = StrategyKind::ALL
                .iter()
                .map(|k| k.name())
                .chain(["rapier"])
                .collect();
            keyword(
                "method",
                format!(
                    "unknown method '{}'; expected one of {}",
                    self.method,
                    names.join(", ")
                ),
            )
        })?;
        let defaults = StrategyParams::default();
        Ok(StrategyKind::of(
            method,
            self.pile.unwrap_or(defaults.rigid_body.pile),
            self.reference,
        ))
    }

    /// The strategies' parameters, the defaults but for the keywords given (as `pack`'s
    /// `params`), a keyword of another method refused by name (as `pack`'s flags are).
    fn params(&self, kind: StrategyKind) -> Outcome<StrategyParams> {
        let method = kind.method();
        let own: &[(&'static str, bool, &[Method])] = &[
            ("dx", self.dx.is_some(), &[Method::Envelope]),
            (
                "friction",
                self.friction.is_some(),
                &[Method::Rapier, Method::Lammps],
            ),
            ("pile", self.pile.is_some(), &[Method::Rapier]),
            ("max_steps", self.max_steps.is_some(), &[Method::Rapier]),
            ("time_limit", self.time_limit.is_some(), &[Method::Lammps]),
            ("roll_off", self.roll_off.is_some(), &[Method::Rolling]),
            ("max_events", self.max_events.is_some(), &[Method::Rolling]),
        ];
        for &(flag, given, methods) in own {
            if given && !methods.contains(&method) {
                let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
                let only = if names.len() == 1 { " only" } else { "" };
                return Err(keyword(
                    flag,
                    format!("applies to method {}{only}", names.join(" or ")),
                ));
            }
        }
        for (flag, count) in [
            ("max_steps", self.max_steps),
            ("max_events", self.max_events),
            ("max_discards", self.max_discards),
            ("max_particles", self.max_particles),
        ] {
            if count == Some(0) {
                return Err(keyword(flag, "must be a count of at least 1, got 0"));
            }
        }
        let defaults = StrategyParams::default();
        Ok(StrategyParams {
            envelope: EnvelopeParams {
                dx: self.dx.unwrap_or(defaults.envelope.dx),
            },
            rigid_body: RigidBodyParams {
                friction: self.friction.unwrap_or(defaults.rigid_body.friction),
                pile: self.pile.unwrap_or(defaults.rigid_body.pile),
                max_steps: self.max_steps.unwrap_or(defaults.rigid_body.max_steps),
                ..defaults.rigid_body
            },
            rolling: RollingParams {
                roll_off: self.roll_off.unwrap_or(defaults.rolling.roll_off),
                max_events: self.max_events.unwrap_or(defaults.rolling.max_events),
                ..defaults.rolling
            },
            lammps: LammpsDepositionParams {
                friction: self.friction.unwrap_or(defaults.lammps.friction),
                time_limit: self.time_limit.unwrap_or(defaults.lammps.time_limit),
                ..defaults.lammps
            },
        })
    }
}

/// The deposition of `pack`, on the worker thread: the same steps as `grainpack pack` (the
/// LAMMPS radii from the grading or the draws, the discards scaled with a wide box, the draws'
/// origin recorded, the contacts when asked), stopping between trials once `cancel` is set.
fn run_pack(
    options: PackOptions,
    mut input: DrawInput,
    cancel: &Cancel,
) -> Outcome<grainpack::packing::Packing> {
    let kind = options.kind()?;
    let mut params = options.params(kind)?;
    if kind == StrategyKind::Lammps {
        // LAMMPS' contact model is made for the run's radii: the grading's, else the draws'.
        let radii = match &input.origin {
            Some(origin) => radii_of(origin.grading.classes.iter().map(|c| c.diameter)),
            None => radii_of(input.draws.iter().map(|d| d.diameter)),
        };
        if let Some((r_min, r_max)) = radii {
            params.lammps.r_min = r_min;
            params.lammps.r_max = r_max;
        }
    }
    let mut strategy = kind.build(&params)?;
    let defaults = BoxSpec::default();
    let box_spec = BoxSpec {
        width: input.width,
        height: options.height.unwrap_or(defaults.height),
        overfill: options.overfill.unwrap_or(defaults.overfill),
    };
    box_spec.validate()?;
    if kind.method() == Method::Envelope {
        params.envelope.check_grid(box_spec.width)?;
    }
    // The paper's 10 discards fill its 250 mm box; a wider box gets proportionally more.
    let paper = (StopRule::default().max_discards, defaults.width);
    let max_discards = options.max_discards.unwrap_or_else(|| {
        if box_spec.width > paper.1 {
            scaled_discards(paper.0, paper.1, box_spec.width).min(MAX_DISCARDS)
        } else {
            paper.0
        }
    });
    let stop_rule = StopRule {
        max_discards,
        max_particles: options.max_particles,
    };
    // Ctrl-C ends the run at the next draw: an error the caller, who has already raised
    // KeyboardInterrupt, never sees.
    let interrupted = || Err(Error::Engine("interrupted".to_string()));
    let draws: Box<dyn Iterator<Item = grainpack::error::Result<Draw>> + Send> =
        match input.source.take() {
            Some(source) => Box::new(source),
            None => Box::new(std::mem::take(&mut input.draws).into_iter().map(Ok)),
        };
    let draws = draws.map(|d| if cancel.is_set() { interrupted() } else { d });
    let mut packing =
        deposit_with(&mut strategy, &box_spec, draws, &stop_rule, &mut |_| {})?.packing;
    if let Some(run) = packing.run.as_mut() {
        run.draws = input.origin;
        run.draws_file = input.draws_file;
    }
    if options.contacts {
        let tolerance = default_contact_tolerance(&packing);
        packing.contacts = Some(
            grainpack::analysis::detect_contacts(&packing, tolerance).map_err(|e| match e {
                Error::InvalidParameter { reason, .. } => keyword("contacts", reason.to_string()),
                other => other.into(),
            })?,
        );
        packing.contact_tolerance = Some(tolerance);
    }
    Ok(packing)
}

/// Forms a packing by sequential deposition, as `grainpack pack` does with the same flags: the
/// same disks, the same file once written (`Packing.to_json`).
///
/// The draws: `grading` (a preset, A, B or C, or a grading JSON file) with `seed` (an int for
/// `rng="pcg"`, the default, or "X0,X1" for `rng="konishi"`), or `draws`, a draws file from
/// `grainpack sample`. `method`: a strategy by its registry name (envelope, rapier-fixed,
/// rapier-dynamic, rolling, envelope-reference, lammps) or by its method with `pile` and
/// `reference` (rapier, as `--method`); default envelope, the paper's. Every other keyword is
/// `pack`'s flag of the same name (`max_discards` for `--max-discards`), with its default when
/// not given (`grainpack pack --help`); a keyword of another method is a ParameterError.
///
/// The GIL is released during the deposition; Ctrl-C raises KeyboardInterrupt within a draw.
#[pyfunction]
#[pyo3(signature = (grading=None, seed=None, method=None, *, rng=None, draws=None,
    width=None, height=None, overfill=None, max_discards=None, max_particles=None, dx=None,
    reference=false, friction=None, time_limit=None, pile=None, max_steps=None,
    roll_off=None, max_events=None, contacts=false))]
#[allow(clippy::too_many_arguments)]
fn pack(
    py: Python<'_>,
    grading: Option<PathBuf>,
    seed: Option<Bound<'_, PyAny>>,
    method: Option<String>,
    rng: Option<&str>,
    draws: Option<PathBuf>,
    width: Option<Mm>,
    height: Option<Mm>,
    overfill: Option<Mm>,
    max_discards: Option<usize>,
    max_particles: Option<usize>,
    dx: Option<Mm>,
    reference: bool,
    friction: Option<f64>,
    time_limit: Option<f64>,
    pile: Option<&str>,
    max_steps: Option<usize>,
    roll_off: Option<&str>,
    max_events: Option<usize>,
    contacts: bool,
) -> PyResult<PyPacking> {
    let seed = match seed {
        Some(s) => Some(s.str()?.to_string()),
        None => None,
    };
    let grading = grading.map(|g| g.to_string_lossy().into_owned());
    let prepared = (|| -> Outcome<(PackOptions, DrawInput)> {
        let rng = match rng {
            Some(r) => named("rng", r, &[RngKind::Pcg, RngKind::Konishi])?,
            None => RngKind::default(),
        };
        let options = PackOptions {
            method: method.unwrap_or_else(|| Method::default().name().to_string()),
            pile: match pile {
                Some(p) => Some(named("pile", p, &[PileMode::Fixed, PileMode::Dynamic])?),
                None => None,
            },
            reference,
            height,
            overfill,
            max_discards,
            max_particles,
            dx,
            friction,
            time_limit,
            max_steps,
            roll_off: match roll_off {
                Some(r) => Some(named("roll_off", r, &[RollOff::Right, RollOff::Left])?),
                None => None,
            },
            max_events,
            contacts,
        };
        // Checked before the draws are opened, as the command line checks its flags first.
        options.params(options.kind()?)?;
        let input = open_draws(grading.as_deref(), seed, rng, draws.as_deref(), width)?;
        Ok((options, input))
    })();
    let (options, input) = prepared.map_err(|f| to_py(py, f))?;
    let packing = interruptible(py, move |cancel| run_pack(options, input, cancel))?;
    Ok(PyPacking {
        inner: Arc::new(packing),
    })
}

/// Reads a packing file (`grainpack pack`'s JSON, or any packing file grainpack reads).
#[pyfunction]
fn read(py: Python<'_>, path: PathBuf) -> PyResult<PyPacking> {
    let packing = py
        .detach(|| grainpack::io::read_packing(&path))
        .map_err(|e| to_py(py, e.into()))?;
    Ok(PyPacking {
        inner: Arc::new(packing),
    })
}

/// A comparison's progress as lines on standard error, and the point where Ctrl-C stops it: the
/// start of each phase looks at the cancel flag and unwinds the run when it is set. Not a task's
/// tick, which the library calls holding the progress lock: unwinding there poisons it, and the
/// next tick's panic, in a destructor during that unwinding, aborts the process.
struct StopOnCancel(Cancel);

impl PhaseDisplay for StopOnCancel {
    fn start(&self, _phase: &str, _total: Option<usize>, _unit: &str) {
        if self.0.is_set() {
            std::panic::resume_unwind(Box::new(Cancelled));
        }
    }
    fn tick(&self) {}
    fn finish(&self) {}
}

/// Runs a comparison scenario (a TOML file, as `grainpack compare SCENARIO`) and writes its
/// report into `output_dir` (default: the scenario's own `output`), returning the path of the
/// report's `report.md`. `threads`: the comparison's threads (default: every core);
/// `friction`: the friction axis's values, as `--friction`. A scaling scenario times the
/// `grainpack` binary and is refused here: run `grainpack compare` for it.
///
/// The GIL is released; Ctrl-C raises KeyboardInterrupt at once, writes no report, and stops
/// the runs at the start of the next phase of the comparison.
#[pyfunction]
#[pyo3(signature = (scenario_path, output_dir=None, *, threads=None, friction=None))]
fn compare(
    py: Python<'_>,
    scenario_path: PathBuf,
    output_dir: Option<PathBuf>,
    threads: Option<usize>,
    friction: Option<Vec<f64>>,
) -> PyResult<String> {
    let report = interruptible(py, move |cancel| {
        let text = grainpack::io::read_text(&scenario_path)?;
        if grainpack::compare::scaling::ScalingScenario::is_scaling_toml(&text) {
            return Err(keyword("scenario_path",
                "is a scaling scenario, which times the grainpack binary: run `grainpack compare` for it",
            ));
        }
        let mut scenario = Scenario::from_toml(&text, &scenario_path)?;
        if let Some(values) = friction {
            scenario.set_friction(values)?;
        }
        let output = output_dir.unwrap_or_else(|| scenario.output_dir());
        grainpack::io::command_line::check_report_folder("--output", &output)?;
        let threads = match threads {
            Some(0) => return Err(keyword("threads", "must be at least 1, got 0")),
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| keyword("threads", e.to_string()))?;
        let progress =
            Progress::new(ProgressMode::Bars).with_display(Box::new(StopOnCancel(cancel.clone())));
        let comparison = pool.install(|| run_scenario(&scenario, &progress))?;
        if cancel.is_set() {
            std::panic::resume_unwind(Box::new(Cancelled));
        }
        grainpack::report::write_comparison(&comparison, &output)?;
        Ok(output.join("report.md"))
    })?;
    Ok(report.display().to_string())
}

/// The native module: `pack`, `read`, `compare` and `Packing`, re-exported by `grainpack`.
#[pymodule]
fn _grainpack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(pack, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_class::<PyPacking>()?;
    m.add("FLOOR", target_code(ContactTarget::Floor))?;
    m.add("LEFT", target_code(ContactTarget::Left))?;
    m.add("RIGHT", target_code(ContactTarget::Right))?;
    m.add(
        "STRATEGIES",
        StrategyKind::ALL
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
