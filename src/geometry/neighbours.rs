//! The one neighbour search of the packings: every pair of disks whose surfaces are closer than
//! a gap, for the overlap check, contact detection and the static-support count.
//!
//! A hierarchy of uniform grids, one per power-of-two cell size: a disk lives in the grid whose
//! cells are the smallest power of two at least its diameter plus the gap, keyed by its centre.
//! A disk looks for partners in the 3 × 3 cells around it in its own grid and in every coarser
//! one, whose cells are at least as wide as both diameters plus the gap, so no pair is missed and
//! each is found once. A level's cells are tabled (where each one's disks begin) when its
//! bounding box has few empty cells, as a pile's has, and galloped through otherwise. The cost does not depend on the spread of sizes: one r = 10⁶ mm disk among
//! 40,000 of 1 mm sits alone in its coarse grid instead of making every cell 2·10⁶ mm wide. It is
//! linear in the disks as long as the disks do not pile on each other; a heap (thousands of
//! coincident disks) would make it quadratic, so the candidates are counted and the search stops
//! at [`MAX_CANDIDATES_PER_DISK`] per disk.

use std::ops::ControlFlow;

use super::{ByDisk, Disk};
use crate::Mm;

/// The most candidate pairs the search tests per disk on average before it stops. A packing of
/// non-overlapping disks has at most 25 centres in a cell of its grid (centres at least a
/// quarter cell apart), so about 10 candidates per disk and grid level; 512 is reached only by
/// disks heaped on one another (or a gap of many diameters, whose contacts the contact rule
/// refuses anyway).
pub const MAX_CANDIDATES_PER_DISK: usize = 512;

/// The finest cell, as a power of two (2⁻³⁰ mm ≈ 1e-9 mm, the packings' resolution): smaller
/// disks share its cells, and cell indices of coordinates up to ±10⁶ mm stay far inside i64.
const MIN_LEVEL: i32 = -30;

/// Calls `f(i, j, gap)` for every pair i < j whose surfaces are closer than `max_gap` (mm).
/// For packings the program made itself (no heaps): the candidate bound does not apply.
pub(crate) fn for_each_close_pair(
    disks: &[Disk],
    max_gap: Mm,
    mut f: impl FnMut(usize, usize, Mm),
) {
    let _ = search(disks, max_gap, usize::MAX, |i, j, gap, _| {
        f(i, j, gap);
        ControlFlow::Continue(())
    });
}

/// [`for_each_close_pair`] that stops as soon as `f` breaks, or once it has tested
/// [`MAX_CANDIDATES_PER_DISK`] candidates per disk (a heap of overlapping disks): a search with a
/// bounded output need not visit the N² pairs of a heap. `f(i, j, gap, distance)` also gets the
/// centre distance the gap came from (`gap = distance − r_i − r_j`, bit for bit), so that a
/// caller needing it does not take the square root again.
pub(crate) fn try_for_each_close_pair(
    disks: &[Disk],
    max_gap: Mm,
    f: impl FnMut(usize, usize, Mm, Mm) -> ControlFlow<()>,
) -> ControlFlow<()> {
    let budget = MAX_CANDIDATES_PER_DISK.saturating_mul(disks.len().max(1));
    search(disks, max_gap, budget, f)
}

/// The grid level of a disk of radius `r`: the least k ≥ [`MIN_LEVEL`] with 2^k ≥ 2r + gap.
fn level(r: Mm, gap: Mm) -> i32 {
    let size = 2.0 * r + gap;
    if size.is_nan() || size <= 0.0 {
        return MIN_LEVEL;
    }
    if size.is_infinite() {
        return i32::MAX;
    }
    let mut k = (size.log2().ceil() as i32).max(MIN_LEVEL);
    // log2 may round across a power of two.
    while cell_size(k) < size {
        k += 1;
    }
    k
}

