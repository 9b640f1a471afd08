//! The packing: the box, the deposited disks in deposition order, and the file format that other
//! tools rely on (`grainpack-packing/1`).
//!
//! ## References
//! Konishi (1971) §3: the box has its origin at the bottom-left corner, x to the right and y up,
//! width B = 250 mm and prescribed height H = 125 mm; disks may stick out above H by up to ΔH
//! before they are discarded (the stop rule, see [`crate::deposition`]).

use crate::parameter::Parameter;
use serde::{Deserialize, Serialize};

use crate::draws::DrawOrigin;
use crate::error::{length_problem, num, Error, Result, MAX_MM};
use crate::geometry::Disk;
use crate::Mm;

/// The `format` value of packing files.
pub const PACKING_FORMAT: &str = "grainpack-packing/1";

/// How far a contact normal's length may differ from 1.
pub const NORMAL_LENGTH_TOLERANCE: f64 = 1e-6;

/// The box: floor at y = 0, walls at x = 0 and x = width; H and ΔH of the stop rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// B, mm (default 250, the paper's).
    pub width: Mm,
    /// H, the prescribed height, mm (default 125).
    pub height: Mm,
    /// ΔH: how far above H a disk's top may reach before it is discarded, mm (default 10).
    pub overfill: Mm,
}

impl Default for BoxSpec {
    fn default() -> Self {
        BoxSpec {
            width: 250.0,
            height: 125.0,
            overfill: 10.0,
        }
    }
}

impl BoxSpec {
    /// Checks each dimension is positive (ΔH: non-negative), finite and at most
    /// [`crate::error::MAX_MM`], naming the flag.
    pub fn validate(&self) -> Result<()> {
        Error::check_length(Parameter::Width, self.width, false)?;
        Error::check_length(Parameter::Height, self.height, false)?;
        Error::check_length(Parameter::Overfill, self.overfill, true)
    }

    /// The highest a disk's top may reach: H + ΔH.
    pub fn ceiling(&self) -> Mm {
        self.height + self.overfill
    }

    /// The wall rule of §3: a disk whose drop point is within r of a wall slides down the wall.
    pub fn clamp_to_walls(&self, x: Mm, r: Mm) -> Mm {
        x.clamp(r, self.width - r)
    }
}

/// A deposited disk with where it came from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particle {
    /// Centre x, mm (0 at the left wall).
    pub x: Mm,
    /// Centre y, mm (0 at the floor).
    pub y: Mm,
    /// Radius, mm.
    pub r: Mm,
    /// The drop point of its draw, mm (before snapping and the wall rule).
    pub drop_x: Mm,
    /// Index of its draw in the draw sequence (counting discarded trials).
    pub draw: usize,
}

impl Particle {
    /// Its disk: centre and radius.
    pub fn disk(&self) -> Disk {
        Disk::new(self.x, self.y, self.r)
    }

    /// Its centre.
    pub fn centre(&self) -> crate::geometry::Point {
        crate::geometry::Point::new(self.x, self.y)
    }
}

/// The most contacts [`detect_contacts`](crate::analysis::detect_contacts) lists per disk on
/// average, and the most contacts between particles a packing file may list per particle: a
/// packing of non-overlapping disks has at most about 10 within one diameter; more means a
/// heavily overlapping file, and the list would grow as N².
pub const MAX_CONTACTS_PER_DISK: usize = 32;

/// What a contact's second body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ContactTarget {
    /// Another particle, by its index in `particles`.
    Particle(usize),
    /// The floor, y = 0.
    Floor,
    /// The left wall, x = 0.
    Left,
    /// The right wall, x = width.
    Right,
}

impl Serialize for ContactTarget {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            ContactTarget::Particle(j) => s.serialize_u64(*j as u64),
            ContactTarget::Floor => s.serialize_str("floor"),
            ContactTarget::Left => s.serialize_str("left"),
            ContactTarget::Right => s.serialize_str("right"),
        }
    }
}

impl<'de> Deserialize<'de> for ContactTarget {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Index(usize),
            Name(String),
        }
        match Raw::deserialize(d)? {
            Raw::Index(j) => Ok(ContactTarget::Particle(j)),
            Raw::Name(n) => match n.as_str() {
                "floor" => Ok(ContactTarget::Floor),
                "left" => Ok(ContactTarget::Left),
                "right" => Ok(ContactTarget::Right),
                other => Err(serde::de::Error::custom(format!(
                    "expected a particle index, \"floor\", \"left\" or \"right\", got \"{other}\""
                ))),
            },
        }
    }
}

