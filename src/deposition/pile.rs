//! The pile a new disk falls onto, and the one spatial index every strategy queries it through.
//!
//! Deposited disks are kept in deposition order and indexed by **columns of x**, each column
//! holding its disks sorted by the height of their tops. Two facts make a query cost a handful of
//! disks in wide and tall boxes alike:
//! - a disk of radius r at abscissa x can only touch disks whose centres lie within r + r_max of
//!   x, so only the few columns within that reach are read (wide boxes);
//! - a pile disk k can raise the highest boundary line at most to top_k + r (its offset circle's
//!   crest), so each column is read from its highest top downwards and left as soon as no lower
//!   top can beat the best value found: in a tall box only the column's top surface is read.
//!
//! The maximum over disks does not depend on the order they are visited in, and every candidate
//! is evaluated with the very expression of [`highest_boundary_line`], so the indexed
//! [`Pile::highest_boundary_line`] is bit-identical to that full scan (a test checks it).
//!
//! Memory is O(N + B / w) for N disks and columns of width w (the first disk's diameter, widened
//! when a disk more than four times as wide comes, but no more than [`MAX_COLUMNS`] columns
//! across the box).
//!
//! ## References
//! Konishi (1971) §3 ("highest boundary line": every deposited disk offset outward by the new
//! disk's radius, the highest of the offset curves kept at each x).

use std::sync::atomic::{AtomicU64, Ordering};

use crate::geometry::{Disk, Point};
use crate::packing::{BoxSpec, Packing, Particle};
use crate::Mm;

/// The most columns the index lays across a box: bounds its memory (about 6 MB of empty
/// columns) whatever the box and disk sizes.
pub const MAX_COLUMNS: usize = 1 << 18;

/// The highest boundary line for a disk of radius `r` at abscissa `x`, by a full scan of `disks`:
/// the floor offset r, or the highest offset circle
/// y_k + sqrt((r + r_k)² − (x − x_k)²) of the disks with |x − x_k| ≤ r + r_k.
///
/// This is the readable specification; [`Pile::highest_boundary_line`] is the indexed version
/// the strategies use, bit-identical to it.
pub fn highest_boundary_line(disks: &[Disk], r: Mm, x: Mm) -> Mm {
    disks
        .iter()
        .filter_map(|k| offset_circle_height(k, r, x))
        .fold(r, f64::max)
}

/// The height of disk `k`'s offset circle (radius r + r_k, upper half) at abscissa `x`, where it
/// reaches x: the height at which a disk of radius `r` centred on x touches `k` from above.
#[inline]
pub fn offset_circle_height(k: &Disk, r: Mm, x: Mm) -> Option<Mm> {
    let reach = r + k.r;
    let dx = x - k.x;
    (dx.abs() <= reach).then(|| k.y + (reach * reach - dx * dx).sqrt())
}

/// One disk in a column of the index and where it is in the pile. 32 bytes (a cache line holds
/// two): its top, for the sort and the pruning, is computed again (one addition) rather than
/// stored. Not aligned to 32: the aligned allocation copies a column at every growth, and
/// cachegrind counted more misses with it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Entry {
    index: usize,
    disk: Disk,
}

impl Entry {
    #[inline]
    fn top(&self) -> Mm {
        self.disk.top()
    }
}

/// Columns of x, each sorted by ascending top.
#[derive(Clone, Debug, Default, PartialEq)]
struct ColumnIndex {
    /// Column width, mm; 0 until the first disk sets it.
    width: Mm,
    /// 1 / width: a column is found by a product, not a division (any monotone map of x to
    /// columns will do).
    inv_width: Mm,
    columns: Vec<Vec<Entry>>,
    /// The last column's number, as the clamp of [`ColumnIndex::column_of`] reads it (converting
    /// `columns.len()` at each call cost a few per cent of a rolling deposition's instructions).
    last_column: f64,
    /// The largest radius indexed, mm.
    r_max: Mm,
}

impl ColumnIndex {
    fn column_of(&self, x: Mm) -> usize {
        let c = x * self.inv_width;
        // The cast truncates, which is the floor for c > 0: no libm call; clamped first, so the
        // cast to u32 (MAX_COLUMNS fits) needs no saturating sequence. The clamp is a plain
        // comparison (one `minsd`): `f64::min` spends instructions on a NaN neither side is.
        if c > 0.0 {
            let last = self.last_column;
            (if c < last { c } else { last }) as u32 as usize
        } else {
            0
        }
    }

