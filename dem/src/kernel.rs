//! The hot loop: one fused contact-force + velocity-Verlet pass over a chunk of
//! particles (see [`crate::system`] for the time levels and determinism).
//!
//! Three loops per chunk, none with a data-dependent branch in the body of its
//! common path, because in a colliding packing every per-row decision (skip or
//! scan, touching or not, sticking or sliding) is a coin toss, and a mispredicted
//! branch discards the work in flight behind it — at worst a whole contact-law
//! evaluation, whose dependency chain (three square roots and two divisions) is
//! the longest in the pass:
//! 1. **rows**: each row is *scanned*, *listed* or *skipped* (a branch-free
//!    compaction of the chunk's rows into two lists). A scan tests the row's
//!    entries with squared distances (no square root), which gives a bit mask of
//!    touching entries, forgets the history of pairs that opened and appends the
//!    touching entries to the chunk's contact list (again branch-free). A listed
//!    row appends the entries that touched at its last scan or evaluation.
//!
//!    **Clear rows**: a row is *clear* while its entries that did not touch at its
//!    last scan provably still do not. At the scan, the smallest gap g over those
//!    entries is bounded from below with squared distances only,
//!    g ≥ (d² − (r_i + r_j)²)/U with U ≥ d + r_i + r_j for every listed pair while
//!    the list is valid ([`Ctx::inv_gap_scale`]); both particles of a pair together
//!    close at most twice the travel bound [`ChunkOut::travel`] (per block of
//!    [`BLOCK`] rows: the largest speed among the blocks its rows' neighbours
//!    live in, summed over the drifts), so the row stays clear while the travel
//!    has grown by less than g/2. A clear row without contacts is skipped; a clear row with contacts is
//!    listed, not scanned (loop 2 checks that each of its contacts still touches,
//!    with the scan's own arithmetic; one that opened makes the row scanned next
//!    pass). Exact: the contacts evaluated are those a scan would have found, so
//!    results are bitwise the same without clear rows (tested). In a stiff,
//!    barely moving packing nearly every row is skipped, in a colliding one most
//!    rows are skipped or listed (`shockjet bench dem` reports the share of rows
//!    not scanned; `--no-row-skip` scans every row for an A/B).
//!
//!    **Dormant blocks**: a block whose last drift pass left every grain
//!    exactly as it was (at rest, no contact, no external force) has the same
//!    bits in both state buffers, and stays so while its rows stay clear and
//!    no external force reaches it; the pass then leaves it alone, without
//!    reading or writing a byte of it ([`crate::DemParams::skip_resting`],
//!    on by default, exact). Grains ahead of a compaction front cost nothing.
//! 2. **contacts**: the contact list, in row order and within a row in ascending
//!    entry order, runs the contact law into per-row sums ([`Scratch`]), two
//!    contacts at a time in the two lanes of an SSE2 register ([`crate::lanes`],
//!    [`ContactLaw::force_x2`]: the same bits as one at a time).
//! 3. **walls, external force, kick, drift** for every row of the chunk, written
//!    to the next-state buffers (other chunks still read the current state); in a
//!    large system with non-temporal stores ([`Ctx::stream_min_grains`]). A
//!    row without any force gets +0 from the kick: the same bits as a free flight.
//!    Where few rows of a chunk have contacts (a stiff packing) such rows take a
//!    shorter free-flight path, behind a branch that is predictable there.
//!
//! A row's sums are formed in the same order as evaluating row by row would (its
//! contacts in ascending entry order, then its walls), so the split into three
//! loops changes no bit (the physics tests and `row_skip_changes_no_bit` pin the
//! results).
//!
//! Alternatives tried on the soft bench and dropped because they did not pay
//! (contacts evaluated in separate kinematics and law loops, software
//! prefetching of each contact's partner (the row-ahead requests of loop 1 are
//! kept), a pair whose rows share a chunk evaluated once for both, the history
//! masks in an array of their own, rows scanned grouped by length with unrolled
//! scans, a fixed-width scan without a data-dependent loop exit, 32-bit row
//! masks, free-flight rows integrated from a list of their own, passes taking
//! the chunks in descending order, one bounds check per particle through a
//! packed view, AVX2 encoding, reusing the partner row's pair result, R* and m*
//! per list entry, Z-order sorting, smaller chunks) are listed with their
//! measurements in docs/performance.md (§Measured and dropped); that code is
//! not in the tree.
//!
//! The contact kinematics ([`crate::kinematics`]) and the velocity-Verlet update
//! with its energy bookkeeping ([`crate::verlet`]) are written once, as inlined
//! functions that this pass and [`crate::System`] share.

use glam::DVec2;

use crate::contact::{ContactLaw, ContactOutput};
use crate::kinematics::{self, effective, touches, AtContact, Pair, PairMotion, V2};
use crate::lanes::{prefetch_l2, stream_fence, stream_state, F2};
use crate::neighbour::{RowState, BLOCK};
use crate::system::ExternalForces;
use crate::verlet::{self, ForceParts, KickWork, SpeedWatch};
use crate::{PairProps, PairTable, Wall};

/// Chunk-wise reduction of one pass.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Sums {
    pub max_speed2: f64,
    /// More than a quarter of the chunk's rows were scanned or listed (per
    /// chunk: kept by `System` for the chunk's next pass, not merged).
    pub busy: bool,
    pub contacts: u64,
    pub skipped_rows: u64,
    /// Rows not scanned that evaluated their contacts, and such contacts found
    /// open (debug-assertion builds only, see [`crate::StageTimings`]).
    pub listed_rows: u64,
    pub listed_opened: u64,
    pub resting_skipped: u64,
    pub max_overlap_ratio: f64,
    pub worst: u32,
    pub energy_normal: f64,
    pub energy_tangential: f64,
    /// Work of the kicks' force parts (the energy account's transfers).
    pub work: KickWork,
}

