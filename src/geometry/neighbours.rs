//! The one neighbour search of the packings: every pair of disks whose surfaces are closer than
//! a gap, for the overlap check, contact detection and the static-support count.
//!
//! A hierarchy of uniform grids, one per power-of-two cell size: a disk lives in the grid whose
//! cells are the smallest power of two at least its diameter plus the gap, keyed by its centre.
//! A disk looks for partners in the 3 × 3 cells around it in its own grid and in every coarser
//! one, whose cells are at least as wide as both diameters plus the gap, so no pair is missed and
//! each is found once. The cost does not depend on the spread of sizes: one r = 10⁶ mm disk among
//! 40,000 of 1 mm sits alone in its coarse grid instead of making every cell 2·10⁶ mm wide. It is
//! linear in the disks as long as the disks do not pile on each other; a heap (thousands of
//! coincident disks) would make it quadratic, so the candidates are counted and the search stops
//! at [`MAX_CANDIDATES_PER_DISK`] per disk.

use std::ops::ControlFlow;

use super::Disk;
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
struct Keyed {
    key: (i32, i64, i64),
    index: usize,
    disk: Disk,
}

fn cell_size(level: i32) -> f64 {
    2f64.powi(level)
}

fn cell_of(d: &Disk, size: f64) -> (i64, i64) {
    ((d.x / size).floor() as i64, (d.y / size).floor() as i64)
}

fn search(
    disks: &[Disk],
    max_gap: Mm,
    mut budget: usize,
    mut f: impl FnMut(usize, usize, Mm, Mm) -> ControlFlow<()>,
) -> ControlFlow<()> {
    let gap = max_gap.max(0.0);
    let levels: Vec<i32> = disks.iter().map(|d| level(d.r, gap)).collect();
    // The disks sorted by (level, cell), with their geometry beside the key: the cells of one
    // column (level, cx) are consecutive, so the three cells cy − 1..=cy + 1 of a column are one
    // run, found by a binary search, and its candidates are read in order rather than from all
    // over `disks` (at 10⁶ disks the scattered reads were most of the search). No hash map: at
    // 10⁷ disks one took about 700 MB.
    let mut keyed: Vec<Keyed> = disks
        .iter()
        .zip(&levels)
        .enumerate()
        .map(|(i, (d, &l))| Keyed {
            key: {
                let (cx, cy) = cell_of(d, cell_size(l));
                (l, cx, cy)
            },
            index: i,
            disk: *d,
        })
        .collect();
    keyed.sort_unstable_by_key(|e| (e.key, e.index));
    let mut occupied: Vec<i32> = levels.clone();
    occupied.sort_unstable();
    occupied.dedup();
    // Each occupied level with its cell size, computed once rather than per disk and level.
    let occupied: Vec<(i32, f64)> = occupied.into_iter().map(|l| (l, cell_size(l))).collect();
    // The disks are visited in cell order, so each query's runs lie near the last query's at
    // the same level and column offset: a gallop from there finds them in a few probes, where a
    // binary search over the whole array missed the cache at every probe (most of the search at
    // 10⁶ disks).
    let mut hints: Vec<[usize; 3]> = vec![[0; 3]; occupied.len()];
    for (position, entry) in keyed.iter().enumerate() {
        let (i, d) = (entry.index, &entry.disk);
        let own = entry.key.0;
        for (slot, &(level, size)) in occupied.iter().enumerate().filter(|&(_, l)| l.0 >= own) {
            let (cx, cy) = cell_of(d, size);
            let (y0, y1) = (cy.saturating_sub(1), cy.saturating_add(1));
            let columns = [cx.saturating_sub(1), cx, cx.saturating_add(1)];
            let mut runs = [0..0, 0..0, 0..0];
            for (k, &gx) in columns.iter().enumerate() {
                // In its own level a disk looks only forward in the sorted order: the disks
                // after it in its own cell, the cell above, and the next column's three cells;
                // every pair of the level lies in one of those of its earlier disk, so each is
                // found once and half the candidates are never read.
                if level == own && k == 0 {
                    continue;
                }
                let from = partition_from(&keyed, hints[slot][k], |e| e.key < (level, gx, y0));
                let to = partition_from(&keyed, from, |e| e.key <= (level, gx, y1));
                hints[slot][k] = from;
                runs[k] = if level == own && k == 1 {
                    position + 1..to
                } else {
                    from..to
                };
            }
            for run in runs {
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
