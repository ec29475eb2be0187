//! Neighbour search: a cell list builds a full Verlet list with a skin.
//!
//! The list is stored in CSR form with both (i, j) and (j, i) present, each
//! neighbour row sorted by index. Every row is owned by one particle, so forces
//! are computed without scatter and without write conflicts: the result does not
//! depend on the thread count. The two copies of a pair's tangential history are
//! updated by bitwise-identical arithmetic (the pair kernel is antisymmetric to the
//! last bit), so they never drift apart. A pair is listed when
//! `|x_i − x_j| < r_i + r_j + skin`; the list stays valid while no particle has
//! moved more than skin/2 since the build.

use std::ops::Range;

use glam::DVec2;
use rayon::prelude::*;

/// Particles per parallel work item in a system of `n`: n/16 rounded up to a
/// power of two, between 64 and 1024 (so that a small system still gives both
/// threads of a laptop work, and a large one keeps the per-chunk overheads
/// small). A function of n alone, so that chunk-wise reductions are identical
/// for every thread count.
pub fn chunk_len(n: usize) -> usize {
    (n / 16).next_power_of_two().clamp(BLOCK, 1024)
}

/// Rows per *block*, the unit of the travel bounds and of dormancy within a
/// chunk (`kernel::chunk_pass`): small enough that the blocks at rest next
/// to a moving front sleep, though their chunk holds moving grains; a power
/// of two that divides every [`chunk_len`].
pub const BLOCK: usize = 64;

/// Uniform grid of square cells over the particles' bounding box.
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    /// Lower-left corner (m).
    pub origin: DVec2,
    /// Cell edge (m).
    pub cell: f64,
    /// Cells along x and y.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Start of each cell's particles in `sorted` (length nx·ny + 1).
    pub cell_start: Vec<u32>,
    /// Particle indices in cell order (row-major cells, index order within a cell).
    pub sorted: Vec<u32>,
    /// Scratch of a build, kept for the next: each particle's cell, and the
    /// fill pointers of the counting sort.
    cell_of: Vec<u32>,
    fill: Vec<u32>,
}

impl CellGrid {
    /// Bin `positions` into cells of edge ≥ `min_cell` (m); the edge grows when the
    /// box would need more than 4 cells per particle (sparse, spread-out systems).
    pub fn build(positions: &[DVec2], min_cell: f64) -> Self {
        let mut grid = CellGrid::default();
        grid.rebuild(positions, min_cell);
        grid
    }