impl Sums {
    pub fn merge(mut self, o: &Sums) -> Sums {
        // A NaN (a non-finite velocity) from either side survives: `f64::max`
        // alone would drop it.
        self.max_speed2 = if self.max_speed2.is_nan() || o.max_speed2.is_nan() {
            f64::NAN
        } else {
            self.max_speed2.max(o.max_speed2)
        };
        self.contacts += o.contacts;
        self.skipped_rows += o.skipped_rows;
        self.listed_rows += o.listed_rows;
        self.listed_opened += o.listed_opened;
        self.resting_skipped += o.resting_skipped;
        if o.max_overlap_ratio > self.max_overlap_ratio {
            self.max_overlap_ratio = o.max_overlap_ratio;
            self.worst = o.worst;
        }
        self.energy_normal += o.energy_normal;
        self.energy_tangential += o.energy_tangential;
        self.work.merge(&o.work);
        self
    }
}

/// The parts of a contact force the energy account needs (filled only when
/// tracking): all on particle i, so that contributions simply add up.
#[derive(Debug, Clone, Copy, Default)]
struct TrackParts {
    /// The force parts whose work the kick books.
    parts: ForceParts,
    /// Elastic energy booked to i (J): normal and tangential springs.
    energy_normal: f64,
    energy_tangential: f64,
}

impl TrackParts {
    /// Parts of contact `out` at contact `k` (its normal, tangent and lever arm);
    /// `energy_share` of its stored energy is booked here (½ when the other
    /// particle books the other half).
    #[inline(always)]
    fn of(out: &ContactOutput, k: &AtContact<f64>, energy_share: f64) -> Self {
        let (n, t) = (DVec2::from(k.normal), DVec2::from(k.tangent));
        TrackParts {
            parts: ForceParts {
                damp_normal: -(n * out.normal_damping),
                tangential: t * out.tangential,
                damp_tangential: t * out.tangential_damping,
                damp_torque: k.arm_i * out.tangential_damping,
            },
            energy_normal: energy_share * out.energy_normal,
            energy_tangential: energy_share * out.energy_tangential,
        }
    }
}

impl std::ops::AddAssign for TrackParts {
    #[inline(always)]
    fn add_assign(&mut self, o: TrackParts) {
        self.parts += o.parts;
        self.energy_normal += o.energy_normal;
        self.energy_tangential += o.energy_tangential;
    }
}

/// Force on one particle and, when tracking, its parts.
#[derive(Debug, Clone, Copy, Default)]
struct Accum {
    force: DVec2,
    torque: f64,
    contacts: u32,
    max_overlap_ratio: f64,
    track: TrackParts,
}

/// Read-only data of a force pass.
pub(crate) struct Ctx<'a, L> {
    pub pos: &'a [DVec2],
    pub vel: &'a [DVec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub material: &'a [u16],
    pub offsets: &'a [u32],
    pub neighbours: &'a [u32],
    pub pairs: &'a PairTable,
    /// Overlaps above this fraction of R* are reported (dimensionless).
    pub overlap_limit: f64,
    pub walls: &'a [Wall],
    pub law: &'a L,
    /// External forces per slot (N), empty when there are none.
    pub external: &'a [DVec2],
    /// Time increment of the tangential history (s).
    pub dt_history: f64,
    /// Kick (s) and drift (s, 0 for none) of this pass.
    pub kick: f64,
    pub drift: Option<f64>,
    /// 1/U (1/m) with U ≥ r_i + r_j + |x_j − x_i| for every listed pair while the
    /// list is valid (U = 4 r_max + 2 skin), so that gap ≥ (d² − (r_i+r_j)²)/U.
    /// 0 disables the row skip.
    pub inv_gap_scale: f64,
    /// Leave dormant chunks alone ([`crate::DemParams::skip_resting`]).
    pub skip_resting: bool,
    /// Write the next state with non-temporal stores ([`stream_state`]) from this
    /// many grains up ([`crate::DemParams::stream_min_grains`]).
    pub stream_min_grains: usize,
    /// The constants of every particle pair when all particles share one material.
    pub uniform_pair: Option<&'a PairProps>,
}

/// Mutable per-chunk outputs of a force pass.
pub(crate) struct ChunkOut<'a> {
    pub start: usize,
    /// Per block of [`BLOCK`] rows: bound on the distance (m) any particle the
    /// block's rows can meet has travelled since the neighbour list was built
    /// (Σ of the largest speed × dt over the drifts). A row scanned when it was
    /// `travel_0`, with smallest gap g, cannot touch while `travel < travel_0 + g/2`.
    pub travel: &'a [f64],
    /// Per block, in and out: the block is dormant while its `travel` stays
    /// below this (m; −∞: it is not). Its last drift pass changed no bit of it
    /// and found it at rest without contacts or external force, with every row
    /// clear while the travel bound stays below this (the smallest
    /// `clear_until` of its rows).
    pub dormant: &'a mut [f64],
    /// Per block: some external force may act on its grains (its slots of
    /// [`Ctx::external`] were written this pass).
    pub external: &'a [bool],
    /// Per block, out: the largest squared speed after the pass (m²/s², NaN
    /// when a velocity is not finite).
    pub speed2: &'a mut [f64],
    /// Ask for the partners' data ahead (the chunk was busy last pass).
    pub prefetch: bool,
    pub pos: &'a mut [DVec2],
    pub vel: &'a mut [DVec2],
    pub omega: &'a mut [f64],
    pub force: &'a mut [DVec2],
    pub torque: &'a mut [f64],
    pub hist: &'a mut [f64],
    /// Per row: skip bound, touching and history masks.
    pub rows: &'a mut [RowState],
    pub wall_hist: &'a mut [f64],
    /// Per row while tracking (else empty): the force parts of the energy
    /// account, written by a pass without drift for the half kick after it.
    pub parts: &'a mut [ForceParts],
}

