//! Many-body checks: conservation, energy budget, determinism, list invariance.

use dem::random::{pcg32, Draws};
use dem::{ContactInput, ContactLaw, ContactOutput, HertzMindlin, PairProps};
use dem::{DemParams, Material, ParticleSet, System};
use glam::DVec2;

/// A dense random monolayer: jittered hexagonal lattice (spacing 50 µm), radii
/// 24–25.5 µm (some initial overlaps up to 1 µm), random velocities σ = `speed`
/// and spins.
fn packing(nx: usize, ny: usize, speed: f64, material: &Material, seed: u64) -> ParticleSet {
    let mut rng = pcg32(seed);
    let mut p = ParticleSet::new();
    let a = 50e-6;
    for row in 0..ny {
        for col in 0..nx {
            let x = DVec2::new(
                (col as f64 + 0.5 * (row % 2) as f64) * a,
                row as f64 * a * 0.75f64.sqrt(),
            ) + DVec2::new(rng.uniform() - 0.5, rng.uniform() - 0.5) * 1e-6;
            let r = 24e-6 + 1.5e-6 * rng.uniform();
            let (g1, g2) = rng.normal_pair();
            p.push(x, DVec2::new(g1, g2) * speed, r, material, 0);
        }
    }
    for w in p.angular_velocity.iter_mut() {
        *w = (rng.uniform() - 0.5) * 2.0 * speed / 25e-6;
    }
    p
}

fn soft(e: f64, mu: f64) -> Material {
    Material {
        restitution: e,
        friction: mu,
        ..Material::quartz()
    }
}

fn params(track: bool) -> DemParams {
    DemParams {
        softening: 1000.0,
        track_energy: track,
        ..DemParams::default()
    }
}

/// Total linear and angular momentum are conserved to round-off: every pair force
/// is exactly antisymmetric and the lever arms add up to the centre distance.
#[test]
fn momentum_is_conserved() {
    let m = soft(0.7, 0.7);
    let mut s = System::new(packing(20, 20, 1.0, &m, 1), vec![m], vec![], params(true)).unwrap();
    s.synchronize().unwrap();
    let (p0, l0) = s.momentum();
    let ps = s.particles();
    let p_scale: f64 = (0..ps.len())
        .map(|i| ps.mass[i] * ps.velocity[i].length())
        .sum();
    let l_scale: f64 = (0..ps.len())
        .map(|i| ps.mass[i] * ps.position[i].length() * ps.velocity[i].length())
        .sum();
    s.advance(3000).unwrap();
    s.synchronize().unwrap();
    let (p1, l1) = s.momentum();
    println!(
        "contacts/particle {:.3}, dissipated {:.2} E_0, Δp/scale {:.2e}, ΔL/scale {:.2e}",
        s.contacts_per_particle(),
        s.energy().dissipated() / s.energy().initial_total,
        (p1 - p0).length() / p_scale,
        (l1 - l0).abs() / l_scale
    );
    // The grains collide (else nothing is tested): 79 % of E_0 is dissipated.
    assert!(s.energy().dissipated() > 0.05 * s.energy().initial_total);
    // Round-off of the pair sums: measured 1e-16 and 2e-16; a pair force or
    // torque that is not antisymmetric would leave O(1) of a contact's impulse.
    assert!((p1 - p0).length() / p_scale < 1e-12);
    assert!((l1 - l0).abs() / l_scale < 1e-12);
}

fn budget(e: f64, mu: f64, dt_fraction: f64, steps: u64) -> (f64, dem::EnergyAccount) {
    let m = soft(e, mu);
    let p = DemParams {
        dt_fraction,
        ..params(true)
    };
    let mut s = System::new(packing(20, 20, 1.0, &m, 2), vec![m], vec![], p).unwrap();
    s.advance(steps).unwrap();
    s.synchronize().unwrap();
    let acc = s.energy();
    (acc.budget_error(), acc)
}