    /// [`build`](Self::build) into this grid's arrays: a system rebuilding its
    /// list every hundred steps then does not map and zero fresh memory for
    /// each grid (at 10⁶ grains ~15 MB, which cost more than the binning).
    pub fn rebuild(&mut self, positions: &[DVec2], min_cell: f64) {
        let n = positions.len();
        let (lo, hi) = positions.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(a, b), &x| (a.min(x), b.max(x)),
        );
        let extent = (hi - lo).max(DVec2::splat(0.0));
        let mut cell = min_cell.max(1e-300);
        let max_cells = 4 * n + 1024;
        loop {
            let nx = (extent.x / cell).floor() as usize + 1;
            let ny = (extent.y / cell).floor() as usize + 1;
            if nx.saturating_mul(ny) <= max_cells {
                break;
            }
            cell *= 1.5;
        }
        let nx = (extent.x / cell).floor() as usize + 1;
        let ny = (extent.y / cell).floor() as usize + 1;
        let inv = 1.0 / cell;
        let CellGrid {
            cell_start,
            sorted,
            cell_of,
            fill,
            ..
        } = self;
        cell_of.clear();
        cell_of.par_extend(positions.par_iter().with_min_len(chunk_len(n)).map(|x| {
            let c = (*x - lo) * inv;
            let cx = (c.x as usize).min(nx - 1);
            let cy = (c.y as usize).min(ny - 1);
            (cy * nx + cx) as u32
        }));
        cell_start.clear();
        cell_start.resize(nx * ny + 1, 0);
        for &c in cell_of.iter() {
            cell_start[c as usize + 1] += 1;
        }
        for k in 0..nx * ny {
            cell_start[k + 1] += cell_start[k];
        }
        fill.clear();
        fill.extend_from_slice(cell_start);
        sorted.clear();
        sorted.resize(n, 0);
        for (i, &c) in cell_of.iter().enumerate() {
            sorted[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        (self.origin, self.cell, self.nx, self.ny) = (lo, cell, nx, ny);
    }

    /// Particle indices in *tile* order: square tiles of `tile` × `tile` cells,
    /// the tiles row-major, the cells row-major within a tile, index order within
    /// a cell. Consecutive slots then fill compact patches of the plane instead
    /// of strips across the whole box, so a chunk of slots is local in both
    /// directions (see [`crate::CellOrder`]).
    pub fn tiled_order(&self, tile: usize) -> Vec<u32> {
        let tile = tile.max(1);
        let mut order = Vec::with_capacity(self.sorted.len());
        for ty in (0..self.ny).step_by(tile) {
            for tx in (0..self.nx).step_by(tile) {
                for cy in ty..(ty + tile).min(self.ny) {
                    let row = cy * self.nx;
                    let (a, b) = (row + tx, row + (tx + tile).min(self.nx));
                    let (lo, hi) = (self.cell_start[a] as usize, self.cell_start[b] as usize);
                    order.extend_from_slice(&self.sorted[lo..hi]);
                }
            }
        }
        order
    }

    /// Cell coordinates of a point (clamped to the grid).
    #[inline]
    pub fn cell_of(&self, x: DVec2) -> (usize, usize) {
        let c = (x - self.origin) / self.cell;
        (
            (c.x.max(0.0) as usize).min(self.nx - 1),
            (c.y.max(0.0) as usize).min(self.ny - 1),
        )
    }
}

/// What the force pass keeps per row between passes (one record: the pass reads
/// and writes them together).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RowState {
    /// The entries of the row that did not touch at its last scan cannot touch
    /// while the travel bound of the force pass is below this value (m); −∞ (scan
    /// every pass) after a build.
    pub clear_until: f64,
    /// Bit k set when entry k of the row touched at its last scan or evaluation
    /// (read only while `clear_until` is above the travel bound).
    pub touching: u64,
    /// Bit k set when entry k (k < 64) may have a non-zero history: every entry
    /// with one has its bit, and so has every touching entry (the force loop
    /// does not update the mask per contact). Lets a scan zero just the
    /// histories of pairs that opened instead of every apart entry's; entries
    /// k ≥ 64 are read directly.
    pub active: u64,
}

impl RowState {
    /// A row to scan at the next pass, with the given history mask.
    pub fn rescan(active: u64) -> Self {
        RowState {
            clear_until: f64::NEG_INFINITY,
            touching: 0,
            active,
        }
    }
}

/// Full Verlet list in CSR form with one tangential-history value (m) per entry.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList {
    /// Row starts, length n + 1.
    pub offsets: Vec<u32>,
    /// Neighbour indices, each row sorted ascending.
    pub neighbours: Vec<u32>,
    /// Tangential displacement δ_t (m) of each entry; 0 when not in contact.
    pub history: Vec<f64>,
    /// Per particle: the state of its row the force pass keeps ([`RowState`]).
    pub rows: Vec<RowState>,
    /// Positions at the build (m), for the skin/2 displacement test.
    pub reference: Vec<DVec2>,
    /// Skin (m).
    pub skin: f64,
}

impl NeighbourList {
    /// Number of particles the list was built for.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when built for no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row of particle i: (neighbours, history) ranges.
    #[inline]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// Build the list; tangential history of pairs present in `old` (same particle
    /// indexing) is carried over.
    pub fn build(
        positions: &[DVec2],
        radii: &[f64],
        skin: f64,
        old: Option<&NeighbourList>,
        grid: &CellGrid,
    ) -> Self {
        Self::build_reusing(
            NeighbourList::default(),
            positions,
            radii,
            skin,
            old,
            grid,
            None,
        )
    }