/// Contribution of one touching pair to particle i.
#[derive(Debug, Clone, Copy, Default)]
struct PairOut {
    force: DVec2,
    torque: f64,
    overlap: f64,
    track: TrackParts,
}

/// One touching pair seen from particle i; advances the history `h`.
#[inline(always)]
fn pair_contact<L: ContactLaw, const TRACK: bool>(
    law: &L,
    pair: &PairProps,
    p: &Pair,
    dt_history: f64,
    h: &mut f64,
) -> PairOut {
    let k = p.motion.at_contact(law.slip_overlap_share());
    let out = law.force(pair, &k.input(p.r_eff, p.m_eff, dt_history), h);
    let (force, torque) = k.on_i(out.normal, out.tangential);
    PairOut {
        force: force.into(),
        torque,
        overlap: k.overlap,
        // Each pair is seen from both rows: book half its stored energy here.
        track: if TRACK {
            TrackParts::of(&out, &k, 0.5)
        } else {
            TrackParts::default()
        },
    }
}

/// [`Pair`] and [`pair_contact`] for two touching entries `ij` (particle slots
/// (i, j)) at once, lane by lane with the same bits; `xi` are the positions of
/// the two i. Returns both contributions, the lanes' R* (m) and whether each
/// still touches.
#[inline(always)]
fn pair_contact_x2<L: ContactLaw, const TRACK: bool, const DEFAULT: bool>(
    c: &Ctx<'_, L>,
    pairs: [&PairProps; 2],
    ij: [(usize, usize); 2],
    xi: [DVec2; 2],
    h: &mut F2,
) -> ([PairOut; 2], F2, [bool; 2]) {
    let [(ia, ja), (ib, jb)] = ij;
    // Every per-particle array cut to the same length n, and the four slots
    // checked once against n: no further bounds check is needed below.
    let n = c.pos.len();
    let (pos, vel, omega) = (&c.pos[..n], &c.vel[..n], &c.omega[..n]);
    let (radius, mass) = (&c.radius[..n], &c.mass[..n]);
    assert!(ia < n && ib < n && ja < n && jb < n);
    let lanes = |a: DVec2, b: DVec2| V2::new(F2::new(a.x, b.x), F2::new(a.y, b.y));
    let d = lanes(pos[ja] - xi[0], pos[jb] - xi[1]);
    let (ri, rj) = (
        F2::new(radius[ia], radius[ib]),
        F2::new(radius[ja], radius[jb]),
    );
    let (mi, mj) = (F2::new(mass[ia], mass[ib]), F2::new(mass[ja], mass[jb]));
    let dv = lanes(vel[ja] - vel[ia], vel[jb] - vel[ib]);
    let omega_i = F2::new(omega[ia], omega[ib]);
    let omega_j = F2::new(omega[ja], omega[jb]);
    let (r_eff, m_eff) = effective(ri, rj, mi, mj);
    let motion = PairMotion {
        d,
        dist2: d.dot(d),
        ri,
        rj,
        dv,
        omega_i,
        omega_j,
    };
    // The spins' arms in the slip velocity: the torques' arms with the law's
    // default conventions (`DEFAULT`, see [`ContactLaw::default_conventions`]),
    // known at compile time.
    let share = F2::splat(if DEFAULT {
        0.5
    } else {
        c.law.slip_overlap_share()
    });
    let k = motion.at_contact(share);
    let input = k.input(r_eff, m_eff, c.dt_history);
    // The scan's test: a lane that does not touch (a contact that opened since
    // its row's last scan) gives exact zeros and no history (its law values are
    // meaningless: a negative overlap).
    let touch = touches(motion.dist2, ri + rj);
    let zero = F2::splat(0.0);
    let mut out = if DEFAULT {
        c.law.force_x2_default(pairs, &input, h)
    } else {
        c.law.force_x2(pairs, &input, h)
    };
    *h = touch.select(*h, zero);
    out.tangential = touch.select(out.tangential, zero);
    out.normal = touch.select(out.normal, zero);
    out.normal_damping = touch.select(out.normal_damping, zero);
    out.tangential_damping = touch.select(out.tangential_damping, zero);
    out.energy_normal = touch.select(out.energy_normal, zero);
    out.energy_tangential = touch.select(out.energy_tangential, zero);
    let (force, torque) = k.on_i(out.normal, out.tangential);
    let overlap = touch.select(k.overlap, zero);
    let (fx, fy) = (force.x.lanes(), force.y.lanes());
    let (torque, overlap) = (torque.lanes(), overlap.lanes());
    let mut res = [PairOut::default(); 2];
    for l in 0..2 {
        res[l] = PairOut {
            force: DVec2::new(fx[l], fy[l]),
            torque: torque[l],
            overlap: overlap[l],
            ..PairOut::default()
        };
    }
    if TRACK {
        for (l, r) in res.iter_mut().enumerate() {
            // Each pair is seen from both rows: book half its stored energy here.
            r.track = TrackParts::of(&out.lane(l), &k.lane(l), 0.5);
        }
    }
    (res, r_eff, touch.lanes())
}

/// Entry (i, j) from the pass's arrays.
#[inline(always)]
fn pair<L>(c: &Ctx<'_, L>, i: usize, j: usize) -> Pair {
    Pair::of(c.pos, c.vel, c.omega, c.radius, c.mass, i, j)
}