/// The partition point of `less` in `keyed` (sorted so that `less` holds on a prefix), found by
/// galloping from `hint` in either direction: O(log distance) probes, all near the hint.
fn partition_from(keyed: &[Keyed], hint: usize, less: impl Fn(&Keyed) -> bool) -> usize {
    let n = keyed.len();
    let h = hint.min(n);
    let (lo, hi) = if h < n && less(&keyed[h]) {
        let (mut lo, mut step) = (h + 1, 1);
        loop {
            let probe = h.saturating_add(step);
            if probe >= n || !less(&keyed[probe]) {
                break (lo, probe.min(n));
            }
            lo = probe + 1;
            step *= 2;
        }
    } else {
        let (mut hi, mut step) = (h, 1);
        loop {
            if step > h {
                break (0, hi);
            }
            let probe = h - step;
            if less(&keyed[probe]) {
                break (probe + 1, hi);
            }
            hi = probe;
            step *= 2;
        }
    };
    lo + keyed[lo..hi].partition_point(less)
}

/// A disk with its grid key, in the search's sorted order.
#[derive(Clone, Copy)]
struct Keyed {
    /// (level, row, column): each level's cells row by row, so the three cells of a row around a
    /// disk are one run.
    key: (i32, i64, i64),
    index: usize,
    disk: Disk,
}

fn cell_size(level: i32) -> f64 {
    2f64.powi(level)
}

/// A disk's cell as (row, column).
fn cell_of(d: &Disk, size: f64) -> (i64, i64) {
    ((d.y / size).floor() as i64, (d.x / size).floor() as i64)
}

/// A level's cells can be tabled while there are at most this many per disk of the level (plus
/// [`DENSE_EXTRA_CELLS`]): a pile in a box has one or two, so its table is a few bytes a disk,
/// while a few small disks strewn over a large box fall back to galloping.
const DENSE_CELLS_PER_DISK: usize = 4;
const DENSE_EXTRA_CELLS: usize = 1024;

/// Where a level's runs are found: a table of every cell of the level's bounding box, or
/// galloping through the sorted disks.
enum Runs {
    /// `start[(row − row0) · columns + (column − column0)]` is the position of the cell's first
    /// disk in the sorted order, with one more entry that ends the last cell.
    Table {
        row0: i64,
        rows: i64,
        column0: i64,
        columns: i64,
        start: Vec<usize>,
    },
    /// The last run found in each of the three rows, where the next search starts.
    Gallop { hints: [usize; 3] },
}

impl Runs {
    /// Sorts one level's disks, `level` (at `from` in the whole order), by (row, column, index)
    /// and indexes them: a table where the level's bounding box has at most
    /// `dense_limit(disks)` cells, found by counting the disks of each cell (O(n), where the
    /// comparison sort of all the disks was a twentieth of a 10⁶-disk `forces` run), else a
    /// comparison sort and galloping.
    fn sort(level: &mut [Keyed], from: usize, dense_limit: impl Fn(usize) -> usize) -> Self {
        let table = Self::table_shape(level, dense_limit);
        let Some((row0, rows, column0, columns, cells)) = table else {
            level.sort_unstable_by_key(|e| (e.key, e.index));
            return Runs::Gallop { hints: [from; 3] };
        };
        // By row-major cell number, each cell in the order the level's disks arrive (index
        // order); `start` in the whole order.
        let cell = |e: &Keyed| ((e.key.1 - row0) * columns + (e.key.2 - column0)) as usize;
        let by_cell = ByDisk::new(cells, level.iter().map(|e| (cell(e), *e)));
        let start = by_cell.starts().iter().map(|s| from + s).collect();
        level.copy_from_slice(&by_cell.into_items());
        Runs::Table {
            row0,
            rows,
            column0,
            columns,
            start,
        }
    }