    /// Lays columns about `diameter` wide across the box and puts the indexed disks back, in the
    /// order they came, so the layout is what indexing them at that width from the start gives.
    fn lay_out(&mut self, box_spec: &BoxSpec, diameter: Mm) {
        let count = (box_spec.width / diameter)
            .ceil()
            .clamp(1.0, MAX_COLUMNS as f64);
        let mut entries: Vec<Entry> = self.columns.drain(..).flatten().collect();
        entries.sort_unstable_by_key(|e| e.index);
        self.width = box_spec.width / count;
        self.inv_width = 1.0 / self.width;
        self.columns = vec![Vec::new(); count as usize];
        self.last_column = count - 1.0;
        for e in entries {
            self.put(e);
        }
    }

    fn insert(&mut self, box_spec: &BoxSpec, index: usize, disk: Disk) {
        // Columns as wide as the first disk (at most), laid out again as wide as a disk whose
        // radius is more than twice the width: a query reads the columns within r + r_max, so
        // columns much narrower than the largest disk would make it read thousands (a 0.001 mm
        // first draw before disks of 20 mm). A lay-out leaves the width above the disk's radius,
        // so the width more than doubles each time (at most log2(MAX_COLUMNS) lay-outs), and it
        // always ends between a quarter of the largest diameter and the whole.
        if self.columns.is_empty() || disk.r > 2.0 * self.width {
            self.lay_out(box_spec, 2.0 * disk.r);
        }
        self.r_max = self.r_max.max(disk.r);
        self.put(Entry { index, disk });
    }

    fn put(&mut self, entry: Entry) {
        let top = entry.top();
        let column = self.column_of(entry.disk.x);
        let column = &mut self.columns[column];
        // Later disks mostly lie on top: look for the insertion point from the end, and search
        // only when it is not within a few entries of it.
        let mut at = column.len();
        while at > 0 && column[at - 1].top() > top {
            at -= 1;
            if column.len() - at > 8 {
                at = column[..at].partition_point(|e| e.top() <= top);
                break;
            }
        }
        column.insert(at, entry);
    }

    /// Takes disk `index`, indexed as `disk`, out of its column.
    fn take(&mut self, index: usize, disk: &Disk) {
        let column = self.column_of(disk.x);
        let entries = &mut self.columns[column];
        // Equal tops are few: from the first of them, the entry is found in a step or two.
        let from = entries.partition_point(|e| e.top() < disk.top());
        let at = from
            + entries[from..]
                .iter()
                .position(|e| e.index == index)
                .expect("an indexed disk is in its column");
        entries.remove(at);
    }

    /// The columns that hold every disk whose centre lies in [x0, x1].
    fn columns_over(&self, x0: Mm, x1: Mm) -> &[Vec<Entry>] {
        match self.column_range(x0, x1) {
            Some((c0, c1)) => &self.columns[c0..=c1],
            None => &[],
        }
    }

    /// The first and last of [`ColumnIndex::columns_over`], `None` when there are none.
    fn column_range(&self, x0: Mm, x1: Mm) -> Option<(usize, usize)> {
        if self.columns.is_empty() || x1 < x0 {
            return None;
        }
        Some((self.column_of(x0), self.column_of(x1)))
    }
}

/// `column.partition_point(|e| e.top() <= y)` (or `< y` when `strict`), searched from the top
/// down: queries come from the pile's surface, so the answer is near the end and this costs
/// O(log of its distance from the top) instead of O(log of the column's length), which keeps the
/// cost of a query flat as tall piles grow.
#[inline(always)]
fn split_from_top(column: &[Entry], y: Mm, strict: bool) -> usize {
    split_below(column, column.len(), y, strict)
}

/// [`split_from_top`] of `column[..n]`: the split of a lower y searched from a higher one's.
/// Inlined, so that `strict` is a constant at each call.
#[inline(always)]
fn split_below(column: &[Entry], n: usize, y: Mm, strict: bool) -> usize {
    let below = |e: &Entry| if strict { e.top() < y } else { e.top() <= y };
    // The split is mostly within a few entries of the top: stepped down to first, which costs
    // less than a gallop's bookkeeping (column[..i] are below y once column[i - 1] is).
    let mut lo = n;
    for _ in 0..4 {
        if lo == 0 || below(&column[lo - 1]) {
            return lo;
        }
        lo -= 1;
    }
    // Then gallop down until an entry below y is found.
    let (mut hi, mut step) = (lo, 4);
    while lo > 0 && !below(&column[lo - 1]) {
        hi = lo - 1;
        lo = lo.saturating_sub(step);
        step *= 2;
    }
    // column[..lo] are below y (sorted), column[hi..] are not: the split lies in [lo, hi].
    lo + column[lo..hi].partition_point(below)
}

