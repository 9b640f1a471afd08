//! Reading LAMMPS' output back: `write_dump … custom … id x y` files, and the results file the
//! decks write with `print` (one line per run, in a format of grainpack's own).

use std::path::Path;

use crate::error::{Error, Result};
use crate::geometry::Point;

/// The centres in a dump of `atoms` atoms with IDs 1..=atoms, by ID − 1; `None` for an atom the
/// dump lacks (lost: it left the simulated domain).
pub(crate) fn read_centres(path: &Path, atoms: usize) -> Result<Vec<Option<Point>>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let bad = |reason: String| Error::Engine(format!("{}: {reason}", path.display()));
    let mut lines = text.lines();
    lines
        .by_ref()
        .find(|l| l.starts_with("ITEM: ATOMS"))
        .filter(|l| l.split_whitespace().skip(2).eq(["id", "x", "y"]))
        .ok_or_else(|| bad("no `ITEM: ATOMS id x y` section".into()))?;
    let mut centres = vec![None; atoms];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let [id, x, y] = fields[..] else {
            return Err(bad(format!("line `{line}`: expected id x y")));
        };
        let id: usize = id
            .parse()
            .ok()
            .filter(|&id| (1..=atoms).contains(&id))
            .ok_or_else(|| bad(format!("atom id {id} outside 1..={atoms}")))?;
        let number = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| bad(format!("atom {id}: `{s}` is not a number")))
        };
        if centres[id - 1]
            .replace(Point::new(number(x)?, number(y)?))
            .is_some()
        {
            return Err(bad(format!("atom {id} listed twice")));
        }
    }
    Ok(centres)
}

/// One line of a deck's results file: its words after the first, when the first is `kind`.
pub(crate) fn read_results(path: &Path, kind: &str) -> Result<Vec<Vec<String>>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(text
        .lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            (words.next() == Some(kind)).then(|| words.map(str::to_string).collect())
        })
        .collect())
}