/// A contact between particle `a` and `b`, with the unit normal from `a` towards `b` and the gap
/// between the surfaces (negative: overlap).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// The first particle, by index (for a pair, the lower index).
    pub a: usize,
    /// What it touches: a later particle, the floor or a wall.
    pub b: ContactTarget,
    /// Unit normal from `a` towards `b`.
    pub normal: [f64; 2],
    /// mm; negative means overlap.
    pub gap: Mm,
}

/// Why a deposition run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// `--max-discards` disks were discarded (the paper's rule).
    MaxDiscards,
    /// A draws file ran out.
    DrawsExhausted,
    /// `--max-particles` were deposited.
    MaxParticles,
}

/// How a packing was made: enough to repeat the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// The program and version that wrote the file, e.g. `grainpack 0.1.0`.
    pub generator: String,
    /// Grading, generator and seed of the draws, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draws: Option<DrawOrigin>,
    /// The draws file the run consumed, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draws_file: Option<String>,
    /// The stop rule the run had (a run stopped at the particle limit records it).
    pub stop_rule: StopRule,
    /// The strategy's parameters (`--dx`, time step, ...): a small tree, read within
    /// [`MAX_PARAMETER_VALUES`] values, and typed by [`crate::io::read_packing`] for the
    /// strategies grainpack knows.
    #[serde(deserialize_with = "bounded_parameters")]
    pub parameters: serde_json::Value,
    /// Which rule ended the run.
    pub stop_reason: StopReason,
    /// Trials consumed (deposited + discarded).
    pub trials: usize,
}

/// The most values (numbers, strings, entries of arrays and objects) `run.parameters` may hold:
/// the strategies record a dozen; an untyped tree of a 51 MB array took 1.5 GB to read.
pub const MAX_PARAMETER_VALUES: usize = 256;

/// How deep `run.parameters` may nest, and how long its strings may be (bytes).
const MAX_PARAMETER_DEPTH: usize = 4;
const MAX_PARAMETER_TEXT: usize = 256;

/// Reads `run.parameters` as a JSON tree of at most [`MAX_PARAMETER_VALUES`] values, refusing it
/// as soon as it grows past that, so memory stays bounded whatever the file holds.
fn bounded_parameters<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<serde_json::Value, D::Error> {
    let budget = std::cell::Cell::new(MAX_PARAMETER_VALUES);
    serde::de::DeserializeSeed::deserialize(
        BoundedValue {
            depth: 0,
            budget: &budget,
        },
        d,
    )
}

/// One value of [`bounded_parameters`], charged to the shared budget.
#[derive(Clone, Copy)]
struct BoundedValue<'a> {
    depth: usize,
    budget: &'a std::cell::Cell<usize>,
}

impl BoundedValue<'_> {
    fn charge<E: serde::de::Error>(self) -> std::result::Result<(), E> {
        match self.budget.get().checked_sub(1) {
            Some(left) => {
                self.budget.set(left);
                Ok(())
            }
            None => Err(E::custom(format!(
                "holds more than {MAX_PARAMETER_VALUES} values; a strategy's parameters are a few numbers"
            ))),
        }
    }

    fn inner<E: serde::de::Error>(self) -> std::result::Result<Self, E> {
        if self.depth >= MAX_PARAMETER_DEPTH {
            return Err(E::custom(format!(
                "nests deeper than {MAX_PARAMETER_DEPTH} levels; a strategy's parameters are a few numbers"
            )));
        }
        Ok(BoundedValue {
            depth: self.depth + 1,
            ..self
        })
    }
}