    /// [`build`](Self::build) into the arrays of `spare`, a list no longer needed
    /// (the one before the last, say): a system rebuilding every hundred steps
    /// then does not allocate, and fault in, fresh memory for each list.
    ///
    /// With `keep` (one flag per [`BLOCK`] of rows, and `old` of the same
    /// particles), the rows of kept blocks are copied from `old`, entries,
    /// histories and row states, instead of searched again: the caller
    /// vouches that a search would find the same entries ([`Self::unchanged_blocks`]).
    pub fn build_reusing(
        spare: NeighbourList,
        positions: &[DVec2],
        radii: &[f64],
        skin: f64,
        old: Option<&NeighbourList>,
        grid: &CellGrid,
        keep: Option<&[bool]>,
    ) -> Self {
        let n = positions.len();
        let chunk = chunk_len(n);
        let n_chunks = n.div_ceil(chunk);
        let old = old.filter(|o| o.len() == n || keep.is_none());
        let keep = keep.filter(|k| k.len() == n.div_ceil(BLOCK) && old.is_some());
        let kept = |i: usize| keep.is_some_and(|k| k[i / BLOCK]);
        let parts: Vec<ChunkPart> = (0..n_chunks)
            .into_par_iter()
            .map(|c| {
                let start = c * chunk;
                let end = (start + chunk).min(n);
                if let Some(o) = old.filter(|_| (start..end).step_by(BLOCK).all(kept)) {
                    let first = o.offsets[start];
                    let ends = o.offsets[start + 1..=end]
                        .iter()
                        .map(|&e| e - first)
                        .collect();
                    let range = first as usize..o.offsets[end] as usize;
                    return ChunkPart {
                        ends,
                        neighbours: Vec::new(),
                        history: Vec::new(),
                        kept: Some(range),
                    };
                }
                let mut ends = Vec::with_capacity(end - start);
                let mut nbrs = Vec::with_capacity((end - start) * 8);
                let mut hist = Vec::with_capacity((end - start) * 8);
                let mut row: Vec<u32> = Vec::with_capacity(32);
                for i in start..end {
                    if let (true, Some(o)) = (kept(i), old) {
                        let r = o.row(i);
                        nbrs.extend_from_slice(&o.neighbours[r.clone()]);
                        hist.extend_from_slice(&o.history[r]);
                        ends.push(nbrs.len() as u32);
                        continue;
                    }
                    row.clear();
                    let xi = positions[i];
                    let ri = radii[i];
                    let (cx, cy) = grid.cell_of(xi);
                    // Candidates are written unconditionally and kept by advancing
                    // the count: whether a candidate is a neighbour is a coin
                    // toss, which as a branch mispredicted on ~40 % of them.
                    let mut m = 0;
                    for gy in cy.saturating_sub(1)..=(cy + 1).min(grid.ny - 1) {
                        let x0 = cx.saturating_sub(1);
                        let x1 = (cx + 1).min(grid.nx - 1);
                        let a = grid.cell_start[gy * grid.nx + x0] as usize;
                        let b = grid.cell_start[gy * grid.nx + x1 + 1] as usize;
                        row.resize(m + (b - a), 0);
                        for &j in &grid.sorted[a..b] {
                            let cut = ri + radii[j as usize] + skin;
                            let near = (positions[j as usize] - xi).length_squared() < cut * cut;
                            row[m] = j;
                            m += (near & (j as usize != i)) as usize;
                        }
                    }
                    row.truncate(m);
                    row.sort_unstable();
                    match old {
                        Some(o) if i < o.len() => {
                            let r = o.row(i);
                            let (on, oh) = (&o.neighbours[r.clone()], &o.history[r]);
                            let mut k = 0;
                            for &j in &row {
                                while k < on.len() && on[k] < j {
                                    k += 1;
                                }
                                let h = if k < on.len() && on[k] == j {
                                    oh[k]
                                } else {
                                    0.0
                                };
                                nbrs.push(j);
                                hist.push(h);
                            }
                        }
                        _ => {
                            nbrs.extend_from_slice(&row);
                            hist.extend(std::iter::repeat_n(0.0, row.len()));
                        }
                    }
                    // Where the row ends, counted from the chunk's first entry.
                    ends.push(nbrs.len() as u32);
                }
                ChunkPart {
                    ends,
                    neighbours: nbrs,
                    history: hist,
                    kept: None,
                }
            })
            .collect();
        let entries = |p: &ChunkPart| match &p.kept {
            Some(r) => r.len(),
            None => p.neighbours.len(),
        };
        let NeighbourList {
            mut offsets,
            mut neighbours,
            mut history,
            mut rows,
            mut reference,
            ..
        } = spare;
        // The chunks' rows joined into the CSR arrays, every chunk copied by a
        // worker: joined in order on one thread, with the row states, this took
        // ~3 ms of a ~25 ms rebuild of the bench ring (the other thread idle).
        let mut starts = Vec::with_capacity(n_chunks + 1);
        starts.push(0usize);
        for p in &parts {
            starts.push(starts.last().unwrap() + entries(p));
        }
        let total = *starts.last().unwrap();
        offsets.clear();
        offsets.push(0u32);
        offsets.par_extend((0..n).into_par_iter().with_min_len(chunk).map(|i| {
            let (c, k) = (i / chunk, i % chunk);
            (starts[c] + parts[c].ends[k] as usize) as u32
        }));
        let (old_neighbours, old_history): (&[u32], &[f64]) = match old {
            Some(o) => (&o.neighbours, &o.history),
            None => (&[], &[]),
        };
        fill_parallel(&mut neighbours, total, &parts, |p| match &p.kept {
            Some(r) => &old_neighbours[r.clone()],
            None => &p.neighbours,
        });
        fill_parallel(&mut history, total, &parts, |p| match &p.kept {
            Some(r) => &old_history[r.clone()],
            None => &p.history,
        });
        rows.clear();
        rows.par_extend(
            (0..n)
                .into_par_iter()
                .with_min_len(chunk)
                .map(|i| match old {
                    Some(o) if kept(i) => o.rows[i],
                    _ => row_state(&offsets, &history, i),
                }),
        );
        reference.clear();
        reference.par_extend(positions.par_iter().with_min_len(chunk).copied());
        NeighbourList {
            offsets,
            neighbours,
            history,
            rows,
            reference,
            skin,
        }
    }

