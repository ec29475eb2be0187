use super::*;
use crate::test_support::*;
use std::f64::consts::PI;

fn ring_loading(ring: &HexRing, interval: u64, dp: f64) -> CuspLoading {
    let mut params = CuspLoadingParams::new(ring.centre, OverpressureHistory::step(dp).unwrap());
    params.exposure_interval = interval;
    params.exposure.reference_diameter = Some(SPACING);
    let ids: Vec<u32> = (0..ring.positions.len() as u32).collect();
    CuspLoading::new(params, &ring.positions, &ring.radii, &ids).unwrap()
}

#[test]
fn exposed_grains_get_overpressure_times_cross_section_radially() {
    let ring = HexRing::new(20.3, 26.0, DVec2::new(0.01, 0.02), 1, 0.1);
    let dp = 4.2e5;
    let mut loading = ring_loading(&ring, 100, dp);
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    let mut force = vec![DVec2::ZERO; n];
    loading.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut force);
    let expected = ring.lattice_exposed(|s| ring.in_cavity(s));
    for k in 0..n {
        if expected[k] {
            let magnitude = dp * PI * ring.radii[k] * ring.radii[k];
            // Δp0·πr² along a unit vector: a few ulps.
            assert!((force[k].length() - magnitude).abs() <= 1e-14 * magnitude);
            let radial = (ring.positions[k] - ring.centre).normalize();
            // The same unit vector, normalised twice: a few ulps.
            assert!(force[k].normalize().dot(radial) > 1.0 - 1e-14);
        } else {
            assert_eq!(force[k], DVec2::ZERO);
        }
    }
}

#[test]
fn isotropic_ring_feels_no_net_force() {
    // Equal grains on a lattice ring centred on a site: six-fold symmetric,
    // so the radial loads cancel to round-off.
    let ring = HexRing::new(20.3, 26.0, DVec2::new(-0.003, 0.004), 2, 0.0);
    let mut loading = ring_loading(&ring, 100, 1e5);
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    let mut force = vec![DVec2::ZERO; n];
    loading.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut force);
    let net: DVec2 = force.iter().sum();
    let total: f64 = force.iter().map(|f| f.length()).sum();
    assert!(total > 0.0);
    // Round-off of a few hundred forces that cancel by symmetry.
    assert!(net.length() < 1e-12 * total, "{net} vs {total}");
}

/// Velocity-Verlet on free (non-contacting) grains driven by the hook.
fn verlet(
    loading: &mut CuspLoading,
    x: &mut [DVec2],
    v: &mut [DVec2],
    radii: &[f64],
    ids: &[u32],
    dt: f64,
    steps: usize,
) {
    let mass: Vec<f64> = radii
        .iter()
        .map(|r| 4.0 / 3.0 * PI * r * r * r * 2700.0)
        .collect();
    let mut f = vec![DVec2::ZERO; x.len()];
    loading.apply_forces(0.0, x, radii, ids, &mut f);
    for step in 0..steps {
        for k in 0..x.len() {
            v[k] += 0.5 * dt * f[k] / mass[k];
            x[k] += dt * v[k];
        }
        f.iter_mut().for_each(|f| *f = DVec2::ZERO);
        loading.apply_forces((step + 1) as f64 * dt, x, radii, ids, &mut f);
        for k in 0..x.len() {
            v[k] += 0.5 * dt * f[k] / mass[k];
        }
    }
}

#[test]
fn work_equals_kinetic_energy_and_momentum_equals_impulse() {
    let ring = HexRing::new(15.3, 19.0, DVec2::ZERO, 3, 0.1);
    let dp = 2e5;
    // Exposure frozen: the force on each grain is constant in time
    // (radial motion keeps its direction), for which Verlet is exact.
    let mut loading = ring_loading(&ring, u64::MAX, dp);
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    let (mut x, mut v) = (ring.positions.clone(), vec![DVec2::ZERO; n]);
    let (dt, steps) = (1e-8, 500);
    verlet(&mut loading, &mut x, &mut v, &ring.radii, &ids, dt, steps);
    let mass: Vec<f64> = ring
        .radii
        .iter()
        .map(|r| 4.0 / 3.0 * PI * r * r * r * 2700.0)
        .collect();
    let kinetic: f64 = (0..n).map(|k| 0.5 * mass[k] * v[k].length_squared()).sum();
    assert!(kinetic > 0.0);
    // Verlet is exact for constant forces: round-off over 500 steps.
    assert!(
        (loading.work() - kinetic).abs() < 1e-12 * kinetic,
        "{} {kinetic}",
        loading.work()
    );
    let t = steps as f64 * dt;
    let impulse = OverpressureHistory::step(dp).unwrap().impulse(0.0, t);
    for k in 0..n {
        if loading.is_exposed(k as u32) {
            let expected = impulse * PI * ring.radii[k] * ring.radii[k];
            let p = mass[k] * v[k].length();
            // Constant force: the impulse is exact, round-off only.
            assert!((p - expected).abs() < 1e-12 * expected);
        } else {
            assert_eq!(v[k], DVec2::ZERO);
        }
    }
}