/// Whether `best` is beyond anything a disk with crest `crest` could reach, with a margin far
/// above rounding so the pruning never drops a candidate the full scan would pick.
#[inline]
fn beyond(best: Mm, crest: Mm) -> bool {
    best > crest + crest.abs() * 1e-12
}

/// The first disk a disk falling down a line meets ([`Pile::first_contact_within`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstContact {
    /// The falling disk's centre height where it touches the disk, mm.
    pub y: Mm,
    /// The disk's index in [`Pile::disks`].
    pub index: usize,
    /// The disk, as the index holds it (no read of the pile's own array, a cache miss in a large
    /// pile).
    pub disk: Disk,
    /// The highest such height among the other disks read, mm, a disk whose offset circle misses
    /// the line by at most the window counting at its centre's height (−∞: none). Exact when it
    /// is within the window of `y`; otherwise some value more than the window below `y`, the
    /// disks further down being left unread.
    pub runner_up: Mm,
}

/// A reading of columns, from each one's highest top down, for [`Pile::first_contact_within`]
/// and [`Pile::highest_boundary_line_by`]: the best contact so far (−∞ and `None` before one),
/// the value a disk must be able to reach to be read, and the runner-up.
struct Scan<'a> {
    best_y: Mm,
    best: Option<&'a Entry>,
    prune: Mm,
    runner_up: Mm,
}

impl<'a> Scan<'a> {
    /// No contact yet, and nothing pruned.
    fn new() -> Self {
        Scan {
            best_y: f64::NEG_INFINITY,
            best: None,
            prune: f64::NEG_INFINITY,
            runner_up: f64::NEG_INFINITY,
        }
    }

    /// Takes `e`, touched at height `y`, as the best when strictly higher (the first of equal
    /// heights is kept); the other becomes a runner-up. Comparisons, not `f64::max`: no value
    /// here is NaN, and the NaN handling cost instructions on every disk read.
    #[inline(always)]
    fn offer(&mut self, y: Mm, e: &'a Entry) {
        if y > self.best_y {
            if self.best_y > self.runner_up {
                self.runner_up = self.best_y;
            }
            self.best_y = y;
            self.best = Some(e);
            if y > self.prune {
                self.prune = y;
            }
        } else if y > self.runner_up {
            self.runner_up = y;
        }
    }

    /// Reads `column` (a column's slice, ascending tops) from its highest top down, and leaves
    /// it where no lower top can come within `window` of what a disk must reach: each disk's
    /// offset height at `x` for a disk of radius `r`, at most `ceiling`. With no window, the
    /// runner-up is not needed and the column is left where no lower top can beat the best.
    #[inline(always)]
    fn read(&mut self, column: &'a [Entry], r: Mm, x: Mm, ceiling: Mm, window: Mm) {
        for e in column.iter().rev() {
            if beyond(self.prune - window, e.top() + r) {
                break;
            }
            match offset_circle_height(&e.disk, r, x) {
                Some(y) if y <= ceiling => self.offer(y, e),
                Some(_) => {}
                None => {
                    if window > 0.0
                        && (x - e.disk.x).abs() <= r + e.disk.r + window
                        && e.disk.y <= ceiling
                        && e.disk.y > self.runner_up
                    {
                        self.runner_up = e.disk.y;
                    }
                }
            }
        }
    }
}

/// The next [`Lineage`] drawn.
static NEXT_LINEAGE: AtomicU64 = AtomicU64::new(1);

/// Which history a pile has: kept while it only grows, new when its disks move or it is
/// cloned (the clone may then grow otherwise). Not part of the pile's value: two piles of the
/// same disks are equal whatever their histories.
#[derive(Debug)]
struct Lineage(u64);

impl Lineage {
    fn fresh() -> Self {
        Lineage(NEXT_LINEAGE.fetch_add(1, Ordering::Relaxed))
    }
}

impl Clone for Lineage {
    fn clone(&self) -> Self {
        Lineage::fresh()
    }
}