/// e = 1, μ = 0: total energy is conserved up to the O(dt²) velocity-Verlet error,
/// which drops 4× when dt halves (measured: 2.4e-5 at dt 2 %, 5.9e-6 at 1 %,
/// ratio 4.0). 1e-4 is 17× the measured error at 1 %; a first-order error
/// would only halve (ratio 2), which 2.5 rules out.
#[test]
fn energy_conserved_elastic_frictionless() {
    let (err1, a) = budget(1.0, 0.0, 0.02, 1500);
    let (err2, _) = budget(1.0, 0.0, 0.01, 3000);
    println!("e=1 μ=0: budget error {err1:.3e} (dt 2 %), {err2:.3e} (dt 1 %); {a:?}");
    assert!(a.dissipated() == 0.0);
    assert!(err2 < 1e-4, "{err2}");
    assert!(err1 / err2 > 2.5, "{err1} {err2}");
}

/// With damping and friction the account closes: E − E_0 + D − W = O(dt²)
/// (measured 4.8e-5 at dt 2 %, 1.2e-5 at 1 %: ratio 4.0; bounds as above). A
/// term left out would show at its own size: each dissipation here is 15–45 %
/// of E_0. The friction term is a residual of the tangential work, so this does
/// not check it: `sliding_friction_matches_coulomb_work` does.
#[test]
fn energy_budget_closes_with_damping_and_friction() {
    let (err1, a) = budget(0.7, 0.7, 0.02, 1500);
    let (err2, b) = budget(0.7, 0.7, 0.01, 3000);
    println!("e=0.7 μ=0.7: budget error {err1:.3e} (dt 2 %), {err2:.3e} (dt 1 %)\n{a:?}\n{b:?}");
    assert!(b.dissipated_normal_damping > 0.0 && b.dissipated_friction > 0.0);
    // Real collisions: 80 % of E_0 is dissipated (measured).
    assert!(b.dissipated() > 0.05 * b.initial_total);
    assert!(err2 < 1e-4, "{err2}");
    assert!(err1 / err2 > 2.5, "{err1} {err2}");
}

fn final_state(threads: usize, skin: f64, sort: u32) -> (Vec<DVec2>, Vec<DVec2>, Vec<f64>) {
    let m = soft(0.7, 0.7);
    let p = DemParams {
        skin,
        sort_every_rebuilds: sort,
        ..params(true)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s = System::new(packing(40, 40, 1.0, &m, 3), vec![m], vec![], p).unwrap();
        s.advance(1500).unwrap();
        s.synchronize().unwrap();
        let ps = s.particles();
        (
            ps.to_original_order(&ps.position),
            ps.to_original_order(&ps.velocity),
            ps.to_original_order(&ps.angular_velocity),
        )
    })
}

/// Bitwise identical results for 1 and 2 threads (and more).
#[test]
fn deterministic_across_thread_counts() {
    let a = final_state(1, 5e-6, 0);
    let b = final_state(2, 5e-6, 0);
    let c = final_state(3, 5e-6, 0);
    assert!(a == b && a == c);
}

/// Neighbour rows are sorted and non-touching entries add nothing, so the skin
/// (hence when lists are rebuilt) cannot change a single bit: this also checks
/// that tangential history survives rebuilds. Spatial sorting changes the
/// summation order only: agreement to round-off.
#[test]
fn skin_and_sorting_do_not_change_results() {
    let a = final_state(2, 5e-6, 0);
    let b = final_state(2, 0.5e-6, 0);
    assert!(a == b);
    let c = final_state(2, 2e-6, 1);
    let scale = 50e-6 * 40.0;
    let dx =
        a.0.iter()
            .zip(&c.0)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max);
    println!("max position difference with sorting: {dx:.3e} m");
    // Summation order only: measured 3.4e-19 m (a few ulps of 1 mm); a lost or
    // doubled contact would move grains by ≫ 1e-15 m in 1500 steps.
    assert!(dx < 1e-12 * scale, "{dx}");
}

/// Everything a bitwise comparison of two runs looks at: positions, velocities and
/// spins in the input order, and the energy-budget error's bits.
type ExactState = (Vec<DVec2>, Vec<DVec2>, Vec<f64>, u64);