#[test]
fn exposure_is_recomputed_every_interval_and_follows_the_surface() {
    let ring = HexRing::new(20.3, 26.0, DVec2::ZERO, 4, 0.0);
    let mut loading = ring_loading(&ring, 10, 1e5);
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    // Carve a notch by moving its grains far into the cavity (they stay
    // in the list): the grains lining it become exposed at the next update.
    let notch = Notch::new(0.3, 20.3, 3.0, 2.0);
    let mut x = ring.positions.clone();
    for (k, &s) in ring.sites.iter().enumerate() {
        if notch.contains(s) {
            x[k] = ring.centre + s * 0.3;
        }
    }
    let mut f = vec![DVec2::ZERO; n];
    let before = loading.last_report().exposed_count;
    let initially: Vec<bool> = (0..n).map(|k| loading.is_exposed(k as u32)).collect();
    for step in 0..35 {
        loading.apply_forces(step as f64 * 1e-8, &x, &ring.radii, &ids, &mut f);
    }
    // Initial detection + updates at evaluations 10, 20, 30.
    assert_eq!(loading.recomputations(), 4);
    let after = loading.last_report().exposed_count;
    assert!(after > before, "{before} -> {after}");
    // Grains lining the notch deep inside were shadowed and are loaded now.
    let lining: Vec<usize> = (0..n)
        .filter(|&k| {
            let (along, across) = notch.along_across(ring.sites[k]);
            let wall = notch.half_width_at(along);
            along > 21.5 && across > wall && across < wall + 1.0
        })
        .collect();
    assert!(!lining.is_empty());
    for &k in &lining {
        assert!(!initially[k] && loading.is_exposed(k as u32), "grain {k}");
    }
}

#[test]
fn forces_follow_ids_when_the_engine_reorders_its_arrays() {
    let ring = HexRing::new(15.3, 19.0, DVec2::ZERO, 5, 0.1);
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    let mut a = ring_loading(&ring, 100, 3e5);
    let mut fa = vec![DVec2::ZERO; n];
    a.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut fa);
    // Same grains stored in reversed order, after the first detection.
    let mut b = ring_loading(&ring, 100, 3e5);
    let rid: Vec<u32> = ids.iter().rev().copied().collect();
    let rx: Vec<DVec2> = ring.positions.iter().rev().copied().collect();
    let rr: Vec<f64> = ring.radii.iter().rev().copied().collect();
    let mut fb = vec![DVec2::ZERO; n];
    b.apply_forces(0.0, &rx, &rr, &rid, &mut fb);
    for k in 0..n {
        assert_eq!(fb[n - 1 - k], fa[k]);
    }
}

#[test]
fn loaded_list_matches_a_per_grain_reference_through_updates_and_reorders() {
    // Reference: the force law and trapezoidal work evaluated over every
    // grain by id, using the exposure each call reports.
    let ring = HexRing::new(20.3, 26.0, DVec2::ZERO, 8, 0.1);
    let n = ring.positions.len();
    let mut loading = ring_loading(&ring, 10, 3e5);
    let notch = Notch::new(1.0, 20.3, 4.0, 2.5);
    let mut x = ring.positions.clone();
    let mut ids: Vec<u32> = (0..n as u32).collect();
    let mut r = ring.radii.clone();
    let mut last: Vec<Option<(DVec2, DVec2)>> = vec![None; n];
    let mut reference_work = 0.0;
    let mut rng = dem::random::pcg32(1);
    let mut jitter = || {
        use dem::random::Draws;
        (rng.uniform() - 0.5) * 1e-3 * SPACING
    };
    for eval in 0..60 {
        // Outward drift plus noise, a notch opening at 25, a reversal
        // of the storage order at 33.
        for xk in x.iter_mut() {
            let radial = xk.normalize();
            *xk += radial * 1e-3 * SPACING + DVec2::new(jitter(), jitter());
        }
        if eval == 25 {
            for k in 0..n {
                if notch.contains(ring.sites[ids[k] as usize]) {
                    x[k] *= 0.3;
                }
            }
        }
        if eval == 33 {
            x.reverse();
            ids.reverse();
            r.reverse();
        }
        let t = eval as f64 * 1e-8;
        let mut f = vec![DVec2::ZERO; n];
        loading.apply_forces(t, &x, &r, &ids, &mut f);
        for k in 0..n {
            let id = ids[k] as usize;
            let expected = if loading.is_exposed(ids[k]) {
                cusp_force(DVec2::ZERO, 3e5, x[k], r[k])
            } else {
                DVec2::ZERO
            };
            assert_eq!(f[k], expected, "eval {eval}, grain {id}");
            if let Some((x_old, f_old)) = last[id] {
                reference_work += 0.5 * (f_old + expected).dot(x[k] - x_old);
            }
            last[id] = Some((x[k], expected));
        }
    }
    assert!(loading.take_error().is_none());
    assert_eq!(loading.recomputations(), 6);
    let w = loading.work();
    // (Negative: the notch grains were moved inwards against the load.)
    assert!(w != 0.0);
    // Same terms summed in another order: round-off only.
    assert!(
        (w - reference_work).abs() < 1e-12 * w.abs(),
        "{w} vs {reference_work}"
    );
}