impl<'de> serde::de::DeserializeSeed<'de> for BoundedValue<'_> {
    type Value = serde_json::Value;
    fn deserialize<D: serde::Deserializer<'de>>(
        self,
        d: D,
    ) -> std::result::Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for BoundedValue<'_> {
    type Value = serde_json::Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a strategy's parameters (a small JSON value)")
    }

    fn visit_bool<E: serde::de::Error>(self, v: bool) -> std::result::Result<Self::Value, E> {
        self.charge()?;
        Ok(v.into())
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
        self.charge()?;
        Ok(v.into())
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
        self.charge()?;
        Ok(v.into())
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
        self.charge()?;
        Ok(serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, Into::into))
    }
    fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<Self::Value, E> {
        self.charge()?;
        if v.len() > MAX_PARAMETER_TEXT {
            return Err(E::custom(format!(
                "holds a string of {} bytes (at most {MAX_PARAMETER_TEXT})",
                v.len()
            )));
        }
        Ok(v.into())
    }
    fn visit_unit<E: serde::de::Error>(self) -> std::result::Result<Self::Value, E> {
        self.charge()?;
        Ok(serde_json::Value::Null)
    }
    fn visit_none<E: serde::de::Error>(self) -> std::result::Result<Self::Value, E> {
        self.visit_unit()
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut seq: A,
    ) -> std::result::Result<Self::Value, A::Error> {
        self.charge()?;
        let inner = self.inner()?;
        let mut items = Vec::new();
        while let Some(v) = seq.next_element_seed(inner)? {
            items.push(v);
        }
        Ok(serde_json::Value::Array(items))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<Self::Value, A::Error> {
        self.charge()?;
        let inner = self.inner()?;
        let mut entries = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if key.len() > MAX_PARAMETER_TEXT {
                return Err(serde::de::Error::custom(format!(
                    "has a key of {} bytes (at most {MAX_PARAMETER_TEXT})",
                    key.len()
                )));
            }
            let value = map.next_value_seed(inner)?;
            entries.insert(key, value);
        }
        Ok(serde_json::Value::Object(entries))
    }
}

/// A packing file's content. Unknown fields are refused at every level, as in the other files.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Packing {
    /// `grainpack-packing/1` ([`PACKING_FORMAT`]).
    pub format: String,
    /// The strategy that made it (`envelope`, `rapier`, ...).
    pub method: String,
    /// The box it was deposited in.
    #[serde(rename = "box")]
    pub box_spec: BoxSpec,
    /// In deposition order.
    pub particles: Vec<Particle>,
    /// Draw indices of discarded trials.
    #[serde(default)]
    pub discarded: Vec<usize>,
    /// Draw indices of disks that did not come to rest (rigid-body strategies).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unsettled: Vec<usize>,
    /// How the run went: its generator, draws, stop rule, parameters and trials (`None` for a
    /// hand-built packing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<RunInfo>,
    /// Detected contacts, when a contact detection has been run on the packing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<Contact>>,
    /// The gap below which two surfaces counted as touching in `contacts`, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_tolerance: Option<Mm>,
}

/// The discard count of the paper's stop rule carried over to a box of `width`: `discards` in a
/// box `reference_width` wide, scaled with the width (at least 1). With a fixed count a wide box
/// stops as soon as a few local heaps reach H + ΔH, half empty elsewhere (`pack --grading A
/// --seed 1 --width 2000` with 10 discards: 212 disks and e = 0.65; with 80, 266 and 0.37).
pub fn scaled_discards(discards: usize, reference_width: Mm, width: Mm) -> usize {
    ((discards as f64 * width / reference_width).round() as usize).max(1)
}

/// How every command names a disk: `particle 13 (draw 15)`, its index in `particles` and the
/// trial of the draw sequence it came from (discarded trials count, so the two differ once a
/// disk has been discarded).
pub fn disk_label(particle: usize, draw: usize) -> String {
    format!("particle {particle} (draw {draw})")
}

impl Packing {
    /// Whether the pile moved as disks arrived (rapier's dynamic pile, as `run.parameters.pile`
    /// records it), so that its disks are no longer where the disks before them held them, and
    /// the deposition order is not the order in which they support each other.
    pub fn pile_moved(&self) -> bool {
        self.run
            .as_ref()
            .and_then(|r| r.parameters.get("pile"))
            .and_then(|p| p.as_str())
            == Some("dynamic")
    }

    /// [`disk_label`] of particle `i`.
    pub fn label(&self, i: usize) -> String {
        disk_label(i, self.particles.get(i).map_or(i, |p| p.draw))
    }

    /// [`disk_label`] of the particle drawn at `draw` (`draw N` if no particle has it).
    pub fn label_of_draw(&self, draw: usize) -> String {
        match self.particles.iter().position(|p| p.draw == draw) {
            Some(i) => disk_label(i, draw),
            None => format!("draw {draw}"),
        }
    }