    /// The same list after the particles were reordered: new slot k holds old slot
    /// `perm[k]`; `inverse[old] = new`. Rows are re-sorted; histories move along.
    pub fn permuted(&self, perm: &[u32], inverse: &[u32]) -> Self {
        let n = perm.len();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut neighbours = Vec::with_capacity(self.neighbours.len());
        let mut history = Vec::with_capacity(self.history.len());
        offsets.push(0u32);
        let mut row: Vec<(u32, f64)> = Vec::new();
        for &p in perm {
            row.clear();
            for k in self.row(p as usize) {
                row.push((inverse[self.neighbours[k] as usize], self.history[k]));
            }
            row.sort_unstable_by_key(|e| e.0);
            for &(j, h) in &row {
                neighbours.push(j);
                history.push(h);
            }
            offsets.push(neighbours.len() as u32);
        }
        let rows = (0..n).map(|i| row_state(&offsets, &history, i)).collect();
        NeighbourList {
            offsets,
            neighbours,
            history,
            rows,
            reference: perm.iter().map(|&p| self.reference[p as usize]).collect(),
            skin: self.skin,
        }
    }
}

impl NeighbourList {
    /// Per block of [`BLOCK`] rows: whether a search for its rows' neighbours
    /// at `positions` would find exactly the entries of this list (built at
    /// [`NeighbourList::reference`]), so that a rebuild may copy them. True
    /// when no particle that can matter moved by a bit since the build: the
    /// block's own, those of the blocks its rows reach (a neighbour that left
    /// moved) and those in the 3 × 3 cells of `grid` (built at `positions`)
    /// around each of its rows (a newcomer moved, and the search finds
    /// candidates only there). Exact, and O(n): a comparison of positions,
    /// one flag per cell and a look at nine cells per row.
    pub fn unchanged_blocks(
        &self,
        positions: &[DVec2],
        reach: &BlockReach,
        grid: &CellGrid,
    ) -> Vec<bool> {
        let n = positions.len();
        let n_blocks = n.div_ceil(BLOCK);
        if self.len() != n || reach.len() != n_blocks {
            return vec![false; n_blocks];
        }
        let bits = |x: DVec2| (x.x.to_bits(), x.y.to_bits());
        let moved: Vec<bool> = positions
            .par_iter()
            .zip(&self.reference)
            .with_min_len(1024)
            .map(|(&x, &r)| bits(x) != bits(r))
            .collect();
        let block_moved: Vec<bool> = moved.par_chunks(BLOCK).map(|m| m.contains(&true)).collect();
        let cell_moved: Vec<bool> = (0..grid.nx * grid.ny)
            .into_par_iter()
            .with_min_len(1024)
            .map(|c| {
                let r = grid.cell_start[c] as usize..grid.cell_start[c + 1] as usize;
                grid.sorted[r].iter().any(|&j| moved[j as usize])
            })
            .collect();
        (0..n_blocks)
            .into_par_iter()
            .with_min_len(16)
            .map(|b| {
                if reach.of(b).iter().any(|&k| block_moved[k as usize]) {
                    return false;
                }
                // The cells around the block's rows, as the box around their cells
                // (a superset: a block is compact in a sorted system).
                let (lo, hi) = (b * BLOCK..((b + 1) * BLOCK).min(n)).fold(
                    ((usize::MAX, usize::MAX), (0, 0)),
                    |(lo, hi), i| {
                        let (cx, cy) = grid.cell_of(positions[i]);
                        ((lo.0.min(cx), lo.1.min(cy)), (hi.0.max(cx), hi.1.max(cy)))
                    },
                );
                (lo.1.saturating_sub(1)..=(hi.1 + 1).min(grid.ny - 1)).all(|gy| {
                    (lo.0.saturating_sub(1)..=(hi.0 + 1).min(grid.nx - 1))
                        .all(|gx| !cell_moved[gy * grid.nx + gx])
                })
            })
            .collect()
    }

