//! The neighbour list's upkeep for [`super::System`]: when to rebuild it, the
//! (incremental) build with its spatial sort, and the per-block travel bounds
//! that the row skip and the dormant blocks read (`kernel::chunk_pass`).

use std::time::Instant;

use glam::DVec2;
use rayon::prelude::*;

use super::{CellOrder, System};
use crate::contact::ContactLaw;
use crate::neighbour::{CellGrid, NeighbourList, BLOCK};

/// Largest |x − x_ref|² (m²) over the pairs of `x` and `x_ref`. Four running
/// maxima, so that the comparisons do not wait on each other; a NaN counts as
/// 0 (as with `f64::max`: a NaN state stops the run at its force pass anyway).
fn largest_displacement2(x: &[DVec2], x_ref: &[DVec2]) -> f64 {
    let mut m = [0.0f64; 4];
    let (a, b) = (x.chunks_exact(4), x_ref.chunks_exact(4));
    let (ra, rb) = (a.remainder(), b.remainder());
    for (p, q) in a.zip(b) {
        for k in 0..4 {
            let d = (p[k] - q[k]).length_squared();
            m[k] = if d > m[k] { d } else { m[k] };
        }
    }
    for (p, q) in ra.iter().zip(rb) {
        let d = (*p - *q).length_squared();
        m[0] = if d > m[0] { d } else { m[0] };
    }
    m[0].max(m[1]).max(m[2].max(m[3]))
}

impl<L: ContactLaw> System<L> {
    /// Rebuild the neighbour list if some particle moved more than skin/2 since
    /// the last build (exact test, run only when a cheap bound says it may be needed).
    pub(super) fn ensure_neighbours(&mut self) {
        let half_skin = 0.5 * self.params.skin;
        if self.list.len() == self.particles.len() && self.displacement_bound <= half_skin {
            return;
        }
        let t0 = Instant::now();
        if self.list.len() == self.particles.len() {
            let reference = &self.list.reference;
            let pos = &self.particles.position;
            let n_blocks = pos.len().div_ceil(BLOCK);
            // A block's travel bound covers its own grains (its reach includes
            // itself): only blocks whose bound exceeds skin/2 are measured, so
            // the check costs what moves, not the whole system.
            let travel = &self.block_travel;
            let bounded = travel.len() == n_blocks;
            let exact = (0..n_blocks)
                .into_par_iter()
                .with_min_len(16)
                .map(|b| match travel.get(b) {
                    Some(&t) if bounded && t <= half_skin => t * t,
                    _ => {
                        let r = b * BLOCK..((b + 1) * BLOCK).min(pos.len());
                        largest_displacement2(&pos[r.clone()], &reference[r])
                    }
                })
                .reduce(|| 0.0, f64::max)
                .sqrt();
            if exact <= half_skin {
                self.displacement_bound = exact;
                self.timings.neighbour += t0.elapsed().as_secs_f64();
                return;
            }
        }
        self.rebuild();
        self.timings.neighbour += t0.elapsed().as_secs_f64();
    }