    /// The labels of `draws`, comma-separated.
    pub fn labels_of_draws(&self, draws: &[usize]) -> String {
        draws
            .iter()
            .map(|&d| self.label_of_draw(d))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// An empty packing of `method` in `box_spec`.
    pub fn new(method: &str, box_spec: BoxSpec) -> Self {
        Packing {
            format: PACKING_FORMAT.to_string(),
            method: method.to_string(),
            box_spec,
            particles: Vec::new(),
            discarded: Vec::new(),
            unsettled: Vec::new(),
            run: None,
            contacts: None,
            contact_tolerance: None,
        }
    }

    /// The disks, in deposition order.
    pub fn disks(&self) -> Vec<Disk> {
        self.particles.iter().map(Particle::disk).collect()
    }

    /// Checks what a file could get wrong: the format tag, the box, finite positive numbers,
    /// unique draw indices, unsettled draws that are particles, contacts that refer to existing
    /// particles with unit normals and finite gaps, each pair once and at most
    /// [`MAX_CONTACTS_PER_DISK`] particle pairs per particle, and a positive
    /// `run.parameters.dx`. A packing in memory that fails is an [`Error::InvalidPacking`]
    /// naming the field; read from a file, the reader names the file instead
    /// ([`Error::InvalidFile`]).
    pub fn validate(&self) -> Result<()> {
        let bad = |field: String, reason: String| Error::InvalidPacking { field, reason };
        if self.format != PACKING_FORMAT {
            return Err(bad(
                "format".into(),
                format!("expected \"{PACKING_FORMAT}\", got \"{}\"", self.format),
            ));
        }
        for (field, v, allow_zero) in [
            ("box.width", self.box_spec.width, false),
            ("box.height", self.box_spec.height, false),
            ("box.overfill", self.box_spec.overfill, true),
        ] {
            if let Some(reason) = length_problem(v, allow_zero) {
                return Err(bad(field.into(), reason));
            }
        }
        for (i, p) in self.particles.iter().enumerate() {
            // The command line's limit on lengths holds for coordinates too: beyond it the
            // solver's index and the pictures overflow.
            for (name, v) in [("x", p.x), ("y", p.y), ("drop_x", p.drop_x)] {
                if !(v.is_finite() && v.abs() <= MAX_MM) {
                    return Err(bad(
                        format!("particles[{i}].{name}"),
                        format!(
                            "must be a finite number of mm within ±{}, got {}",
                            num(MAX_MM),
                            num(v)
                        ),
                    ));
                }
            }
            if let Some(reason) = length_problem(p.r, false) {
                return Err(bad(format!("particles[{i}].r"), reason));
            }
        }
        // Sorted rather than hashed: a tenth of the time at 10⁶ disks (files list them in order).
        let mut draws: Vec<usize> = self.particles.iter().map(|p| p.draw).collect();
        draws.sort_unstable();
        if draws.windows(2).any(|w| w[0] == w[1]) {
            let mut seen = std::collections::HashSet::new();
            if let Some((i, p)) =
                (self.particles.iter().enumerate()).find(|(_, p)| !seen.insert(p.draw))
            {
                return Err(bad(
                    format!("particles[{i}].draw"),
                    format!("draw {} appears twice", p.draw),
                ));
            }
        }
        let is_particle = |d: &usize| draws.binary_search(d).is_ok();
        for (i, d) in self.discarded.iter().enumerate() {
            if is_particle(d) {
                return Err(bad(
                    format!("discarded[{i}]"),
                    format!("draw {d} is also a deposited particle"),
                ));
            }
        }
        for (i, d) in self.unsettled.iter().enumerate() {
            if !is_particle(d) {
                return Err(bad(
                    format!("unsettled[{i}]"),
                    format!("draw {d} is not a particle in the file"),
                ));
            }
        }
        if let Some(contacts) = &self.contacts {
            let n = self.particles.len();
            // A hand-edited list could hold N² pairs: the detector's bound holds for a file's too.
            let pairs = contacts
                .iter()
                .filter(|c| matches!(c.b, ContactTarget::Particle(_)))
                .count();
            let most = MAX_CONTACTS_PER_DISK;
            if pairs > most.saturating_mul(n) {
                return Err(bad(
                    "contacts".into(),
                    format!(
                        "{pairs} contacts between particles, more than {most} per particle ({n} particles)"
                    ),
                ));
            }
            // Each pair once, in either order: a repeat would be counted twice (coordination,
            // fabric, the statics' unknowns).
            let mut seen = std::collections::HashMap::with_capacity(contacts.len());
            for (i, c) in contacts.iter().enumerate() {
                let key = match c.b {
                    ContactTarget::Particle(j) => (c.a.min(j), ContactTarget::Particle(c.a.max(j))),
                    wall => (c.a, wall),
                };
                if let Some(first) = seen.insert(key, i) {
                    return Err(bad(
                        format!("contacts[{i}]"),
                        format!("duplicates contacts[{first}]: each pair is listed once"),
                    ));
                }
                if c.b == ContactTarget::Particle(c.a) {
                    return Err(bad(
                        format!("contacts[{i}]"),
                        format!("is a contact of particle {} with itself", c.a),
                    ));
                }
                let b_ok = match c.b {
                    ContactTarget::Particle(j) => j < n,
                    _ => true,
                };
                if c.a >= n || !b_ok {
                    return Err(bad(
                        format!("contacts[{i}]"),
                        format!("refers to a particle that is not in the file ({n} particles)"),
                    ));
                }
                let [nx, ny] = c.normal;
                let length = nx.hypot(ny);
                if !(length.is_finite() && (length - 1.0).abs() <= NORMAL_LENGTH_TOLERANCE) {
                    return Err(bad(
                        format!("contacts[{i}].normal"),
                        format!(
                            "must be a unit vector, got [{}, {}] of length {}",
                            num(nx),
                            num(ny),
                            num(length)
                        ),
                    ));
                }
                if !c.gap.is_finite() {
                    return Err(bad(
                        format!("contacts[{i}].gap"),
                        format!("must be finite, got {}", num(c.gap)),
                    ));
                }
            }
        }
        if let Some(t) = self.contact_tolerance {
            if let Some(reason) = length_problem(t, true) {
                return Err(bad("contact_tolerance".into(), reason));
            }
        }
        // The envelope's Δx is the default contact tolerance of its packings.
        if let Some(dx) = self.run.as_ref().and_then(|r| r.parameters.get("dx")) {
            let problem = match dx.as_f64() {
                Some(v) => length_problem(v, false),
                None => Some(format!("must be a positive number of mm, got {dx}")),
            };
            if let Some(reason) = problem {
                return Err(bad("run.parameters.dx".into(), reason));
            }
        }
        Ok(())
    }
}

/// The stop rule's limits (`--max-discards`, `--max-particles`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopRule {
    /// Stop once this many disks have been discarded (default 10, the paper's).
    pub max_discards: usize,
    /// Stop once this many disks have been deposited (default: no limit).
    pub max_particles: Option<usize>,
}