/// Add one contact to the row's accumulators; the overlap ratio is computed only
/// when it exceeds the limit (it is needed only to report that).
#[inline(always)]
fn add_contact<const TRACK: bool>(a: &mut Accum, p: &PairOut, r_eff: f64, limit: f64) {
    a.force += p.force;
    a.torque += p.torque;
    a.contacts += 1;
    if p.overlap > limit * r_eff {
        a.max_overlap_ratio = a.max_overlap_ratio.max(p.overlap / r_eff);
    }
    if TRACK {
        a.track += p.track;
    }
}

/// Touching entry (i, j): evaluate the contact law (advancing the history `h`) and
/// add the contact to `a`.
#[inline(always)]
fn touching<L: ContactLaw, const TRACK: bool>(
    c: &Ctx<'_, L>,
    i: usize,
    j: usize,
    h: &mut f64,
    a: &mut Accum,
) {
    let p = pair(c, i, j);
    let props = c.pairs.get(c.material[i] as usize, c.material[j] as usize);
    let out = pair_contact::<L, TRACK>(c.law, props, &p, c.dt_history, h);
    add_contact::<TRACK>(a, &out, p.r_eff, c.overlap_limit);
}

/// A row of more than 64 entries (extreme size ratios only), evaluated in place.
/// `mask` covers its first 64 entries.
#[inline(never)]
fn long_row<L: ContactLaw, const TRACK: bool>(
    c: &Ctx<'_, L>,
    i: usize,
    row: &[u32],
    hist: &mut [f64],
    mask: &mut u64,
    a: &mut Accum,
) {
    let xi = c.pos[i];
    let ri = c.radius[i];
    for (k, (&j, h)) in row.iter().zip(hist.iter_mut()).enumerate() {
        let j = j as usize;
        let d = c.pos[j] - xi;
        let dist2 = d.dot(d);
        if !touches(dist2, ri + c.radius[j]) {
            // Apart: a contact that opened forgets its history.
            *h = 0.0;
            if k < 64 {
                *mask &= !(1u64 << k);
            }
            continue;
        }
        touching::<L, TRACK>(c, i, j, h, a);
        if k < 64 {
            if *h != 0.0 {
                *mask |= 1u64 << k;
            } else {
                *mask &= !(1u64 << k);
            }
        }
    }
}

/// Wall contacts of particle `i`, added to `a`.
#[inline(never)]
fn wall_forces<L: ContactLaw, const TRACK: bool>(
    c: &Ctx<'_, L>,
    i: usize,
    wall_hist: &mut [f64],
    a: &mut Accum,
) {
    let (xi, ri) = (c.pos[i], c.radius[i]);
    for (w, wall) in c.walls.iter().enumerate() {
        let (vi, oi, mi) = (c.vel[i], c.omega[i], c.mass[i]);
        match wall.contact(xi, ri) {
            None => {
                if wall_hist[w] != 0.0 {
                    wall_hist[w] = 0.0;
                }
            }
            Some(wc) => {
                let share = c.law.slip_overlap_share();
                let k = kinematics::wall_contact(
                    wc.overlap,
                    wc.normal.into(),
                    ri,
                    vi.into(),
                    oi,
                    share,
                );
                let pair = c
                    .pairs
                    .get(c.material[i] as usize, wall.material() as usize);
                let input = k.input(wc.r_eff, mi, c.dt_history);
                let out = c.law.force(pair, &input, &mut wall_hist[w]);
                let (force, torque) = k.on_i(out.normal, out.tangential);
                a.force += DVec2::from(force);
                a.torque += torque;
                a.contacts += 1;
                a.max_overlap_ratio = a.max_overlap_ratio.max(wc.overlap / wc.r_eff);
                if TRACK {
                    a.track += TrackParts::of(&out, &k, 1.0);
                }
            }
        }
    }
}

/// A grain's update changed no bit and left it at rest: +0 velocity and spin
/// before and after, position unchanged to the bit. (A −0 velocity would turn
/// into +0 at the next kick, so it does not count: the two state buffers would
/// then differ.)
#[inline(always)]
fn unchanged_at_rest(before: (DVec2, DVec2, f64), after: (DVec2, DVec2, f64)) -> bool {
    let bits = |v: DVec2| (v.x.to_bits(), v.y.to_bits());
    let ((x0, v0, o0), (x1, v1, o1)) = (before, after);
    bits(v0) == (0, 0)
        && bits(v1) == (0, 0)
        && o0.to_bits() == 0
        && o1.to_bits() == 0
        && bits(x1) == bits(x0)
}

/// Per-thread working memory of [`chunk_pass`], reused across chunks (nothing in
/// it carries from one chunk to the next).
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    /// Per row of the chunk: contact sums and, when tracking, the force parts.
    sums: Vec<RowSums>,
    track: Vec<TrackParts>,
    /// Rows to scan, and clear rows with contacts, in ascending order.
    scan: Vec<u32>,
    only: Vec<u32>,
    /// Touching entries as (row in the chunk, entry in the chunk's history), in
    /// row order and within a row in ascending entry order.
    touching: Vec<(u32, u32)>,
    /// The sums are all zero (the last chunk finished).
    clean: bool,
}

/// Contact sums of one row.
#[derive(Debug, Clone, Copy, Default)]
struct RowSums {
    /// Force (N) and torque (N m).
    force: DVec2,
    torque: f64,
    /// Largest reported overlap ratio (of R*).
    max_overlap_ratio: f64,
    /// Number of contacts.
    contacts: u32,
}