    /// (row0, rows, column0, columns, cells) of the level's bounding box in cells, where a
    /// table of them is small enough.
    fn table_shape(
        level: &[Keyed],
        dense_limit: impl Fn(usize) -> usize,
    ) -> Option<(i64, i64, i64, i64, usize)> {
        let (mut row0, mut row1) = (i64::MAX, i64::MIN);
        let (mut column0, mut column1) = (i64::MAX, i64::MIN);
        for e in level {
            (row0, row1) = (row0.min(e.key.1), row1.max(e.key.1));
            (column0, column1) = (column0.min(e.key.2), column1.max(e.key.2));
        }
        let span = |a: i64, b: i64| b.checked_sub(a).and_then(|d| d.checked_add(1));
        let (rows, columns) = (span(row0, row1)?, span(column0, column1)?);
        let cells = usize::try_from(rows.checked_mul(columns)?).ok()?;
        (cells <= dense_limit(level.len())).then_some((row0, rows, column0, columns, cells))
    }

    /// The positions of the level's disks in `row`, columns `c0..=c1`; `slot` (0 to 2) names the
    /// row among the three a disk looks in, for the gallop's hint.
    fn run(
        &mut self,
        keyed: &[Keyed],
        level: i32,
        slot: usize,
        row: i64,
        (c0, c1): (i64, i64),
    ) -> std::ops::Range<usize> {
        match self {
            Runs::Table {
                row0,
                rows,
                column0,
                columns,
                start,
            } => {
                let (c0, c1) = (c0.max(*column0), c1.min(*column0 + *columns - 1));
                let r = row.checked_sub(*row0).filter(|r| (0..*rows).contains(r));
                let Some(r) = r.filter(|_| c0 <= c1) else {
                    return 0..0;
                };
                // Within the table: r < rows and column0 ≤ c0 ≤ c1 < column0 + columns.
                let cell = |c: i64| (r * *columns + (c - *column0)) as usize;
                start[cell(c0)]..start[cell(c1) + 1]
            }
            Runs::Gallop { hints } => {
                let from = partition_from(keyed, hints[slot], |e| e.key < (level, row, c0));
                let to = partition_from(keyed, from, |e| e.key <= (level, row, c1));
                hints[slot] = from;
                from..to
            }
        }
    }
}

fn search(
    disks: &[Disk],
    max_gap: Mm,
    budget: usize,
    f: impl FnMut(usize, usize, Mm, Mm) -> ControlFlow<()>,
) -> ControlFlow<()> {
    search_with(disks, max_gap, budget, f, |n| {
        n.saturating_mul(DENSE_CELLS_PER_DISK)
            .saturating_add(DENSE_EXTRA_CELLS)
    })
}

