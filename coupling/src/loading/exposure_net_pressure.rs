//! The net-pressure reading of the cusp loading (`exposure.force =
//! "net-pressure"`) against exact answers on lattice packings whose wetted
//! sectors are known from the geometry; the paper's reading on the same
//! packings for contrast.

use super::*;
use crate::test_support::*;
use std::f64::consts::PI;

/// The loading of `positions`/`radii` around `centre` in the given reading,
/// and the forces of its first evaluation.
fn forces(
    positions: &[DVec2],
    radii: &[f64],
    centre: DVec2,
    reading: ExposureForce,
) -> (CuspLoading, Vec<DVec2>) {
    let mut params = CuspLoadingParams::new(centre, OverpressureHistory::step(DP).unwrap());
    params.exposure.reference_diameter = Some(SPACING);
    params.exposure.force = reading;
    let ids: Vec<u32> = (0..positions.len() as u32).collect();
    let mut loading = CuspLoading::new(params, positions, radii, &ids).unwrap();
    let mut f = vec![DVec2::ZERO; positions.len()];
    loading.apply_forces(0.0, positions, radii, &ids, &mut f);
    assert!(loading.take_error().is_none());
    (loading, f)
}

const DP: f64 = 3.0e5;

/// The paper's force on a grain of radius `r` (m): `Δp0·π r²` (N).
fn paper_magnitude(r: f64) -> f64 {
    DP * PI * r * r
}

/// Index of the grain on the lattice site `site` (in spacings).
fn grain_at(ring: &HexRing, site: DVec2) -> usize {
    ring.sites
        .iter()
        .position(|&s| (s / SPACING - site).length() < 1e-9)
        .unwrap_or_else(|| panic!("no grain at {site}"))
}

fn assert_close(f: DVec2, expected: DVec2, scale: f64, what: &str) {
    assert!(
        (f - expected).length() <= 1e-12 * scale,
        "{what}: {f} vs {expected}"
    );
}

#[test]
fn grain_wetted_all_round_feels_no_net_pressure() {
    // A grain detached in the cavity of a sealed ring (touching lattice
    // neighbours): every pore around it is cavity void.
    let mut ring = HexRing::new(10.3, 14.0, DVec2::ZERO, 1, 0.0);
    let loose = DVec2::new(3.1, 2.3) * SPACING;
    ring.positions.push(loose);
    ring.radii.push(0.5 * SPACING);
    ring.sites.push(loose);
    let k = ring.positions.len() - 1;
    let scale = paper_magnitude(0.5 * SPACING);
    let (net, f) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::NetPressure,
    );
    assert!(net.is_exposed(k as u32));
    assert!(net.wetted_integral(k as u32).unwrap().length() < 1e-14);
    assert_close(f[k], DVec2::ZERO, scale, "net pressure");
    // The paper's reading pushes it outwards all the same.
    let (paper, f) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::Paper,
    );
    assert_eq!(paper.wetted_integral(k as u32), None);
    assert_close(f[k], loose.normalize() * scale, scale, "paper");
}

#[test]
fn grain_wetted_on_one_half_plane_gets_the_papers_force_along_its_normal() {
    // A disc of touching grains with a cavity cut below the lattice row
    // y = 0: the grains of that row, away from the cavity's ends, are
    // wetted on exactly their lower half, so the net pressure pushes them
    // by Δp0·πr² along +y, away from the gas.
    let mut ring = HexRing::new(0.0, 14.0, DVec2::ZERO, 2, 0.0);
    ring.remove_sites(|s| s.y < -0.1 * SPACING && s.length() < 9.0 * SPACING);
    let centre = DVec2::new(0.3, -4.0) * SPACING;
    let (net, f) = forces(
        &ring.positions,
        &ring.radii,
        centre,
        ExposureForce::NetPressure,
    );
    assert!(!net.last_report().breached);
    for x in -5..=5 {
        let k = grain_at(&ring, DVec2::new(x as f64, 0.0));
        let scale = paper_magnitude(ring.radii[k]);
        assert_close(f[k], DVec2::Y * scale, scale, &format!("row grain {x}"));
    }
    // The row behind is sealed off: no force.
    let k = grain_at(&ring, DVec2::new(0.5, 0.5 * 3f64.sqrt()));
    assert_eq!(f[k], DVec2::ZERO);
}