#[test]
fn grains_appearing_mid_run_are_picked_up_without_spurious_work() {
    let ring = HexRing::new(15.3, 19.0, DVec2::ZERO, 7, 0.0);
    let mut loading = ring_loading(&ring, 100, 2e5);
    let (mut x, mut r) = (ring.positions.clone(), ring.radii.clone());
    let mut ids: Vec<u32> = (0..x.len() as u32).collect();
    let mut f = vec![DVec2::ZERO; x.len()];
    loading.apply_forces(0.0, &x, &r, &ids, &mut f);
    // A grain enters the cavity (new id): exposure is redone at once and
    // the newcomer is loaded; nothing moved, so no work is done.
    x.push(DVec2::new(5.0 * SPACING, 0.0));
    r.push(0.5 * SPACING);
    ids.push(x.len() as u32 - 1);
    f.push(DVec2::ZERO);
    f.iter_mut().for_each(|f| *f = DVec2::ZERO);
    loading.apply_forces(1e-8, &x, &r, &ids, &mut f);
    assert!(loading.take_error().is_none());
    assert_eq!(loading.recomputations(), 2);
    assert!(loading.is_exposed(ids[ids.len() - 1]));
    assert!(f.last().unwrap().x > 0.0);
    assert_eq!(loading.work(), 0.0);
}

#[test]
fn failures_inside_the_hook_are_kept_for_the_driver() {
    let ring = HexRing::new(10.3, 13.0, DVec2::ZERO, 6, 0.0);
    let mut loading = ring_loading(&ring, 1, 1e5);
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    let mut x = ring.positions.clone();
    x[7] = DVec2::new(f64::NAN, 0.0);
    let mut f = vec![DVec2::ZERO; n];
    loading.apply_forces(0.0, &x, &ring.radii, &ids, &mut f);
    loading.apply_forces(1e-8, &x, &ring.radii, &ids, &mut f);
    let err = loading.take_error().expect("error kept");
    assert!(matches!(err, Error::Invalid(m) if m.contains("grain 7")));
    assert!(loading.take_error().is_none());
}

#[test]
fn bad_parameters_are_refused() {
    let ring = HexRing::new(10.3, 13.0, DVec2::ZERO, 6, 0.0);
    let ids: Vec<u32> = (0..ring.positions.len() as u32).collect();
    let mut p = CuspLoadingParams::new(DVec2::ZERO, OverpressureHistory::step(1e5).unwrap());
    p.exposure_interval = 0;
    let err = CuspLoading::new(p.clone(), &ring.positions, &ring.radii, &ids).unwrap_err();
    assert!(matches!(err, Error::Invalid(m) if m.contains("exposure_interval")));
    p.exposure_interval = 10;
    p.centre = [f64::INFINITY, 0.0];
    let err = CuspLoading::new(p, &ring.positions, &ring.radii, &ids).unwrap_err();
    assert!(matches!(err, Error::Invalid(m) if m.contains("loading.centre")));
}

#[test]
fn parameters_read_from_a_case_file_fragment() {
    let json = r#"{"centre": [0.0, 0.0],
        "pressure": {"kind": "step-exponential", "overpressure": 3e5, "onset": 0.0, "decay_time": 1e-4},
        "exposure": {"throat_fraction": 0.3}}"#;
    let p: CuspLoadingParams = serde_json::from_str(json).unwrap();
    p.validate().unwrap();
    assert_eq!(p.exposure_interval, DEFAULT_EXPOSURE_INTERVAL);
    assert_eq!(p.exposure.throat_fraction, 0.3);
    assert_eq!(
        p.exposure.band_margin,
        ExposureParams::default().band_margin
    );
    let bad = r#"{"centre": [0.0, 0.0], "pressure": {"kind": "step", "overpressure": 1e5, "onset": 0.0}, "intervall": 3}"#;
    assert!(serde_json::from_str::<CuspLoadingParams>(bad).is_err());
}