/// [`search`] with the largest cell table of a level of n disks given by `dense_limit(n)`.
fn search_with(
    disks: &[Disk],
    max_gap: Mm,
    mut budget: usize,
    mut f: impl FnMut(usize, usize, Mm, Mm) -> ControlFlow<()>,
    dense_limit: impl Fn(usize) -> usize,
) -> ControlFlow<()> {
    let gap = max_gap.max(0.0);
    // The disks sorted by (level, row, column), with their geometry beside the key: the three
    // cells of a row around a disk are consecutive, one run, and its candidates are read in
    // order rather than from all over `disks` (at 10⁶ disks the scattered reads were most of
    // the search). No hash map: at 10⁷ disks one took about 700 MB.
    let keyed: Vec<Keyed> = disks
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let l = level(d.r, gap);
            let (cy, cx) = cell_of(d, cell_size(l));
            Keyed {
                key: (l, cy, cx),
                index: i,
                disk: *d,
            }
        })
        .collect();
    // By level first, counting the disks of each (few levels: a pile of grading A has two),
    // keeping index order within each; then each level by cell.
    let mut occupied: Vec<i32> = keyed.iter().map(|e| e.key.0).collect();
    occupied.sort_unstable();
    occupied.dedup();
    let slot_of = |e: &Keyed| occupied.partition_point(|&l| l < e.key.0);
    let by_level = ByDisk::new(occupied.len(), keyed.iter().map(|e| (slot_of(e), *e)));
    drop(keyed);
    let ends = by_level.starts().to_vec();
    let mut keyed = by_level.into_items();
    // Each occupied level with its cell size and its runs, computed once rather than per disk.
    let mut levels: Vec<(i32, f64, Runs)> = Vec::with_capacity(occupied.len());
    for (k, &l) in occupied.iter().enumerate() {
        let (from, to) = (ends[k], ends[k + 1]);
        let runs = Runs::sort(&mut keyed[from..to], from, &dense_limit);
        levels.push((l, cell_size(l), runs));
    }
    for (position, entry) in keyed.iter().enumerate() {
        let (i, d) = (entry.index, &entry.disk);
        let own = entry.key.0;
        let first = levels.partition_point(|l| l.0 < own);
        for (level, size, runs) in &mut levels[first..] {
            let (level, size) = (*level, *size);
            let (cy, cx) = cell_of(d, size);
            let (left, right) = (cx.saturating_sub(1), cx.saturating_add(1));
            let mut found = [0..0, 0..0, 0..0];
            if level == own {
                // In its own level a disk looks only forward in the sorted order: the disks
                // after it in its own cell, the next cell of its row, and the row above; every
                // pair of the level lies in one of those of its earlier disk, so each is found
                // once and half the candidates are never read.
                let row = runs.run(&keyed, level, 1, cy, (cx, right));
                found[1] = position + 1..row.end;
                if let Some(above) = cy.checked_add(1) {
                    found[2] = runs.run(&keyed, level, 2, above, (left, right));
                }
            } else {
                for (slot, run) in found.iter_mut().enumerate() {
                    // Rows cy − 1, cy, cy + 1, those that exist.
                    if let Some(row) = cy.checked_add(slot as i64 - 1) {
                        *run = runs.run(&keyed, level, slot, row, (left, right));
                    }
                }
            }
            for run in found {
                for other in &keyed[run] {
                    let j = other.index;
                    if budget == 0 {
                        return ControlFlow::Break(());
                    }
                    budget -= 1;
                    let (da, db) = (d, &other.disk);
                    // Squared distance first: most candidates are far, and hypot is dear.
                    let reach = da.r + db.r + gap;
                    let (dx, dy) = (da.x - db.x, da.y - db.y);
                    if dx * dx + dy * dy > reach * reach * (1.0 + 1e-9) {
                        continue;
                    }
                    // Disk::gap's arithmetic (hypot is exact under a change of sign), from the
                    // lower index.
                    let distance = dx.hypot(dy);
                    let (a, b, g) = if i < j {
                        (i, j, distance - da.r - db.r)
                    } else {
                        (j, i, distance - db.r - da.r)
                    };
                    if g < max_gap {
                        f(a, b, g, distance)?;
                    }
                }
            }
        }
    }
    ControlFlow::Continue(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every close pair, by table and by gallop, against a scan of all pairs: a pile of touching
    /// disks of two levels (rows of equal disks, some smaller between them) and a scatter.
    #[test]
    fn tables_and_gallops_find_the_same_pairs_as_a_scan_of_every_pair() {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut disks = Vec::new();
        for row in 0..12 {
            for k in 0..30 {
                let r = if (row + k) % 3 == 0 { 4.0 } else { 10.0 };
                disks.push(Disk::new(
                    20.0 * k as f64 + 10.0,
                    19.0 * row as f64 + 10.0,
                    r,
                ));
            }
        }
        for _ in 0..300 {
            disks.push(Disk::new(
                600.0 * next(),
                240.0 * next(),
                0.5 + 12.0 * next(),
            ));
        }
        for gap in [0.0, 0.3, 5.0] {
            let mut all = Vec::new();
            for i in 0..disks.len() {
                for j in i + 1..disks.len() {
                    if disks[i].gap(&disks[j]) < gap {
                        all.push((i, j));
                    }
                }
            }
            let pairs = |limit: fn(usize) -> usize| {
                let mut found = Vec::new();
                let _ = search_with(
                    &disks,
                    gap,
                    usize::MAX,
                    |i, j, _, _| {
                        found.push((i, j));
                        ControlFlow::Continue(())
                    },
                    limit,
                );
                found.sort_unstable();
                found
            };
            assert!(!all.is_empty());
            assert_eq!(pairs(|_| usize::MAX), all, "tables, gap {gap}");
            assert_eq!(pairs(|_| 0), all, "gallops, gap {gap}");
        }
    }
}