    /// Build the neighbour list now (optionally reordering particles by cell).
    fn rebuild(&mut self) {
        let cell = 2.0 * self.max_radius + self.params.skin;
        let mut grid = std::mem::take(&mut self.grid);
        grid.rebuild(&self.particles.position, cell);
        let old = std::mem::take(&mut self.list);
        let every = self.params.sort_every_rebuilds as u64;
        let sort = every > 0
            && match self.params.cell_order {
                CellOrder::Rows => self.builds_total.checked_rem(every) == Some(0),
                // Sorting restores the locality that moving grains lost; grains
                // at rest lost none. So the tiled order (large rings, mostly at
                // rest) sorts when as many rows have been searched again since
                // the last sort as `every` builds of all rows would search: as
                // often as the rows order where everything moves, rarely where
                // little does.
                CellOrder::Tiles => {
                    self.builds_total == 0
                        || self.rows_rebuilt_since_sort >= every * self.particles.len() as u64
                }
            };
        let old = if sort && old.len() == self.particles.len() {
            let perm = self.sort_order(&grid);
            let mut inv = vec![0u32; perm.len()];
            for (k, &p) in perm.iter().enumerate() {
                inv[p as usize] = k as u32;
            }
            let permuted = old.permuted(&perm, &inv);
            self.spare_list = old;
            self.apply_permutation(&perm);
            grid.rebuild(&self.particles.position, cell);
            Some(permuted)
        } else if sort {
            let perm = self.sort_order(&grid);
            self.spare_list = old;
            self.apply_permutation(&perm);
            grid.rebuild(&self.particles.position, cell);
            None
        } else if old.len() == self.particles.len() {
            Some(old)
        } else {
            self.spare_list = old;
            None
        };
        let n = self.particles.len();
        let n_blocks = n.div_ceil(BLOCK);
        // Without a reordering, the blocks whose rows a search would find
        // unchanged (nothing near them moved) keep their rows, row states,
        // travel bounds and dormancy: a build then costs what moved, bar O(n)
        // comparisons, and grains at rest stay asleep through it.
        // (Found with the switch off too: the tiled order's sorts count the
        // rows searched as if kept ones were, so that they come at the same
        // builds either way.)
        let unchanged = match &old {
            Some(o)
                if !sort
                    && self.block_travel.len() == n_blocks
                    && self.block_dormant.len() == n_blocks =>
            {
                Some(o.unchanged_blocks(&self.particles.position, &self.block_reach, &grid))
            }
            _ => None,
        };
        let keep = unchanged.as_ref().filter(|_| self.params.skip_resting);
        // The new list goes into the arrays of one no longer needed, and the
        // list it was built from is the spare for the next build.
        self.list = NeighbourList::build_reusing(
            std::mem::take(&mut self.spare_list),
            &self.particles.position,
            &self.particles.radius,
            self.params.skin,
            old.as_ref(),
            &grid,
            keep.map(|k| &k[..]),
        );
        if let Some(old) = old {
            self.spare_list = old;
        }
        self.displacement_bound = 0.0;
        self.block_reach = self
            .list
            .block_reach(keep.map(|k| (&k[..], &self.block_reach)));
        let kept_rows = unchanged.as_ref().map_or(0, |k| {
            k.iter()
                .enumerate()
                .filter(|&(_, &kept)| kept)
                .map(|(b, _)| ((b + 1) * BLOCK).min(n) - b * BLOCK)
                .sum::<usize>()
        });
        self.rows_rebuilt_since_sort = if sort {
            0
        } else {
            self.rows_rebuilt_since_sort + (n - kept_rows) as u64
        };
        match keep {
            Some(keep) => {
                for ((travel, dormant), kept) in self
                    .block_travel
                    .iter_mut()
                    .zip(&mut self.block_dormant)
                    .zip(keep)
                {
                    if !kept {
                        *travel = 0.0;
                        *dormant = f64::NEG_INFINITY;
                    }
                }
            }
            None => {
                self.block_travel = vec![0.0; n_blocks];
                // Slots may have been reordered, and every row is scanned once now.
                self.block_dormant.clear();
            }
        }
        // ½ ulp of the largest coordinate, with headroom for the skin.
        let extent = grid.origin.abs().max_element()
            + grid.cell * grid.nx.max(grid.ny) as f64
            + self.params.skin;
        self.position_ulp = extent * f64::EPSILON;
        self.grid = grid;
        self.timings.builds += 1;
        self.builds_total += 1;
    }

    /// The permutation a spatial sort applies ([`DemParams::cell_order`]).
    fn sort_order(&self, grid: &CellGrid) -> Vec<u32> {
        match self.params.cell_order {
            CellOrder::Rows => grid.sorted.clone(),
            CellOrder::Tiles => grid.tiled_order(CellOrder::TILE),
        }
    }

    fn apply_permutation(&mut self, perm: &[u32]) {
        self.layout += 1;
        self.particles.permute(perm);
        self.refresh_derived();
        let nw = self.walls.len();
        if nw > 0 {
            let old = std::mem::take(&mut self.wall_history);
            self.wall_history = perm
                .iter()
                .flat_map(|&p| old[p as usize * nw..(p as usize + 1) * nw].iter().copied())
                .collect();
        }
    }

    /// Book one drift with largest squared speed `max_speed2` (m²/s²) overall and
    /// `block_speed2` per block.
    pub(super) fn add_travel(&mut self, max_speed2: f64) {
        let grow = self.dt * (1.0 + 1e-12);
        self.displacement_bound += max_speed2.sqrt() * grow;
        let (reach, speed2, ulp) = (&self.block_reach, &self.block_speed2, self.position_ulp);
        let n_blocks = self.block_travel.len();
        if speed2.len() == n_blocks && reach.len() == n_blocks {
            // Block b grows by the largest speed over the blocks it reaches. In
            // a ring mostly at rest that is gathered from the few moving blocks,
            // each handing its speed to the blocks it reaches (the reach is
            // symmetric: the list is full); where most blocks move, each block
            // folds over its own reach, in parallel. The same largest speed and
            // the same expression either way, so the same bits; a block no
            // moving one reaches grows by 0·dt + ulp.
            let moving = speed2.iter().filter(|&&v2| v2 > 0.0).count();
            if 8 * moving > n_blocks {
                self.block_travel
                    .par_iter_mut()
                    .with_min_len(256)
                    .enumerate()
                    .for_each(|(b, t)| {
                        let v2 = reach.of(b).iter().fold(0.0, |a: f64, &k| {
                            let v = speed2[k as usize];
                            if v > 0.0 {
                                a.max(v)
                            } else {
                                a
                            }
                        });
                        *t += v2.sqrt() * grow + ulp;
                    });
            } else {
                let largest = &mut self.block_reach_speed2;
                largest.resize(n_blocks, 0.0);
                for (m, &v2) in speed2.iter().enumerate() {
                    if v2 > 0.0 {
                        for &b in reach.of(m) {
                            let l = &mut largest[b as usize];
                            *l = l.max(v2);
                        }
                    }
                }
                for (t, l) in self.block_travel.iter_mut().zip(largest.iter_mut()) {
                    *t += l.sqrt() * grow + ulp;
                    *l = 0.0;
                }
            }
        } else {
            // No per-block speeds (cannot happen after a pass): skip nothing.
            self.block_travel.fill(f64::INFINITY);
        }
    }
}