fn exact_state<L: ContactLaw>(s: &System<L>) -> ExactState {
    let ps = s.particles();
    (
        ps.to_original_order(&ps.position),
        ps.to_original_order(&ps.velocity),
        ps.to_original_order(&ps.angular_velocity),
        s.energy().budget_error().to_bits(),
    )
}

/// The row skip is exact: it only leaves out scans that would find no contact, so
/// switching it off changes no bit — in a stiff packing where almost every row is
/// skipped and in a soft one with many collisions, across neighbour rebuilds.
/// Non-temporal stores of the next state (`DemParams::stream_min_grains`) change
/// no bit, with colliding and with barely moving grains, on one and two threads.
#[test]
fn streamed_stores_change_no_bit() {
    let run = |softening: f64, speed: f64, stream_min_grains: usize, threads: usize| {
        let m = Material {
            young: 71.9e9 / softening,
            ..soft(0.7, 0.7)
        };
        let p = DemParams {
            track_energy: true,
            stream_min_grains,
            ..DemParams::default()
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = System::new(packing(30, 30, speed, &m, 7), vec![m], vec![], p).unwrap();
            s.advance(1500).unwrap();
            s.synchronize().unwrap();
            exact_state(&s)
        })
    };
    for (softening, speed) in [(1.0, 1.0), (1000.0, 2.0)] {
        let plain = run(softening, speed, usize::MAX, 2);
        assert!(
            plain == run(softening, speed, 0, 2),
            "softening {softening}, 2 threads"
        );
        assert!(
            plain == run(softening, speed, 0, 1),
            "softening {softening}, 1 thread"
        );
    }
}

/// Hertz-Mindlin that does not say its conventions are the defaults: the kernel
/// then takes its general contact loop (the conventions read per contact, two
/// scalar calls per lane pair) instead of the one expanded for the defaults.
#[derive(Clone, Default)]
struct GeneralPath(HertzMindlin);

impl ContactLaw for GeneralPath {
    fn force(&self, pair: &PairProps, c: &ContactInput, history: &mut f64) -> ContactOutput {
        self.0.force(pair, c, history)
    }
    fn slip_overlap_share(&self) -> f64 {
        self.0.slip_overlap_share()
    }
    fn default_conventions(&self) -> bool {
        false
    }
}

/// The contact loop expanded for the default conventions and the general one give
/// the same bits, colliding and barely moving.
#[test]
fn default_conventions_loop_changes_no_bit() {
    for (softening, speed) in [(1.0, 1.0), (1000.0, 2.0)] {
        let m = Material {
            young: 71.9e9 / softening,
            ..soft(0.7, 0.7)
        };
        let p = || DemParams {
            track_energy: true,
            ..DemParams::default()
        };
        let mut a = System::new(packing(30, 30, speed, &m, 7), vec![m], vec![], p()).unwrap();
        let mut b = System::with_law(
            packing(30, 30, speed, &m, 7),
            vec![m],
            vec![],
            p(),
            GeneralPath::default(),
        )
        .unwrap();
        a.advance(1500).unwrap();
        a.synchronize().unwrap();
        b.advance(1500).unwrap();
        b.synchronize().unwrap();
        assert!(exact_state(&a) == exact_state(&b), "softening {softening}");
    }
}

#[test]
fn row_skip_changes_no_bit() {
    let run = |softening: f64, speed: f64, skip: bool| {
        let m = Material {
            young: 71.9e9 / softening,
            ..soft(0.7, 0.7)
        };
        let p = DemParams {
            skip_separated_rows: skip,
            track_energy: true,
            ..DemParams::default()
        };
        let mut s = System::new(packing(30, 30, speed, &m, 5), vec![m], vec![], p).unwrap();
        s.advance(3000).unwrap();
        s.synchronize().unwrap();
        (exact_state(&s), s.timings())
    };
    for (softening, speed) in [(1.0, 1.0), (1000.0, 2.0)] {
        let (on, t_on) = run(softening, speed, true);
        let (off, t_off) = run(softening, speed, false);
        let skipped = t_on.rows_skipped as f64 / (t_on.rows_skipped + t_on.rows_scanned) as f64;
        println!(
            "softening {softening}: {:.1} % of rows skipped, {} builds",
            100.0 * skipped,
            t_on.builds
        );
        assert_eq!(t_off.rows_skipped, 0);
        assert!(
            skipped > 0.05,
            "the skip must actually happen here: {skipped}"
        );
        if softening > 1.0 {
            // Colliding: rows evaluated without a scan, some of whose contacts
            // opened there, are part of what is compared.
            println!(
                "  {} rows listed, {} listed contacts opened",
                t_on.rows_listed, t_on.listed_contacts_opened
            );
            assert!(t_on.rows_listed > 1000 && t_on.listed_contacts_opened > 10);
        }
        assert!(
            on == off,
            "softening {softening}: results differ with the skip"
        );
    }
}