    /// Per block of [`BLOCK`] rows: the blocks holding one of its rows or
    /// their neighbours. With `kept` (per block, and the reach of the list this
    /// one was built from), a kept block's set is copied from there: its rows
    /// are the same ([`NeighbourList::build_reusing`]).
    pub fn block_reach(&self, kept: Option<(&[bool], &BlockReach)>) -> BlockReach {
        let n = self.len();
        // A shift, not a division: with a 64-bit division per entry a pass
        // like this took ~4 ms of a ~25 ms rebuild of the bench ring (2
        // threads), with the shift ~0.3 ms.
        let shift = BLOCK.trailing_zeros();
        let sets: Vec<Vec<u32>> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .with_min_len(16)
            .map(|c| {
                if let Some((keep, old)) = kept.filter(|(k, o)| k.len() == o.len()) {
                    if keep[c] {
                        return old.of(c).to_vec();
                    }
                }
                let rows = c * BLOCK..((c + 1) * BLOCK).min(n);
                let entries = self.offsets[rows.start] as usize..self.offsets[rows.end] as usize;
                let mut set = vec![c as u32];
                set.extend(self.neighbours[entries].iter().map(|&j| j >> shift));
                set.sort_unstable();
                set.dedup();
                set
            })
            .collect();
        let mut reach = BlockReach {
            offsets: Vec::with_capacity(sets.len() + 1),
            blocks: Vec::new(),
        };
        reach.offsets.push(0);
        for set in &sets {
            reach.blocks.extend_from_slice(set);
            reach.offsets.push(reach.blocks.len() as u32);
        }
        reach
    }
}

/// Per block of [`BLOCK`] slots: the blocks its rows' neighbours live in,
/// itself included (CSR). A set, not a range of blocks: the neighbours in the
/// next row of cells (or, in [`crate::CellOrder::Tiles`], across a tile edge)
/// lie many blocks away, and a range would take in every block between,
/// moving ones too.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct BlockReach {
    offsets: Vec<u32>,
    blocks: Vec<u32>,
}

impl BlockReach {
    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// No blocks.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The blocks block `c`'s rows reach, ascending.
    pub fn of(&self, c: usize) -> &[u32] {
        &self.blocks[self.offsets[c] as usize..self.offsets[c + 1] as usize]
    }
}