impl PartialEq for Lineage {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The deposited disks a new disk falls onto, in deposition order, their box, and the index.
#[derive(Clone, Debug, PartialEq)]
pub struct Pile {
    /// The box the pile stands in.
    pub box_spec: BoxSpec,
    disks: Vec<Disk>,
    index: ColumnIndex,
    lineage: Lineage,
}

impl Pile {
    /// No disks yet: the bare floor of `box_spec`.
    pub fn empty(box_spec: BoxSpec) -> Self {
        Pile {
            box_spec,
            disks: Vec::new(),
            index: ColumnIndex::default(),
            lineage: Lineage::fresh(),
        }
    }

    /// A pile of `disks`, in that order.
    pub fn from_disks(box_spec: BoxSpec, disks: impl IntoIterator<Item = Disk>) -> Self {
        let mut pile = Pile::empty(box_spec);
        for d in disks {
            pile.push(d);
        }
        pile
    }

    /// The first `count` disks of a packing, as the pile its next disk fell onto.
    pub fn from_packing_prefix(packing: &Packing, count: usize) -> Self {
        Pile::from_disks(
            packing.box_spec,
            packing.particles[..count].iter().map(Particle::disk),
        )
    }

    /// The disks, in deposition order.
    pub fn disks(&self) -> &[Disk] {
        &self.disks
    }

    /// How many disks it holds.
    pub fn len(&self) -> usize {
        self.disks.len()
    }

    /// Whether it holds no disk.
    pub fn is_empty(&self) -> bool {
        self.disks.is_empty()
    }

    /// An id that stays the same while the pile only grows ([`Pile::push`]) and changes when its
    /// disks move or it is cloned: a strategy that cached what it learned from
    /// `disks()[..n]` may keep it, and learn only the disks after n, while the lineage is the
    /// one it saw.
    pub fn lineage(&self) -> u64 {
        self.lineage.0
    }

    /// The largest radius in the pile, mm (0 when empty).
    pub fn r_max(&self) -> Mm {
        self.index.r_max
    }

    /// Deposits `disk` on top of the pile.
    pub fn push(&mut self, disk: Disk) {
        self.index.insert(&self.box_spec, self.disks.len(), disk);
        self.disks.push(disk);
    }

    /// Moves disks (a pile that rearranges: the rigid-body strategy's dynamic pile): `f` is given
    /// each disk with its index, and the index is rebuilt.
    pub fn move_disks(&mut self, mut f: impl FnMut(usize, &mut Disk)) {
        for (i, d) in self.disks.iter_mut().enumerate() {
            f(i, d);
        }
        self.index = ColumnIndex::default();
        for (i, d) in self.disks.iter().enumerate() {
            self.index.insert(&self.box_spec, i, *d);
        }
        self.lineage = Lineage::fresh();
    }

    /// Moves disk `i` to the centre of `to` (its radius stays): O(1) in the pile's size but for
    /// the shift within its column, so that moving k disks costs O(k) where
    /// [`Pile::move_disks`] rebuilds the whole index.
    pub fn move_disk(&mut self, i: usize, to: Point) {
        let old = self.disks[i];
        let disk = Disk::at(to, old.r);
        self.index.take(i, &old);
        self.index.put(Entry { index: i, disk });
        self.disks[i] = disk;
        self.lineage = Lineage::fresh();
    }

    /// Where a physics strategy releases a disk of radius `r` dropped at `drop_x`: clamped
    /// between the walls, `gap` mm above the highest boundary line there (rapier's
    /// [`RigidBodyParams::release_gap`](crate::deposition::RigidBodyParams::release_gap), LAMMPS'
    /// the same), so that every engine starts each disk from the same point on the same pile.
    pub fn release_point(&self, r: Mm, drop_x: Mm, gap: Mm) -> Point {
        let x = self.box_spec.clamp_to_walls(drop_x, r);
        Point::new(x, self.highest_boundary_line(r, x) + gap)
    }

    /// The highest boundary line for a disk of radius `r` at abscissa `x`: bit-identical to
    /// [`highest_boundary_line`] over [`Pile::disks`], from the columns within reach only.
    pub fn highest_boundary_line(&self, r: Mm, x: Mm) -> Mm {
        self.highest_boundary_line_by(r, x).0
    }