/// Leaving dormant chunks alone (grains at rest ahead of a front) is exact
/// too: a loose lattice at rest with a row of fast grains hitting it, an
/// external force on a few grains near that row (chunks with a force stay
/// awake, the far ones sleep); with and without the skip the states agree to
/// the bit, and the far part of the lattice sleeps most of the time.
#[test]
fn resting_skip_changes_no_bit() {
    struct Push;
    impl dem::ExternalForces for Push {
        fn apply(&mut self, _pass: &dem::ForcePass, p: &ParticleSet, f: &mut dem::ForceSlots) {
            for k in 0..f.len() {
                if p.id[k] < 900 && p.id[k].is_multiple_of(97) {
                    f.add(k, DVec2::new(1e-6, 0.0));
                }
            }
        }
    }
    let run = |skip: bool, cell_order: dem::CellOrder| {
        let m = soft(0.7, 0.7);
        let mut p = packing(60, 60, 0.0, &m, 7);
        for (k, r) in p.radius.iter_mut().enumerate() {
            *r = 20e-6 + 1e-6 * (k % 3) as f64; // apart: no initial contacts
        }
        p = ParticleSet::from_positions(&p.position, &p.radius, &m);
        for k in 0..60 {
            p.velocity[k] = DVec2::new(0.0, 3.0); // the first lattice row moves in
        }
        let params = DemParams {
            skip_resting: skip,
            softening: 1000.0,
            cell_order,
            ..DemParams::default()
        };
        let mut s = System::new(p, vec![m], vec![], params).unwrap();
        for _ in 0..2000 {
            s.step_with(&mut Push).unwrap();
        }
        s.synchronize_with(&mut Push).unwrap();
        (exact_state(&s), s.timings())
    };
    for order in [dem::CellOrder::Rows, dem::CellOrder::Tiles] {
        let (on, t_on) = run(true, order);
        let (off, t_off) = run(false, order);
        let rows = (t_on.rows_skipped + t_on.rows_scanned) as f64;
        println!(
            "{order:?}: rows skipped {:.1} %, in dormant blocks {:.1} %",
            100.0 * t_on.rows_skipped as f64 / rows,
            100.0 * t_on.resting_skipped as f64 / rows
        );
        assert_eq!(t_off.resting_skipped, 0);
        assert!(t_on.resting_skipped as f64 > 0.3 * rows, "{t_on:?}");
        assert!(on == off, "{order:?}: results differ with the dormant skip");
    }
}