#[test]
fn plug_in_a_channel_gets_the_pressure_behind_it_and_a_vented_channel_loads_its_walls_sideways() {
    // A one-grain-wide radial channel along +x through a sealed ring of
    // touching grains (inner radius 10.3, outer 14 spacings), with a plug
    // on site (12, 0): the plug's walls (sites (12 ± 1/2, ±√3/2)) cover
    // 60°–120° and 240°–300°; behind it (120°–240°) is cavity gas, ahead
    // a dead end, sealed: F = Δp0·(πr²/2)·(√3, 0).
    let s3 = 3f64.sqrt();
    let mut ring = HexRing::new(10.3, 14.0, DVec2::ZERO, 3, 0.0);
    ring.remove_sites(|s| {
        let q = s / SPACING;
        q.y.abs() < 0.1 && ((q.x - 11.0).abs() < 0.1 || (q.x - 13.0).abs() < 0.1)
    });
    let plug = grain_at(&ring, DVec2::new(12.0, 0.0));
    let scale = paper_magnitude(ring.radii[plug]);
    let (net, f) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::NetPressure,
    );
    assert!(!net.last_report().breached);
    assert_close(f[plug], DVec2::X * (0.5 * s3 * scale), scale, "plug");
    let (_, f) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::Paper,
    );
    assert_close(f[plug], DVec2::X * scale, scale, "plug, paper");

    // The channel open through the ring: the flood reaches the hull (the
    // ring vents) and a wall grain (12.5, ±√3/2) is wetted on the channel
    // side only, 180°–360° for the upper wall: pushed away from the
    // channel, across the radial direction; the paper's reading still
    // pushes it outwards.
    let mut ring = HexRing::new(10.3, 14.0, DVec2::ZERO, 3, 0.0);
    ring.remove_sites(|s| (s / SPACING).y.abs() < 0.1 && s.x > 0.0);
    let wall = grain_at(&ring, DVec2::new(12.5, 0.5 * s3));
    let scale = paper_magnitude(ring.radii[wall]);
    let (net, f) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::NetPressure,
    );
    assert!(net.last_report().breached);
    assert_eq!(net.breach_time(), Some(0.0));
    assert_close(f[wall], DVec2::Y * scale, scale, "wall");
    let (paper, f) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::Paper,
    );
    assert_eq!(paper.breach_time(), Some(0.0));
    let radial = ring.positions[wall].normalize();
    assert_close(f[wall], radial * scale, scale, "wall, paper");
}

#[test]
fn net_pressure_impulse_counts_the_radial_component_and_the_work_books_the_force() {
    // One grain wetted on its lower half below a row, with the cavity
    // centre off to the side: the load is along +y, so the radial impulse
    // books F·r̂ (not |F|); a step moved along the load books F·Δx.
    let mut ring = HexRing::new(0.0, 14.0, DVec2::ZERO, 4, 0.0);
    ring.remove_sites(|s| s.y < -0.1 * SPACING && s.length() < 9.0 * SPACING);
    let centre = DVec2::new(0.3, -4.0) * SPACING;
    let mut params = CuspLoadingParams::new(centre, OverpressureHistory::step(DP).unwrap());
    params.exposure.reference_diameter = Some(SPACING);
    params.exposure.force = ExposureForce::NetPressure;
    params.exposure_interval = u64::MAX;
    let n = ring.positions.len();
    let ids: Vec<u32> = (0..n as u32).collect();
    let mut loading = CuspLoading::new(params, &ring.positions, &ring.radii, &ids).unwrap();
    let k = grain_at(&ring, DVec2::new(0.0, 0.0));
    let mut f = vec![DVec2::ZERO; n];
    let radial = loading.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut f);
    let expected: f64 = (0..n)
        .map(|j| f[j].dot((ring.positions[j] - centre).normalize_or_zero()))
        .sum();
    assert!(expected > 0.0);
    assert!(
        (radial - expected).abs() <= 1e-12 * expected,
        "{radial} {expected}"
    );
    let mut x = ring.positions.clone();
    x[k] += DVec2::Y * 1e-3 * SPACING;
    let mut g = vec![DVec2::ZERO; n];
    loading.apply_forces(1e-9, &x, &ring.radii, &ids, &mut g);
    // Frozen integral between updates: the same force, work F·Δx.
    assert_eq!(g[k], f[k]);
    let w = f[k].dot(x[k] - ring.positions[k]);
    assert!(
        (loading.work() - w).abs() <= 1e-12 * w,
        "{} {w}",
        loading.work()
    );
}

#[test]
fn net_pressure_state_round_trips_and_is_checked_against_the_reading() {
    let ring = HexRing::new(10.3, 14.0, DVec2::ZERO, 5, 0.05);
    let (net, _) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::NetPressure,
    );
    let (mut paper, _) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::Paper,
    );
    let (mut again, _) = forces(
        &ring.positions,
        &ring.radii,
        ring.centre,
        ExposureForce::NetPressure,
    );
    again.restore(net.state().unwrap()).unwrap();
    for id in 0..ring.positions.len() as u32 {
        assert_eq!(again.wetted_integral(id), net.wetted_integral(id));
    }
    let err = paper.restore(net.state().unwrap()).unwrap_err();
    assert!(matches!(err, Error::Invalid(m) if m.contains("loading.exposure.force")));
}

#[test]
fn exposure_force_is_read_by_name_and_unknown_names_are_refused() {
    let p: ExposureParams = serde_json::from_str(r#"{"force": "net-pressure"}"#).unwrap();
    assert_eq!(p.force, ExposureForce::NetPressure);
    let p: ExposureParams = serde_json::from_str("{}").unwrap();
    assert_eq!(p.force, ExposureForce::Paper);
    let err = serde_json::from_str::<ExposureParams>(r#"{"force": "net"}"#)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("paper") && err.contains("net-pressure"),
        "{err}"
    );
}