/// Row i's state after a build: to be scanned, with the bit mask of its
/// non-zero history entries (first 64 of the row).
fn row_state(offsets: &[u32], history: &[f64], i: usize) -> RowState {
    RowState::rescan(
        history[offsets[i] as usize..offsets[i + 1] as usize]
            .iter()
            .take(64)
            .enumerate()
            .fold(0u64, |m, (k, &h)| if h != 0.0 { m | (1 << k) } else { m }),
    )
}

/// One chunk's rows of a build: where each row ends, counted from the chunk's
/// first entry, and its entries and histories, or, for a chunk kept whole, the
/// range of the old list's arrays that holds them (copied once, straight into
/// place).
struct ChunkPart {
    ends: Vec<u32>,
    neighbours: Vec<u32>,
    history: Vec<f64>,
    kept: Option<Range<usize>>,
}

/// `out` set to the concatenation of `part(p)` over `parts` (`total` elements
/// in all), each part copied by a worker into its own stretch of `out`.
fn fill_parallel<'a, P: Sync, T: Copy + Send + Sync + 'a>(
    out: &mut Vec<T>,
    total: usize,
    parts: &'a [P],
    part: impl Fn(&'a P) -> &'a [T] + Sync,
) {
    out.clear();
    out.reserve(total);
    let mut rest = &mut out.spare_capacity_mut()[..total];
    let mut stretches = Vec::with_capacity(parts.len());
    for p in parts {
        let (head, tail) = rest.split_at_mut(part(p).len());
        stretches.push(head);
        rest = tail;
    }
    assert!(
        rest.is_empty(),
        "parts hold more or fewer than {total} elements"
    );
    stretches
        .into_par_iter()
        .zip(parts.par_iter())
        .for_each(|(dst, p)| {
            let src = part(p);
            // Each stretch is written in full (a panic here, never a gap).
            assert_eq!(dst.len(), src.len(), "a part changed its length");
            for (d, &x) in dst.iter_mut().zip(src.iter()) {
                d.write(x);
            }
        });
    // SAFETY: the stretches cover the first `total` slots exactly (asserted
    // above) and each was written in full (asserted per stretch); a panic in a
    // worker propagates before this line.
    unsafe { out.set_len(total) };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force reference: all pairs within the cutoff.
    fn brute(pos: &[DVec2], r: &[f64], skin: f64) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                (0..pos.len())
                    .filter(|&j| {
                        let c = r[i] + r[j] + skin;
                        j != i && (pos[j] - pos[i]).length_squared() < c * c
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_and_carries_history() {
        use crate::random::Draws;
        let mut rng = crate::random::pcg32(3);
        let n = 3000;
        let pos: Vec<DVec2> = (0..n)
            .map(|_| DVec2::new(rng.uniform(), rng.uniform()) * 2e-3)
            .collect();
        let r: Vec<f64> = (0..n).map(|_| 10e-6 + 15e-6 * rng.uniform()).collect();
        let skin = 5e-6;
        let grid = CellGrid::build(&pos, 2.0 * 25e-6 + skin);
        let mut l = NeighbourList::build(&pos, &r, skin, None, &grid);
        let want = brute(&pos, &r, skin);
        for (i, w) in want.iter().enumerate() {
            assert_eq!(&l.neighbours[l.row(i)], &w[..], "row {i}");
        }
        for (k, h) in l.history.iter_mut().enumerate() {
            *h = k as f64;
        }
        let l2 = NeighbourList::build(&pos, &r, skin, Some(&l), &grid);
        assert_eq!(l2.history, l.history);
        // Reorder by cell and back: history follows the pair.
        let perm = grid.sorted.clone();
        let mut inv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            inv[p as usize] = k as u32;
        }
        let lp = l.permuted(&perm, &inv);
        for k in 0..n {
            let old = perm[k] as usize;
            for e in lp.row(k) {
                let j_old = perm[lp.neighbours[e] as usize];
                let r = l.row(old);
                let pos_in_old = l.neighbours[r.clone()]
                    .iter()
                    .position(|&x| x == j_old)
                    .unwrap();
                assert_eq!(lp.history[e], l.history[r.start + pos_in_old]);
            }
        }
    }
}