/// A constant body force (like the loading modes' external forces) pushing grains
/// into a steel drum (circle wall, particles inside) and a plane floor: the
/// account closes with the external work, O(dt²), and momentum is not conserved
/// (walls push back).
#[test]
fn budget_closes_with_external_force_and_walls() {
    struct Push;
    impl dem::ExternalForces for Push {
        fn apply(&mut self, _pass: &dem::ForcePass, p: &ParticleSet, f: &mut dem::ForceSlots) {
            for (i, fi) in f.all_mut().iter_mut().enumerate() {
                // Towards +x, proportional to the grain's projected area: 0.1 bar.
                *fi = DVec2::new(1e4 * std::f64::consts::PI * p.radius[i] * p.radius[i], 0.0);
            }
        }
    }
    let run = |dt_fraction: f64, steps: u64| {
        let m = soft(0.7, 0.7);
        let p = DemParams {
            dt_fraction,
            ..params(true)
        };
        let ps = packing(12, 12, 0.5, &m, 5);
        let centre = DVec2::new(6.0 * 50e-6, 5.0 * 43.3e-6);
        let walls = vec![
            dem::Wall::Circle {
                centre,
                radius: 420e-6,
                inside: true,
                material: 1,
            },
            dem::Wall::plane(DVec2::new(0.0, -60e-6), DVec2::Y, 1),
        ];
        // The wall is softened with the particles by `params.softening`.
        let mut s = System::new(ps, vec![m, Material::steel_wall()], walls, p).unwrap();
        for _ in 0..steps {
            s.step_with(&mut Push).unwrap();
        }
        s.synchronize_with(&mut Push).unwrap();
        let wall_contacts = s.wall_contacts().len();
        (s.energy(), wall_contacts)
    };
    let (a, wa) = run(0.02, 2000);
    let (b, wb) = run(0.01, 4000);
    println!(
        "external: budget {:.3e} (dt 2 %) {:.3e} (dt 1 %), wall contacts {wa} {wb}\n{b:?}",
        a.budget_error(),
        b.budget_error()
    );
    // The force does real work (18 E_0, measured) and grains touch the walls.
    assert!(b.external_work > 0.5 * b.initial_total, "{b:?}");
    assert!(wb > 0, "grains reach the drum");
    // O(dt²) as above: measured 5.9e-6 (dt 2 %) and 1.5e-6 (dt 1 %), ratio 4.0.
    assert!(b.budget_error() < 1e-4, "{b:?}");
    assert!(a.budget_error() / b.budget_error() > 2.5);
}

/// A non-finite velocity stops the run wherever it appears (not only on the last
/// row of a chunk, nor only in the last chunk: `f64::max` drops a NaN met
/// earlier), in the fused pass and in the half kick after a synchronisation. 100
/// grains make two chunks (64 + 36 slots).
#[test]
fn non_finite_velocity_anywhere_stops_the_run() {
    let m = soft(0.7, 0.7);
    for bad in [f64::NAN, f64::INFINITY] {
        for slot in [0usize, 17, 99] {
            for synced in [false, true] {
                let mut s = System::new(
                    packing(10, 10, 0.5, &m, 3),
                    vec![m],
                    vec![],
                    DemParams::default(),
                )
                .unwrap();
                s.advance(5).unwrap();
                s.particles_mut().velocity[slot] = DVec2::new(bad, 0.0);
                if synced {
                    // A force pass with the bad state, then a step starting from it.
                    let first = s.synchronize().and_then(|_| s.step());
                    assert!(first.is_err(), "slot {slot}, {bad}: not stopped");
                } else {
                    let err = s
                        .step()
                        .expect_err("a non-finite velocity must stop the run");
                    assert!(err.to_string().contains("non-finite"), "{err}");
                }
            }
        }
    }
}

/// A constant force pressing one grain onto a plane wall (a load, not gravity:
/// the grain's weight is ~1e-9 of it).
struct PressDown(f64);

impl dem::ExternalForces for PressDown {
    fn apply(&mut self, _pass: &dem::ForcePass, _p: &ParticleSet, f: &mut dem::ForceSlots) {
        f.add(0, DVec2::new(0.0, -self.0));
    }
}