impl Scratch {
    /// Zeroed sums for `rows` rows and room for `entries` touching entries. The
    /// sums are zeroed as loop 3 reads them, so this only zeroes after a chunk
    /// that did not finish (a panic) or when growing.
    fn prepare<const TRACK: bool>(&mut self, rows: usize, entries: usize) {
        if !self.clean {
            self.sums.clear();
            self.track.clear();
        }
        self.clean = false;
        if self.sums.len() < rows {
            self.sums.resize(rows, RowSums::default());
            self.scan.resize(rows, 0);
            self.only.resize(rows, 0);
        }
        if TRACK && self.track.len() < rows {
            self.track.resize(rows, TrackParts::default());
        }
        // Room for every entry, plus the slots the listing loop writes past the
        // last one it keeps.
        if self.touching.len() < entries + 4 {
            self.touching.resize(entries + 4, (0, 0));
        }
    }

    /// Row `l`'s sums as an [`Accum`], leaving them zero for the next chunk.
    #[inline(always)]
    fn take<const TRACK: bool>(&mut self, l: usize) -> Accum {
        let r = std::mem::take(&mut self.sums[l]);
        Accum {
            force: r.force,
            torque: r.torque,
            contacts: r.contacts,
            max_overlap_ratio: r.max_overlap_ratio,
            track: if TRACK {
                std::mem::take(&mut self.track[l])
            } else {
                TrackParts::default()
            },
        }
    }

    /// Store the sums of a row evaluated in place (more than 64 entries).
    fn store<const TRACK: bool>(&mut self, l: usize, a: &Accum) {
        self.sums[l] = RowSums {
            force: a.force,
            torque: a.torque,
            max_overlap_ratio: a.max_overlap_ratio,
            contacts: a.contacts,
        };
        if TRACK {
            self.track[l] = a.track;
        }
    }
}

/// Bit k set when entry k (k < 64) of a row touches particle i at `xi` with
/// radius `ri` (m), and the smallest d² − (r_i + r_j)² over the row's entries
/// that do not touch (m², +∞ when there are none), by the
/// squared distance (no square root); NaN distances count as apart (a NaN state
/// stops the run at the same step). Every touching entry k is also written to
/// `out[*n..]` as `(tag.0, tag.1 + k)`, advancing `*n` — unconditionally, so that
/// `out` needs room for the whole row.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan_row_into(
    pos: &[DVec2],
    radius: &[f64],
    row: &[u32],
    xi: DVec2,
    ri: f64,
    tag: (u32, u32),
    out: &mut [(u32, u32)],
    n: &mut usize,
) -> (u64, f64) {
    let mut bits = 0u64;
    // The smallest gap over the entries apart, kept as bits: a touching entry
    // has d² − (r_i + r_j)² < 0, and the bits of a negative f64 read as an
    // integer exceed those of every non-negative one (+∞ included), so an
    // integer minimum over all entries is the least non-negative gap, without
    // the branch that a float select compiles to (a coin toss per entry).
    let mut min_bits = f64::INFINITY.to_bits();
    let (l, first) = tag;
    let out = &mut out[*n..*n + row.len()];
    let mut m = 0usize;
    for (k, &j) in row.iter().enumerate() {
        let j = j as usize;
        let d = pos[j] - xi;
        let rsum = ri + radius[j];
        let (dist2, rsum2) = (d.dot(d), rsum * rsum);
        let touch = touches(dist2, rsum);
        bits |= (touch as u64) << k;
        min_bits = min_bits.min((dist2 - rsum2).to_bits());
        out[m] = (l, first + k as u32);
        m += touch as usize;
    }
    *n += m;
    // All entries touching leave +∞. A NaN gap (a NaN state, which stops the run
    // at this step) reads as an integer above +∞ too, so it is left out, as the
    // float minimum would.
    (bits, f64::from_bits(min_bits))
}

/// Write row `l`'s new position, velocity and spin: with non-temporal stores
/// ([`stream_state`]) when `STREAM`, else ordinary ones.
///
/// # Safety
/// With `STREAM`, `x_out` and `v_out` start at 16-byte aligned addresses.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn put_state<const STREAM: bool>(
    x_out: &mut [DVec2],
    v_out: &mut [DVec2],
    o_out: &mut [f64],
    l: usize,
    x: DVec2,
    v: DVec2,
    o: f64,
) {
    if STREAM {
        // SAFETY: the caller's contract.
        unsafe { stream_state(x_out, v_out, o_out, l, x, v, o) };
    } else {
        v_out[l] = v;
        o_out[l] = o;
        x_out[l] = x;
    }
}

/// How many rows ahead the compaction loop asks for particle data.
const PREFETCH_AHEAD: usize = 192;

