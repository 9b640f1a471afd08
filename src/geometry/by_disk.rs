//! Items grouped by an index (a disk's, a grid cell's) in one flat array: the counting sort
//! shared by the contact list, the statics and the neighbour search.

/// Items of the contacts (or anything else) grouped by a disk index in one flat array, each
/// disk's in their input order: a counting pass, O(N), and no `Vec` per disk (which was a tenth
/// of a 10⁶-disk frictionless forces pass).
pub(crate) struct ByDisk<T> {
    /// Disk i's items are `items[start[i]..start[i + 1]]`.
    start: Vec<usize>,
    items: Vec<T>,
}

impl<T: Copy> ByDisk<T> {
    /// `items` (disk, item), every disk below `disks`, grouped; read twice (count, then place).
    pub(crate) fn new<I>(disks: usize, items: I) -> Self
    where
        I: Iterator<Item = (usize, T)> + Clone,
    {
        let mut start = vec![0usize; disks + 1];
        let mut first = None;
        for (i, t) in items.clone() {
            start[i + 1] += 1;
            first.get_or_insert(t);
        }
        for i in 0..disks {
            start[i + 1] += start[i];
        }
        let Some(first) = first else {
            return ByDisk {
                start,
                items: Vec::new(),
            };
        };
        let mut fill = start.clone();
        let mut grouped = vec![first; start[disks]];
        for (i, t) in items {
            grouped[fill[i]] = t;
            fill[i] += 1;
        }
        ByDisk {
            start,
            items: grouped,
        }
    }

    /// Disk i's items.
    pub(crate) fn of(&self, i: usize) -> &[T] {
        &self.items[self.start[i]..self.start[i + 1]]
    }

    /// Disk i's items, to reorder.
    pub(crate) fn of_mut(&mut self, i: usize) -> &mut [T] {
        &mut self.items[self.start[i]..self.start[i + 1]]
    }

    /// All the items, disk by disk.
    pub(crate) fn into_items(self) -> Vec<T> {
        self.items
    }

    /// Where each disk's items begin in [`ByDisk::into_items`], with one more entry that ends
    /// the last.
    pub(crate) fn starts(&self) -> &[usize] {
        &self.start
    }
}