    /// [`Pile::highest_boundary_line`] and the pile disk whose offset circle gives it (`None`:
    /// the floor; one of them where several give the same value).
    pub fn highest_boundary_line_by(&self, r: Mm, x: Mm) -> (Mm, Option<usize>) {
        let index = &self.index;
        if index.columns.is_empty() {
            return (r, None);
        }
        let reach = r + index.r_max;
        let (c0, c1) = (index.column_of(x - reach), index.column_of(x + reach));
        let columns = &index.columns[c0..=c1];
        // From the floor's offset, r, which a disk must beat.
        let mut scan = Scan {
            best_y: r,
            prune: r,
            ..Scan::new()
        };
        // The column under x first: its top surface is the likeliest to hold the maximum, and
        // the higher the best value found, the less of the other columns is read.
        let centre = index.column_of(x) - c0;
        scan.read(&columns[centre], r, x, f64::INFINITY, 0.0);
        for (i, column) in columns.iter().enumerate() {
            if i != centre {
                scan.read(column, r, x, f64::INFINITY, 0.0);
            }
        }
        (scan.best_y, scan.best.map(|e| e.index))
    }

    /// Whether pile disk `k`'s offset circle (radius r + r_k) gives the highest boundary line at
    /// every x in [`xa`, `xb`] where it is evaluated, bit for bit: the line is then
    /// [`offset_circle_height`] of `k` there, with no query of the pile per point.
    ///
    /// The computed height of a disk's offset circle is monotone in the computed |x − x_j| on
    /// either side of its centre (each rounded operation is monotone), so over [xa, xb] it is
    /// highest at x_j clamped to the interval, and k's is lowest at one end. If every other disk
    /// stays below k's lower end there, and so does the floor, the maximum at every point of the
    /// interval is k's own value, whichever points are evaluated. Read like
    /// [`Pile::highest_boundary_line`]: each column within reach from its highest top down.
    pub fn offset_circle_is_highest_over(&self, k: usize, r: Mm, xa: Mm, xb: Mm) -> bool {
        let own = &self.disks[k];
        let (Some(ya), Some(yb)) = (
            offset_circle_height(own, r, xa),
            offset_circle_height(own, r, xb),
        ) else {
            return false;
        };
        let low = ya.min(yb);
        if low <= r {
            return false;
        }
        let reach = r + self.index.r_max;
        for column in self.index.columns_over(xa - reach, xb + reach) {
            for e in column.iter().rev() {
                if beyond(low, e.top() + r) {
                    break;
                }
                if e.index == k {
                    continue;
                }
                let x = e.disk.x.clamp(xa, xb);
                if offset_circle_height(&e.disk, r, x).is_some_and(|y| y >= low) {
                    return false;
                }
            }
        }
        true
    }

    /// How many columns of the index a query for a disk of radius `r` at `x` reads (those within
    /// r + r_max): what a query costs beyond the disks it reads, whatever came first.
    pub fn columns_within_reach(&self, r: Mm, x: Mm) -> usize {
        let reach = r + self.index.r_max;
        self.index.columns_over(x - reach, x + reach).len()
    }

    /// The highest centre height at most `ceiling` at which a disk of radius `r` centred on
    /// abscissa `x` touches a pile disk from above (the first disk a disk falling down the line x
    /// from `ceiling` meets), with that disk's index in [`Pile::disks`]; `None` when the fall
    /// meets no disk. Among disks touched at exactly the same height, the first in column order
    /// is returned. The floor is the caller's.
    pub fn first_contact_below(&self, r: Mm, x: Mm, ceiling: Mm) -> Option<(Mm, usize)> {
        self.first_contact_within(r, x, ceiling, 0.0)
            .map(|c| (c.y, c.index))
    }