/// The fused pass over one chunk: forces at the current state, kick, drift (the
/// three loops of the module documentation).
pub(crate) fn chunk_pass<L: ContactLaw, E: ExternalForces, const TRACK: bool>(
    c: &Ctx<'_, L>,
    ch: ChunkOut<'_>,
    scr: &mut Scratch,
) -> Sums {
    let mut s = Sums::default();
    let len = ch.pos.len();
    let nw = c.walls.len();
    let store = c.drift.is_none();
    let base = ch.start;
    let travel = ch.travel;
    let n_blocks = len.div_ceil(BLOCK);
    let block_rows = |b: usize| b * BLOCK..((b + 1) * BLOCK).min(len);
    let has_external = |b: usize| E::ACTIVE && ch.external[b];
    // Only drift passes use or establish dormancy: their outputs go to the
    // other buffer, which for a dormant block already holds the same bits.
    let may_sleep = c.skip_resting && !store && nw == 0;
    let mut asleep = 0u64;
    if may_sleep {
        for (b, (&dormant, &travel)) in ch.dormant.iter().zip(travel).enumerate() {
            asleep |= ((!has_external(b) && dormant > travel) as u64) << b;
        }
    }
    let resting = (0..n_blocks)
        .filter(|&b| asleep >> b & 1 != 0)
        .map(|b| block_rows(b).len())
        .sum::<usize>();
    s.resting_skipped = resting as u64;
    if resting == len {
        // What the pass would do: every row skipped, every grain's free flight
        // from rest to the bits it has, every sum +0.
        s.skipped_rows = len as u64;
        ch.speed2.fill(0.0);
        return s;
    }
    let range = base..base + len;
    let (all_pos, all_radius, nbr) = (c.pos, c.radius, c.neighbours);
    let x_in = &all_pos[range.clone()];
    let v_in = &c.vel[range.clone()];
    let o_in = &c.omega[range.clone()];
    let r_in = &all_radius[range.clone()];
    let im_in = &c.inv_mass[range.clone()];
    let ii_in = &c.inv_inertia[range.clone()];
    let row_offsets = &c.offsets[base..=base + len];
    let hist_base = row_offsets[0] as usize;
    let x_out = &mut ch.pos[..len];
    let v_out = &mut ch.vel[..len];
    let o_out = &mut ch.omega[..len];
    let rows = &mut ch.rows[..len];
    let hist = &mut *ch.hist;
    scr.prepare::<TRACK>(len, hist.len());
    let gap_factor = 0.5 * c.inv_gap_scale * (1.0 - 1e-9);
    // 1. Rows: which to scan, which only to evaluate (branch-free compaction),
    //    then scan and list. A row is *clear* while its entries that did not touch
    //    at its last scan provably still do not; a clear row without contacts is
    //    skipped, a clear row with contacts lists just those (loop 2 checks each
    //    still touches), every other row is scanned.
    let mut n_touching = 0usize;
    let mut n_scan = 0usize;
    let mut n_only = 0usize;
    let mut scan = std::mem::take(&mut scr.scan);
    let mut only = std::mem::take(&mut scr.only);
    // Where many rows had work in the last pass, the loop also asks for the
    // particle data their pairs read, PREFETCH_AHEAD rows ahead (the partners of
    // a row lie up to a few hundred rows on): in a large system the current state
    // was written a whole pass ago and is no longer cached, and the scans and
    // contacts read it too sparsely for the hardware to stream it. Soft bench
    // +6 %; where nearly every row is skipped (a stiff packing at rest) the
    // requests cost more than they save, and so does issuing them all at once.
    // Eight rows at a time, the requests first: the group of eight is a loop the
    // compiler unrolls, so no per-row test of the row number is left (a branch
    // taken every eighth row, which the predictor missed about as often).
    // A group of eight rows lies in one block (8 divides BLOCK): its travel
    // bound is loaded once per group.
    macro_rules! classify {
        ($l:expr, $r:expr, $travel:expr) => {{
            let (l, r): (usize, &RowState) = ($l, $r);
            let clear = r.clear_until > $travel;
            scan[n_scan] = l as u32;
            n_scan += !clear as usize;
            only[n_only] = l as u32;
            n_only += (clear & (r.touching != 0)) as usize;
        }};
    }
    macro_rules! compact {
        ($prefetch:expr) => {{
            let mut groups = rows.chunks_exact(8);
            let mut l0 = 0usize;
            for group in &mut groups {
                // The next chunk's row states (they follow these in memory).
                let next = rows.as_ptr().wrapping_add(len + l0) as *const u8;
                for b in (0..8 * std::mem::size_of::<RowState>()).step_by(64) {
                    prefetch_l2(next.wrapping_add(b));
                }
                if $prefetch {
                    let k = base + PREFETCH_AHEAD + l0;
                    prefetch_l2(c.pos.as_ptr().wrapping_add(k));
                    prefetch_l2(c.pos.as_ptr().wrapping_add(k + 4));
                    prefetch_l2(c.vel.as_ptr().wrapping_add(k));
                    prefetch_l2(c.vel.as_ptr().wrapping_add(k + 4));
                    prefetch_l2(c.omega.as_ptr().wrapping_add(k));
                    prefetch_l2(c.radius.as_ptr().wrapping_add(k));
                    prefetch_l2(c.mass.as_ptr().wrapping_add(k));
                }
                let group_travel = travel[l0 / BLOCK];
                for (k, r) in group.iter().enumerate() {
                    classify!(l0 + k, r, group_travel);
                }
                l0 += 8;
            }
            for (k, r) in groups.remainder().iter().enumerate() {
                classify!(l0 + k, r, travel[(l0 + k) / BLOCK]);
            }
        }};
    }
    if ch.prefetch {
        compact!(true)
    } else {
        compact!(false)
    }
    s.busy = 4 * (n_scan + n_only) > len;
    s.skipped_rows += (len - n_scan) as u64;
    s.listed_rows += n_only as u64;
    for &l in &only[..n_only] {
        let l = l as usize;
        let first = row_offsets[l] - row_offsets[0];
        let mut left = rows[l].touching;
        // The first four touching entries without a data-dependent loop exit
        // (how many a row has is a coin toss): each slot is written and kept
        // only while bits are left.
        for _ in 0..4 {
            scr.touching[n_touching] = (l as u32, first + left.trailing_zeros());
            n_touching += (left != 0) as usize;
            left &= left.wrapping_sub(1);
        }
        while left != 0 {
            scr.touching[n_touching] = (l as u32, first + left.trailing_zeros());
            n_touching += 1;
            left &= left - 1;
        }
    }
    for &l in &scan[..n_scan] {
        let l = l as usize;
        let i = base + l;
        let (row_start, row_end) = (row_offsets[l] as usize, row_offsets[l + 1] as usize);
        let row = &nbr[row_start..row_end];
        let hist_row = &mut hist[row_start - hist_base..row_end - hist_base];
        if row.len() > 64 {
            let mut a = Accum::default();
            long_row::<L, TRACK>(c, i, row, hist_row, &mut rows[l].active, &mut a);
            scr.store::<TRACK>(l, &a);
            continue;
        }
        let tag = (l as u32, (row_start - hist_base) as u32);
        let (touch, min_sep) = scan_row_into(
            all_pos,
            all_radius,
            row,
            x_in[l],
            r_in[l],
            tag,
            &mut scr.touching,
            &mut n_touching,
        );
        let r = &mut rows[l];
        let mut opened = r.active & !touch;
        while opened != 0 {
            hist_row[opened.trailing_zeros() as usize] = 0.0;
            opened &= opened - 1;
        }
        // Every touching entry may carry a history from now on (loop 2 gives it
        // one); the others were zeroed just above or already were.
        r.active = touch;
        r.touching = touch;
        r.clear_until = if gap_factor > 0.0 {
            travel[l / BLOCK] + min_sep * gap_factor - 1e-15
        } else {
            f64::NEG_INFINITY
        };
    }
    scr.scan = scan;
    scr.only = only;
    // 2. Contacts, in row order: the law into per-row sums, history bits updated.
    //    Two contacts at a time in the two lanes of [`F2`], then added in order.
    let touching = &scr.touching[..n_touching];
    // A listed entry that no longer touches (a clear row's contact that opened)
    // adds exact zeros (+0 to a sum that started at +0 changes no bit), forgets its
    // history and makes its row scanned next pass.
    let mut opened = 0u64;
    let mut add = |l: usize, e: usize, p: &PairOut, r_eff: f64, touch: bool| {
        let sums = &mut scr.sums[l];
        sums.force += p.force;
        sums.torque += p.torque;
        sums.contacts += touch as u32;
        if p.overlap > c.overlap_limit * r_eff {
            sums.max_overlap_ratio = sums.max_overlap_ratio.max(p.overlap / r_eff);
        }
        if TRACK {
            scr.track[l] += p.track;
        }
        if !touch {
            // Rare (a contact lasts hundreds of steps): a predictable branch. The
            // entry's history is 0 now (a touching entry keeps its `active` bit
            // set, whatever its history: the mask may hold more than the
            // non-zero histories, never less).
            let r = &mut rows[l];
            let bit = 1u64 << (hist_base + e - row_offsets[l] as usize);
            r.active &= !bit;
            r.touching &= !bit;
            r.clear_until = f64::NEG_INFINITY;
        }
    };
    let mut two = touching.chunks_exact(2);
    // Expanded for one material, where the pair constants are the same for every
    // contact and are loaded once, out of the loop, and for the law's default
    // conventions (`$default`), which then cost no test per contact.
    macro_rules! contact_pairs {
        ($pairs:expr, $default:expr) => {
            for t in &mut two {
                let [(la, ea), (lb, eb)] = [t[0], t[1]].map(|(l, e)| (l as usize, e as usize));
                let (ja, jb) = (nbr[hist_base + ea] as usize, nbr[hist_base + eb] as usize);
                let (ia, ib) = (base + la, base + lb);
                let mut h = F2::new(hist[ea], hist[eb]);
                let (out, r_eff, touch) = pair_contact_x2::<L, TRACK, { $default }>(
                    c,
                    $pairs(ia, ja, ib, jb),
                    [(ia, ja), (ib, jb)],
                    [x_in[la], x_in[lb]],
                    &mut h,
                );
                let [ha, hb] = h.lanes();
                (hist[ea], hist[eb]) = (ha, hb);
                let [ra, rb] = r_eff.lanes();
                add(la, ea, &out[0], ra, touch[0]);
                add(lb, eb, &out[1], rb, touch[1]);
                if cfg!(debug_assertions) {
                    opened += (!touch[0]) as u64 + (!touch[1]) as u64;
                }
            }
        };
    }
    let table = |ia: usize, ja: usize, ib: usize, jb: usize| {
        [
            c.pairs
                .get(c.material[ia] as usize, c.material[ja] as usize),
            c.pairs
                .get(c.material[ib] as usize, c.material[jb] as usize),
        ]
    };
    match (c.uniform_pair, c.law.default_conventions()) {
        (Some(p), true) => contact_pairs!(|_, _, _, _| [p, p], true),
        _ => contact_pairs!(table, false),
    }
    for &(l, e) in two.remainder() {
        let (l, e) = (l as usize, e as usize);
        let i = base + l;
        let j = nbr[hist_base + e] as usize;
        let h = &mut hist[e];
        let p = pair(c, i, j);
        let touch = p.touches();
        let out = if touch {
            let props = c.pairs.get(c.material[i] as usize, c.material[j] as usize);
            pair_contact::<L, TRACK>(c.law, props, &p, c.dt_history, h)
        } else {
            *h = 0.0;
            PairOut::default()
        };
        add(l, e, &out, p.r_eff, touch);
        if cfg!(debug_assertions) {
            opened += (!touch) as u64;
        }
    }
    s.listed_opened += opened;
    // 3. Every row: walls, external force, kick, drift. Where few rows of the
    //    chunk have contacts (a stiff packing), a row without any force takes a
    //    short free-flight path, a branch that is then predictable; in a colliding
    //    chunk that branch would be a coin toss, and every row takes the general
    //    path (+0 from the kick: the same bits).
    // The loop is expanded for the common case too (drift, no walls, no grains
    // left out, nothing stored), so that its per-row branches on those settings
    // fold away; `$sparse` is the free-flight choice below.
    let sparse = n_touching * 16 < len;
    // Blocks with a contact this pass (none of them can sleep).
    let mut contact_blocks = 0u64;
    macro_rules! integrate {
        ($plain:expr, $sparse:expr, $stream:expr) => {{
            let plain: bool = $plain;
            let sparse: bool = $sparse;
            let (nw, store) = if plain { (0, false) } else { (nw, store) };
            let drift = if plain {
                Some(c.drift.unwrap_or(0.0))
            } else {
                c.drift
            };
            for b in 0..n_blocks {
                if asleep >> b & 1 != 0 {
                    ch.speed2[b] = 0.0;
                    continue;
                }
                let ext_on = has_external(b);
                let mut watch = SpeedWatch::default();
                for l in block_rows(b) {
                    let i = base + l;
                    if sparse
                        && scr.sums[l].contacts == 0
                        && nw == 0
                        && (!ext_on || c.external[i] == DVec2::ZERO)
                    {
                        // The row's sums are all zero (nothing to take); the force is +0
                        // exactly, so the kick adds +0 and the drift moves by v dt; the energy
                        // terms are all ±0 and leave the sums as they are.
                        let (x0, v0, o0) = (x_in[l], v_in[l], o_in[l]);
                        let (v1, o1) = verlet::kick_free(v0, o0);
                        let x1 = verlet::drift(x0, v1, drift);
                        // SAFETY: `stream` holds only for 16-byte aligned buffers.
                        unsafe { put_state::<{ $stream }>(x_out, v_out, o_out, l, x1, v1, o1) };
                        if store {
                            ch.force[l] = DVec2::ZERO;
                            ch.torque[l] = 0.0;
                            if TRACK {
                                ch.parts[l] = ForceParts::default();
                            }
                        }
                        watch.see(v1, o1);
                        continue;
                    }
                    let mut a = scr.take::<TRACK>(l);
                    if nw > 0 {
                        wall_forces::<L, TRACK>(
                            c,
                            i,
                            &mut ch.wall_hist[l * nw..(l + 1) * nw],
                            &mut a,
                        );
                    }
                    let (x0, v0, o0, im, ii) = (x_in[l], v_in[l], o_in[l], im_in[l], ii_in[l]);
                    // A chunk no hook wrote to has +0 there (zeroed after each pass).
                    let f_ext = if ext_on { c.external[i] } else { DVec2::ZERO };
                    // No external force: the contact sum as it is (it started at +0,
                    // so it is never −0 and adding +0 would change no bit).
                    let f = if E::ACTIVE { a.force + f_ext } else { a.force };
                    let (v1, o1) = verlet::kick(v0, o0, f, a.torque, im, ii, c.kick);
                    let x1 = verlet::drift(x0, v1, drift);
                    // SAFETY: `stream` holds only for 16-byte aligned buffers.
                    unsafe { put_state::<{ $stream }>(x_out, v_out, o_out, l, x1, v1, o1) };
                    if store {
                        ch.force[l] = f;
                        ch.torque[l] = a.torque;
                    }
                    watch.see(v1, o1);
                    s.contacts += a.contacts as u64;
                    contact_blocks |= ((a.contacts != 0) as u64) << b;
                    if a.max_overlap_ratio > s.max_overlap_ratio {
                        s.max_overlap_ratio = a.max_overlap_ratio;
                        s.worst = i as u32;
                    }
                    if TRACK {
                        let tr = &a.track;
                        // Without external forces f_ext is +0 (its work ±0 leaves the
                        // sum, which starts at +0, as it is).
                        s.work
                            .book(&tr.parts, a.torque, Some(f_ext), (v0, o0), (v1, o1), c.kick);
                        s.energy_normal += tr.energy_normal;
                        s.energy_tangential += tr.energy_tangential;
                        if store {
                            ch.parts[l] = tr.parts;
                        }
                    }
                }
                ch.speed2[b] = watch.largest();
            }
        }};
    }
    let plain = c.drift.is_some() && nw == 0 && !store;
    // Large systems stream the next state to memory (the common settings only).
    let aligned = |p: *const DVec2| (p as usize).is_multiple_of(16);
    let stream = plain
        && c.pos.len() >= c.stream_min_grains
        && aligned(x_out.as_ptr())
        && aligned(v_out.as_ptr());
    match (plain, sparse, stream) {
        (true, false, true) => integrate!(true, false, true),
        (true, true, true) => integrate!(true, true, true),
        (true, false, false) => integrate!(true, false, false),
        (true, true, false) => integrate!(true, true, false),
        _ => integrate!(false, sparse, false),
    }
    if stream {
        stream_fence();
    }
    s.max_speed2 = verlet::largest_speed2(ch.speed2);
    // Dormant from now on? Only a block at rest without any contact qualifies
    // (a few tests here, then a check of its bits; a moving block pays nothing).
    let mut touching_blocks = 0u64;
    for &(l, _) in &scr.touching[..n_touching] {
        touching_blocks |= 1u64 << (l as usize / BLOCK);
    }
    scr.clean = true;
    let quiet = !(touching_blocks | contact_blocks);
    for b in 0..n_blocks {
        if asleep >> b & 1 != 0 {
            continue;
        }
        let rows_b = block_rows(b);
        let unchanged = may_sleep
            && quiet >> b & 1 != 0
            && !has_external(b)
            && ch.speed2[b] == 0.0
            && rows_b.clone().all(|l| {
                unchanged_at_rest((x_in[l], v_in[l], o_in[l]), (x_out[l], v_out[l], o_out[l]))
            });
        // Rows clear while the travel stays below the smallest bound (a row
        // with more than 64 entries has −∞ and keeps its block awake).
        ch.dormant[b] = if unchanged {
            rows[rows_b]
                .iter()
                .map(|r| r.clear_until)
                .fold(f64::INFINITY, f64::min)
        } else {
            f64::NEG_INFINITY
        };
    }
    s
}
