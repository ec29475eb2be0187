//! Read-only views of a [`System`]'s state: the stage timings and the
//! current particle–particle and particle–wall contacts.

use super::*;

/// Wall-clock seconds spent per stage, and the pass counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimings {
    /// Displacement checks and neighbour-list builds (s).
    pub neighbour: f64,
    /// Fused force + integration passes (s).
    pub force_integrate: f64,
    /// External-force callbacks (s).
    pub external: f64,
    /// Number of neighbour-list builds.
    pub builds: u64,
    /// Neighbour rows scanned by the force passes, and rows not scanned because
    /// none of their pairs that were apart could have closed its gap
    /// ([`DemParams::skip_separated_rows`]; such a row evaluates just its contacts).
    pub rows_scanned: u64,
    /// Rows not scanned.
    pub rows_skipped: u64,
    /// Of those, rows that evaluated just their contacts.
    pub rows_listed: u64,
    /// Contacts of such rows found open (the row is scanned again next pass).
    /// Counted only in builds with debug assertions (the tests): counting in the
    /// contact loop cost ~5 % of a release build's soft bench.
    pub listed_contacts_opened: u64,
    /// Rows of dormant chunks, left alone by their pass (grains at rest,
    /// [`DemParams::skip_resting`]); counted among the skipped rows too.
    pub resting_skipped: u64,
}

impl StageTimings {
    /// Row updates the force passes did (rows not left to dormant blocks):
    /// the work that grows as the compaction front sets grains in motion.
    pub fn rows_awake(&self) -> u64 {
        self.rows_scanned + self.rows_skipped - self.resting_skipped
    }

    /// Seconds of the work that scales with the awake rows: the fused force
    /// passes and the neighbour-list upkeep (not the external-force hooks,
    /// whose cost follows the loading).
    pub fn row_work_seconds(&self) -> f64 {
        self.force_integrate + self.neighbour
    }
}

/// One particle–particle contact at the current state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactView {
    /// Storage slots of the two particles (i < j).
    pub i: u32,
    /// Second slot.
    pub j: u32,
    /// Total normal force magnitude f_n (N), repulsive positive.
    pub normal_force: f64,
    /// Elastic normal part k_n δ_n (N).
    pub normal_force_elastic: f64,
    /// Tangential force f_t on i along t = ẑ × n (N).
    pub tangential_force: f64,
    /// Branch vector x_j − x_i (m).
    pub branch: DVec2,
    /// Overlap δ_n (m).
    pub overlap: f64,
    /// Tangential displacement δ_t (m).
    pub tangential_displacement: f64,
}

/// One particle–wall contact at the current state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContactView {
    /// Particle slot.
    pub particle: u32,
    /// Wall index.
    pub wall: u32,
    /// Total normal force (N).
    pub normal_force: f64,
    /// Elastic normal part (N).
    pub normal_force_elastic: f64,
    /// Tangential force on the particle along t = ẑ × n (N), n towards the wall.
    pub tangential_force: f64,
    /// Unit normal from the particle towards the wall.
    pub normal: DVec2,
    /// Overlap (m).
    pub overlap: f64,
}

impl<L: ContactLaw> System<L> {
    /// Particle–particle contacts at the current state (forces evaluated with the
    /// stored tangential displacement; synchronise first for v_n-based damping).
    /// The kinematics (R*, m*, slip arm) and the test of touching are the force
    /// pass's ([`crate::kinematics`]), so these are the contacts it evaluates at
    /// this state.
    pub fn contacts(&self) -> impl Iterator<Item = ContactView> + '_ {
        let p = &self.particles;
        let valid = self.list.len() == p.len();
        (0..if valid { p.len() } else { 0 }).flat_map(move |i| {
            self.list.row(i).filter_map(move |k| {
                let j = self.list.neighbours[k] as usize;
                if j <= i {
                    return None;
                }
                let pair = Pair::of(
                    &p.position,
                    &p.velocity,
                    &p.angular_velocity,
                    &p.radius,
                    &p.mass,
                    i,
                    j,
                );
                if !pair.touches() {
                    return None;
                }
                let at = pair.motion.at_contact(self.law.slip_overlap_share());
                let mut h = self.list.history[k];
                let out = self.law.force(
                    self.pairs
                        .get(p.material[i] as usize, p.material[j] as usize),
                    &at.input(pair.r_eff, pair.m_eff, 0.0),
                    &mut h,
                );
                Some(ContactView {
                    i: i as u32,
                    j: j as u32,
                    normal_force: out.normal,
                    normal_force_elastic: out.normal_elastic,
                    tangential_force: out.tangential,
                    branch: pair.motion.d.into(),
                    overlap: at.overlap,
                    tangential_displacement: h,
                })
            })
        })
    }

    /// Particle–wall contacts at the current state (the force pass's kinematics).
    pub fn wall_contacts(&self) -> Vec<WallContactView> {
        let p = &self.particles;
        let nw = self.walls.len();
        let share = self.law.slip_overlap_share();
        let mut out = Vec::new();
        for i in 0..p.len() {
            for (w, wall) in self.walls.iter().enumerate() {
                if let Some(wc) = wall.contact(p.position[i], p.radius[i]) {
                    let at = kinematics::wall_contact(
                        wc.overlap,
                        wc.normal.into(),
                        p.radius[i],
                        p.velocity[i].into(),
                        p.angular_velocity[i],
                        share,
                    );
                    let mut h = self.wall_history[i * nw + w];
                    let o = self.law.force(
                        self.pairs
                            .get(p.material[i] as usize, wall.material() as usize),
                        &at.input(wc.r_eff, p.mass[i], 0.0),
                        &mut h,
                    );
                    out.push(WallContactView {
                        particle: i as u32,
                        wall: w as u32,
                        normal_force: o.normal,
                        normal_force_elastic: o.normal_elastic,
                        tangential_force: o.tangential,
                        normal: wc.normal,
                        overlap: wc.overlap,
                    });
                }
            }
        }
        out
    }
}