    /// [`Pile::first_contact_below`], and how near the other disks come ([`FirstContact`]): the
    /// same contact, found by the same reading of the columns, read further by `window` (mm, ≥ 0)
    /// to give [`FirstContact::runner_up`].
    pub fn first_contact_within(
        &self,
        r: Mm,
        x: Mm,
        ceiling: Mm,
        window: Mm,
    ) -> Option<FirstContact> {
        let r_max = self.index.r_max;
        let reach = r + r_max + window;
        // A disk whose centre is above the ceiling cannot be met from it: only tops up to
        // ceiling + r_max can belong to disks with y_k ≤ ceiling.
        let below_ceiling = |column: &[Entry]| -> usize {
            if ceiling.is_finite() {
                // From the top: the ceiling is near the surface, and a binary search over a
                // whole column misses the cache in tall piles.
                split_from_top(column, ceiling + r_max, false)
            } else {
                column.len()
            }
        };
        // The answer in the column under x first, so that the pass below prunes from its first
        // column on, even one whose top disks are all out of reach (in a tall box it would
        // otherwise be read to the bottom). Only a disk that could reach the bound survives the
        // pruning, so ties are kept; and that column's own answer is its first disk at its
        // highest value in the order it is read, so taking it where the pass comes to the column
        // (when strictly higher than the best so far) is what reading the column again gives.
        let (c0, c1) = self.index.column_range(x - reach, x + reach)?;
        let columns = &self.index.columns[c0..=c1];
        let centre = self.index.column_of(x) - c0;
        let mut under = Scan::new();
        let column = &columns[centre];
        under.read(&column[..below_ceiling(column)], r, x, ceiling, window);
        // max(best, bound), the value a disk must be able to reach, starts at the bound.
        let mut pass = Scan {
            prune: under.best_y,
            runner_up: under.runner_up,
            ..Scan::new()
        };
        for (i, column) in columns.iter().enumerate() {
            if i == centre {
                if let Some(e) = under.best {
                    pass.offer(under.best_y, e);
                }
                continue;
            }
            pass.read(&column[..below_ceiling(column)], r, x, ceiling, window);
        }
        pass.best.map(|e| FirstContact {
            y: pass.best_y,
            index: e.index,
            disk: e.disk,
            runner_up: pass.runner_up,
        })
    }