impl Default for StopRule {
    fn default() -> Self {
        StopRule {
            max_discards: 10,
            max_particles: None,
        }
    }
}

/// The most disks a packing may hold (`--max-particles`, and where no count is given): at the
/// limit a packing file is about 1 GB, and `analyze`, `check` and `render` stay within a few GB
/// (docs/manual.md, Limits). Without it a 1 mm grading in a tall box grew until the allocator aborted.
pub const MAX_PARTICLES: usize = 10_000_000;

/// The largest discard count (`--max-discards`, a scenario's `max_discards`).
pub const MAX_DISCARDS: usize = 1_000_000;

impl StopRule {
    /// Checks both counts against their bounds: at least 1, at most [`MAX_DISCARDS`] and
    /// [`MAX_PARTICLES`].
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_DISCARDS).contains(&self.max_discards) {
            return Err(Error::invalid(
                Parameter::MaxDiscards,
                format!("must be within 1-{MAX_DISCARDS}, got {}", self.max_discards),
            ));
        }
        match self.max_particles {
            Some(0) => Err(Error::invalid(
                Parameter::MaxParticles,
                "must be at least 1",
            )),
            Some(n) if n > MAX_PARTICLES => Err(Error::invalid(
                Parameter::MaxParticles,
                format!("must be at most {MAX_PARTICLES}, got {n}"),
            )),
            _ => Ok(()),
        }
    }

    /// The deposited disks after which the run stops: `max_particles`, else [`MAX_PARTICLES`].
    pub fn particle_limit(&self) -> usize {
        self.max_particles.unwrap_or(MAX_PARTICLES)
    }
}