/// Friction of the energy account against the analytic Coulomb work of a
/// sphere sliding on a plane. The account books friction as the tangential work
/// minus the tangential damping and spring energy (a residual), so its budget
/// closes whatever the split; here the split itself is checked.
///
/// A quartz grain (Table 2) sits on a steel wall at the Hertz equilibrium
/// overlap of a load F (δ = 1e-4 r, so the normal force stays F and the lever
/// arm l = r − δ/2), and is launched along the wall at u0 without spin. While
/// it slides, the wall pulls the contact point back with μF: the slip speed
/// u = v − ωl falls at a = (μF/m)(1 + m l²/I) until it rolls at t_s = u0/a,
/// after a slip s = u0²/(2a). Coulomb's work is μF·s = m u0²/(2(1 + m l²/I))
/// (m u0²/7 for l = r), and u(t) integrates to μF(u0 t − a t²/2) on the way.
/// Mid-slide and after rolling sets in, the account's friction term must be that
/// work; the final state must roll at v = u0 (m l²/I)/(1 + m l²/I) (5/7 u0).
///
/// Under the elastic cap (the default) a sliding contact has no damping part, so
/// the work is all friction. Under the whole-normal-force cap (LAMMPS) the
/// damping part γ_t u is kept while sliding and booked as tangential damping,
/// so friction + tangential damping is the Coulomb work; the wall pair's e is
/// raised to 0.99 there so that γ_t u0 < μF (the contact starts sticking, not
/// with a spring set by the cap at t = 0) while the damping part still takes up
/// to 80 % of the sliding force.
#[test]
fn sliding_friction_matches_coulomb_work() {
    use dem::{CoulombCap, Wall};
    let (quartz, steel) = (Material::quartz(), Material::steel_wall());
    let (r, u0): (f64, f64) = (25e-6, 1.0);
    // Table 2: a particle–wall pair takes the wall's μ.
    let mu = steel.friction;
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * quartz.density;
    let inertia = 0.4 * m * r * r;
    // Hertz sphere on a plane: R* = r, 1/Y* = Σ (1 − ν²)/Y, 1/G* = Σ 2(2 − ν)(1 + ν)/Y.
    let y_eff = 1.0
        / ((1.0 - quartz.poisson.powi(2)) / quartz.young
            + (1.0 - steel.poisson.powi(2)) / steel.young);
    let g_eff = 1.0
        / (2.0 * (2.0 - quartz.poisson) * (1.0 + quartz.poisson) / quartz.young
            + 2.0 * (2.0 - steel.poisson) * (1.0 + steel.poisson) / steel.young);
    let overlap = 1e-4 * r;
    let load = 4.0 / 3.0 * y_eff * r.sqrt() * overlap.powf(1.5);
    let arm = r - 0.5 * overlap;
    let k = 1.0 + m * arm * arm / inertia;
    let decel = mu * load / m * k;
    let t_slide = u0 / decel;
    let coulomb = |t: f64| mu * load * (u0 * t - 0.5 * decel * t * t);
    let total_work = coulomb(t_slide);
    assert!((total_work / (m * u0 * u0 / 7.0) - 1.0).abs() < 1e-3); // l = r(1 − 5e-5)
                                                                    // Mindlin k_t = 8G*√(rδ): the spring holds μF at a tangential displacement
                                                                    // μF/k_t = 6e-10 m, 3.5e-4 of the slip s = 1.7e-6 m. Its energy at the cap,
                                                                    // ½ μF·μF/k_t, is what the spring can hold out of the work (when sliding
                                                                    // starts) and leave to the damping (when it stops): 1.7e-4 of the work.
    let k_t = 8.0 * g_eff * (r * overlap).sqrt();
    let spring_share = 0.5 * (mu * load).powi(2) / k_t / total_work;
    assert!(spring_share < 2e-4, "{spring_share}");
    for cap in [CoulombCap::ElasticNormal, CoulombCap::TotalNormal] {
        let mut p = ParticleSet::new();
        p.push(
            DVec2::new(0.0, r - overlap),
            DVec2::new(u0, 0.0),
            r,
            &quartz,
            0,
        );
        let law = HertzMindlin {
            coulomb_cap: cap,
            ..HertzMindlin::default()
        };
        let walls = vec![Wall::plane(DVec2::ZERO, DVec2::Y, 1)];
        let mut s =
            System::with_law(p, vec![quartz, steel], walls, DemParams::default(), law).unwrap();
        assert_eq!(s.pairs_mut().get(0, 1).friction, mu);
        if cap == CoulombCap::TotalNormal {
            let e = 0.99;
            let materials = s.materials().to_vec();
            s.pairs_mut().set_pair(&materials, 0, 1, e, mu);
            // γ_t = −2√(5/6) β √(S_t m), S_t = 8G*√(rδ), β = ln e/√(ln²e + π²).
            let beta = e.ln() / (e.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt();
            let gamma_t = -2.0 * (5.0f64 / 6.0).sqrt() * beta * (k_t * m).sqrt();
            let share = gamma_t * u0 / (mu * load);
            assert!(
                share > 0.5 && share < 1.0,
                "damping part {share} of the cap"
            );
        }
        let mut press = PressDown(load);
        let dt = s.dt();
        let account = |s: &System<HertzMindlin>| {
            let e = s.energy();
            match cap {
                CoulombCap::ElasticNormal => e.dissipated_friction,
                CoulombCap::TotalNormal => e.dissipated_friction + e.dissipated_tangential_damping,
            }
        };
        // Mid-slide.
        let half = (0.5 * t_slide / dt).round() as u64;
        for _ in 0..half {
            s.step_with(&mut press).unwrap();
        }
        s.synchronize_with(&mut press).unwrap();
        let (got, want) = (account(&s), coulomb(s.time()));
        let e = s.energy();
        println!(
            "{cap:?}: at t_s/2 friction {:.6e} J + tangential damping {:.6e} J, Coulomb {want:.6e} J \
             (rel {:.1e})",
            e.dissipated_friction,
            e.dissipated_tangential_damping,
            got / want - 1.0
        );
        // What the spring holds is the only difference: 1.7e-4 of the work.
        assert!(
            (got / want - 1.0).abs() < 1e-3,
            "{cap:?}: {got:e} vs {want:e}"
        );
        match cap {
            // Sliding under the elastic cap: no damping part at all.
            CoulombCap::ElasticNormal => assert_eq!(e.dissipated_tangential_damping, 0.0),
            // The damping part is a large share of the sliding force here.
            CoulombCap::TotalNormal => assert!(e.dissipated_tangential_damping > 0.2 * got),
        }
        // Rolling: 1.5 t_s lets the stick oscillation (period 0.08 t_s) die out
        // where e = 0.9 damps it.
        let end = (1.5 * t_slide / dt).round() as u64;
        for _ in half..end {
            s.step_with(&mut press).unwrap();
        }
        s.synchronize_with(&mut press).unwrap();
        let e = s.energy();
        let got = account(&s);
        let ps = s.particles();
        let (v, w) = (ps.velocity[0].x, ps.angular_velocity[0]);
        let v_roll = u0 * (k - 1.0) / k;
        println!(
            "{cap:?}: friction (+ damping) {got:.6e} J, Coulomb {total_work:.6e} J (rel {:.1e}); \
             v {v:.6} (rolling {v_roll:.6}), slip {:.3e} m/s; tangential damping {:.3e} J, \
             normal {:.3e} J",
            got / total_work - 1.0,
            v + w * arm,
            e.dissipated_tangential_damping,
            e.dissipated_normal_damping
        );
        // What the spring held when it stopped (1.7e-4 of the work) is left to
        // the damping or to the spring: 1e-3 bounds it with room.
        assert!(
            (got / total_work - 1.0).abs() < 1e-3,
            "{cap:?}: {got:e} vs {total_work:e}"
        );
        // At the equilibrium overlap the normal spring hardly moves.
        assert!(e.dissipated_normal_damping < 1e-6 * total_work, "{e:?}");
        // The residual account closes (O(dt²)), as everywhere.
        assert!(e.budget_error() < 1e-6, "{e:?}");
        if cap == CoulombCap::ElasticNormal {
            // Rolling without slip at 5/7 u0; the stick oscillation left holds
            // at most the spring's 1.7e-4 of the work, ~1 % of u0 in slip speed
            // when undamped, 4e-4 after six damped periods: 1e-3.
            assert!(
                (v / v_roll - 1.0).abs() < 1e-3,
                "{cap:?}: v {v} vs {v_roll}"
            );
            assert!(
                (v + w * arm).abs() < 1e-3 * u0,
                "{cap:?}: slip {}",
                v + w * arm
            );
        }
    }
}