    /// Calls `f` with every disk (index and disk) that reaches into the rectangle
    /// [x0, x1] × [y0, y1], mm, by its bounding square: a superset of the disks that meet it,
    /// for the caller's exact test. Disks come column by column, each column bottom to top.
    pub fn for_each_near(&self, x0: Mm, x1: Mm, y0: Mm, y1: Mm, mut f: impl FnMut(usize, &Disk)) {
        let r_max = self.index.r_max;
        for column in self.index.columns_over(x0 - r_max, x1 + r_max) {
            // A disk reaches above y0 when its top does, and below y1 only if its top is within
            // a diameter (at most 2 r_max) of y1.
            let end = split_from_top(column, y1 + 2.0 * r_max, false);
            let start = if y0 <= y1 + 2.0 * r_max {
                split_below(column, end, y0, true)
            } else {
                end
            };
            for e in column[start..end].iter() {
                let d = &e.disk;
                if d.x + d.r >= x0 && d.x - d.r <= x1 && d.y - d.r <= y1 {
                    f(e.index, d);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible scatter of disks (a small LCG, no dependency).
    fn scatter(n: usize, width: Mm, height: Mm, seed: u64) -> Vec<Disk> {
        let mut u = crate::deposition::test_uniforms(seed);
        (0..n)
            .map(|_| {
                let r = 1.0 + 24.0 * u();
                Disk::new(r + (width - 2.0 * r) * u(), r + height * u(), r)
            })
            .collect()
    }

    /// `n` disks scattered over a `width` × `height` box, and the pile they make in it.
    fn scattered_pile(
        width: Mm,
        height: Mm,
        overfill: Mm,
        n: usize,
        seed: u64,
    ) -> (Vec<Disk>, Pile) {
        let box_spec = BoxSpec {
            width,
            height,
            overfill,
        };
        let disks = scatter(n, width, height, seed);
        let pile = Pile::from_disks(box_spec, disks.iter().copied());
        (disks, pile)
    }

    /// `for_each_near` over the rectangle finds exactly the disks of `disks` that meet it.
    fn assert_near_is_every_disk_meeting(
        pile: &Pile,
        disks: &[Disk],
        (x0, x1, y0, y1): (Mm, Mm, Mm, Mm),
    ) {
        let mut found = Vec::new();
        pile.for_each_near(x0, x1, y0, y1, |i, _| found.push(i));
        found.sort_unstable();
        for (i, d) in disks.iter().enumerate() {
            let meets = d.x + d.r >= x0 && d.x - d.r <= x1 && d.y + d.r >= y0 && d.y - d.r <= y1;
            assert_eq!(meets, found.binary_search(&i).is_ok(), "disk {i}");
        }
    }

    #[test]
    fn indexed_highest_boundary_line_is_bit_identical_to_the_full_scan() {
        for (width, height, seed) in [(250.0, 125.0, 1), (250.0, 20_000.0, 2), (9_000.0, 50.0, 3)] {
            let (disks, pile) = scattered_pile(width, height, 10.0, 1500, seed);
            for i in 0..4000 {
                let x = width * (i as f64 + 0.37) / 4000.0;
                for r in [0.5, 10.0, 25.0] {
                    let full = highest_boundary_line(&disks, r, x);
                    let fast = pile.highest_boundary_line(r, x);
                    assert_eq!(full.to_bits(), fast.to_bits(), "x = {x}, r = {r}");
                }
            }
        }
    }

    #[test]
    fn a_disk_proved_highest_over_an_interval_gives_the_full_scan_line_at_every_point_of_it() {
        let (width, height) = (600.0, 300.0);
        let (disks, pile) = scattered_pile(width, height, 10.0, 400, 13);
        let dx = 0.5;
        let (mut proved, mut refused) = (0, 0);
        for r in [10.0, 25.0] {
            for m in (60..1100).step_by(7) {
                let (_, Some(k)) = pile.highest_boundary_line_by(r, m as f64 * dx) else {
                    continue;
                };
                for len in [1, 4, 16, 64] {
                    let (a, b) = (m, m + len);
                    if !pile.offset_circle_is_highest_over(k, r, a as f64 * dx, b as f64 * dx) {
                        refused += 1;
                        continue;
                    }
                    proved += 1;
                    for n in a..=b {
                        let x = n as f64 * dx;
                        let own = offset_circle_height(&disks[k], r, x).unwrap();
                        let full = highest_boundary_line(&disks, r, x);
                        assert_eq!(own.to_bits(), full.to_bits(), "k = {k}, x = {x}, r = {r}");
                    }
                }
            }
        }
        // Both outcomes occur, so the check above is not vacuous.
        assert!(
            proved > 100 && refused > 10,
            "{proved} proved, {refused} refused"
        );
    }

    #[test]
    fn first_contact_below_finds_the_highest_contact_under_the_ceiling_as_a_full_scan_does() {
        for (width, height, seed) in [(250.0, 20_000.0, 4), (9_000.0, 50.0, 5)] {
            let (disks, pile) = scattered_pile(width, height, 10.0, 1500, seed);
            for i in 0..2000 {
                let x = width * (i as f64 + 0.61) / 2000.0;
                for (r, ceiling) in [(10.0, f64::INFINITY), (3.0, height / 2.0), (25.0, 40.0)] {
                    // The specification: the highest offset height ≤ ceiling, the first disk in
                    // column order among equals (distinct heights here, so any order will do).
                    let full = disks
                        .iter()
                        .enumerate()
                        .filter_map(|(k, d)| offset_circle_height(d, r, x).map(|y| (y, k)))
                        .filter(|&(y, _)| y <= ceiling)
                        .max_by(|a, b| a.0.total_cmp(&b.0));
                    let fast = pile.first_contact_below(r, x, ceiling);
                    assert_eq!(
                        full.map(|(y, k)| (y.to_bits(), k)),
                        fast.map(|(y, k)| (y.to_bits(), k)),
                        "x = {x}, r = {r}, ceiling = {ceiling}"
                    );
                }
            }
        }
    }

    #[test]
    fn first_contact_within_a_window_is_first_contact_below_with_the_runner_up_a_full_scan_gives() {
        for (width, height, seed) in [(250.0, 20_000.0, 6), (9_000.0, 50.0, 7)] {
            let (disks, pile) = scattered_pile(width, height, 10.0, 1500, seed);
            let (mut exact, mut below) = (0, 0);
            for i in 0..2000 {
                let x = width * (i as f64 + 0.37) / 2000.0;
                for (r, ceiling, window) in [
                    (10.0, f64::INFINITY, 1e-3),
                    (3.0, height / 2.0, 0.5),
                    (25.0, 40.0, 5.0),
                ] {
                    let c = pile.first_contact_within(r, x, ceiling, window);
                    assert_eq!(
                        c.map(|c| (c.y.to_bits(), c.index)),
                        pile.first_contact_below(r, x, ceiling)
                            .map(|(y, k)| (y.to_bits(), k)),
                        "x = {x}, r = {r}"
                    );
                    let Some(c) = c else { continue };
                    assert_eq!(c.disk, disks[c.index]);
                    // The specification: every other disk's offset height at most the ceiling,
                    // or, missing x by at most the window, its centre's height.
                    let full = disks
                        .iter()
                        .enumerate()
                        .filter(|&(k, _)| k != c.index)
                        .filter_map(|(_, d)| match offset_circle_height(d, r, x) {
                            Some(y) => (y <= ceiling).then_some(y),
                            None => ((x - d.x).abs() <= r + d.r + window && d.y <= ceiling)
                                .then_some(d.y),
                        })
                        .fold(f64::NEG_INFINITY, f64::max);
                    if full >= c.y - window {
                        exact += 1;
                        assert_eq!(c.runner_up.to_bits(), full.to_bits(), "x = {x}, r = {r}");
                    } else {
                        below += 1;
                        assert!(c.runner_up <= full && c.runner_up < c.y - window);
                    }
                }
            }
            // Both branches are exercised.
            assert!(exact > 50 && below > 50, "{exact} {below}");
        }
    }

    #[test]
    fn first_contact_below_a_ceiling_skips_disks_above_it() {
        let box_spec = BoxSpec::default();
        // An overhang: a disk high up, and one below it to the side.
        let pile = Pile::from_disks(
            box_spec,
            [Disk::new(100.0, 80.0, 10.0), Disk::new(120.0, 10.0, 10.0)],
        );
        let (top, k) = pile
            .first_contact_below(10.0, 110.0, f64::INFINITY)
            .unwrap();
        assert_eq!(k, 0);
        assert!((top - (80.0 + 300f64.sqrt())).abs() < 1e-12);
        // From under the overhang, the fall meets the lower disk.
        let (y, k) = pile.first_contact_below(10.0, 110.0, 60.0).unwrap();
        assert_eq!(k, 1);
        assert!((y - (10.0 + 300f64.sqrt())).abs() < 1e-12);
        assert_eq!(pile.first_contact_below(10.0, 110.0, 5.0), None);
    }

    #[test]
    fn for_each_near_finds_every_disk_that_meets_a_rectangle() {
        let (disks, pile) = scattered_pile(1000.0, 1000.0, 0.0, 3000, 7);
        for (x0, x1, y0, y1) in [
            (100.0, 180.0, 40.0, 90.0),
            (0.0, 5.0, 0.0, 1000.0),
            (500.0, 500.0, 500.0, 500.0),
        ] {
            assert_near_is_every_disk_meeting(&pile, &disks, (x0, x1, y0, y1));
        }
    }

    #[test]
    fn the_split_searched_from_the_top_is_the_partition_point() {
        let column: Vec<Entry> = [0.0, 1.0, 1.0, 2.0, 3.0, 3.0, 3.0, 7.0, 9.0]
            .iter()
            .enumerate()
            .map(|(index, &top)| Entry {
                index,
                disk: Disk::new(0.0, top - 1.0, 1.0),
            })
            .collect();
        for n in 0..=column.len() {
            let c = &column[..n];
            for y in [-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 9.0, 10.0] {
                assert_eq!(
                    split_from_top(c, y, false),
                    c.partition_point(|e| e.top() <= y)
                );
                assert_eq!(
                    split_from_top(c, y, true),
                    c.partition_point(|e| e.top() < y)
                );
            }
        }
    }

    #[test]
    fn moved_disks_are_reindexed() {
        let mut pile = Pile::from_disks(BoxSpec::default(), [Disk::new(50.0, 10.0, 10.0)]);
        pile.move_disks(|_, d| d.x = 200.0);
        assert_eq!(pile.highest_boundary_line(10.0, 50.0), 10.0);
        assert_eq!(pile.highest_boundary_line(10.0, 200.0), 30.0);
    }

    #[test]
    fn disks_moved_one_at_a_time_answer_every_query_as_a_pile_built_where_they_ended() {
        let (disks, mut moved) = scattered_pile(1000.0, 400.0, 0.0, 800, 11);
        let targets = scatter(800, 1000.0, 400.0, 12);
        let mut ended = disks.clone();
        // Every third disk, some twice, to places across the box.
        for (i, t) in targets.iter().enumerate().filter(|(i, _)| i % 3 == 0) {
            let j = (i * 7) % disks.len();
            moved.move_disk(j, t.centre());
            ended[j] = Disk::new(t.x, t.y, ended[j].r);
        }
        assert_eq!(moved.disks(), &ended[..]);
        for i in 0..1500 {
            let x = 1000.0 * (i as f64 + 0.29) / 1500.0;
            for r in [0.5, 10.0, 25.0] {
                let full = highest_boundary_line(&ended, r, x);
                assert_eq!(full.to_bits(), moved.highest_boundary_line(r, x).to_bits());
            }
        }
        assert_near_is_every_disk_meeting(&moved, &ended, (300.0, 420.0, 100.0, 180.0));
    }
}
