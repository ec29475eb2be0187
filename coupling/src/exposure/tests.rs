use super::*;
use crate::test_support::*;

/// The exposure of `ring` with `throat_fraction` and band margin `band`.
fn detect(ring: &HexRing, throat_fraction: f64, band: Option<f64>) -> (Vec<bool>, ExposureReport) {
    detect_exposure(
        &ring.positions,
        &ring.radii,
        ring.centre,
        &params(throat_fraction, band),
    )
    .unwrap()
}

fn params(throat_fraction: f64, band: Option<f64>) -> ExposureParams {
    ExposureParams {
        throat_fraction,
        reference_diameter: Some(SPACING),
        band_margin: band,
        ..ExposureParams::default()
    }
}

#[test]
fn intact_ring_exposes_exactly_the_inner_perimeter() {
    // Equal grains with 2 % clearance and a polydisperse ring like the
    // benchmark file (radii 0.40–0.50 of the spacing, gaps ≤ 0.2 d_p).
    for (seed, spread) in [(1, 0.0), (2, 0.1)] {
        let ring = HexRing::new(30.3, 40.0, DVec2::new(0.013, -0.021), seed, spread);
        let expected = ring.lattice_exposed(|site| ring.in_cavity(site));
        let n_expected = expected.iter().filter(|&&e| e).count();
        for band in [None, Some(8.0), Some(0.5)] {
            let (exposed, report) = detect(&ring, ExposureParams::default().throat_fraction, band);
            assert_eq!(exposed, expected, "spread {spread}, band {band:?}");
            assert_eq!(report.exposed_count, n_expected);
            assert!(!report.breached);
        }
        // The inner perimeter of a ring of 30.3 spacings: about
        // 2π·30.3 ≈ 190 grains, more because the lattice staircase.
        assert!((190..260).contains(&n_expected), "{n_expected}");
    }
}

#[test]
fn synthetic_cusp_exposes_its_lining_not_the_grains_behind() {
    let mut ring = HexRing::new(30.3, 40.0, DVec2::ZERO, 3, 0.0);
    // A V-shaped notch opening into the cavity at θ = 0.6 rad: 6 spacings
    // deep, 5 spacings wide at the inner surface.
    let notch = Notch::new(0.6, 30.3, 6.0, 2.5);
    ring.remove_sites(|s| notch.contains(s));
    let expected = ring.lattice_exposed(|site| ring.in_cavity(site) || notch.contains(site));
    for band in [None, Some(8.0), Some(1.0)] {
        let (exposed, report) = detect(&ring, ExposureParams::default().throat_fraction, band);
        assert_eq!(exposed, expected, "band {band:?}");
        // The cusp reaches deeper than the intact inner perimeter.
        assert!(report.deepest_exposed > (30.3 + 5.0) * SPACING);
    }
    // Behind the notch walls (1.5–3 spacings beyond the wall, in the
    // notch's depth range) the grains are shadowed; on the walls they
    // are loaded.
    let (mut lining, mut shadowed) = (0, 0);
    for (k, &s) in ring.sites.iter().enumerate() {
        let (along, across) = notch.along_across(s);
        let wall = notch.half_width_at(along);
        if !(31.5..35.0).contains(&along) {
            continue;
        }
        if across > wall + 1.5 && across < wall + 3.0 {
            assert!(!expected[k], "shadowed grain at {along}, {across}");
            shadowed += 1;
        }
        if across > wall && across < wall + 0.6 {
            assert!(expected[k], "lining grain at {along}, {across}");
            lining += 1;
        }
    }
    assert!(lining >= 4 && shadowed >= 4, "{lining} {shadowed}");
}

#[test]
fn crack_floods_only_when_wider_than_the_threshold() {
    // Open a crack along the lattice row direction θ = π/3, between two
    // rows, by pushing the grains on one side along the line's normal by
    // `opening·(1 − depth/10)·(1 − distance/6)` spacings (depth below the
    // inner surface, distance from the line, both in spacings): a cusp
    // whose mouth is widest at the inner surface. The throats across the
    // line (at 30° to the normal) open to ≈ 0.33 d_p at the mouth for
    // opening 0.6 (open to ~5 spacings deep), to ≈ 0.17 d_p for 0.2
    // (sealed); inside the pushed block neighbours shift by ≤ 0.16 d_p.
    let dir = DVec2::from_angle(std::f64::consts::FRAC_PI_3);
    let normal = dir.perp();
    for (opening, floods) in [(0.6, true), (0.2, false)] {
        let mut ring = HexRing::new(30.3, 40.0, DVec2::ZERO, 4, 0.0);
        for (x, &s) in ring.positions.iter_mut().zip(&ring.sites) {
            let off = s.dot(normal) / SPACING - 0.433;
            if off > 0.0 && s.dot(dir) > 0.0 {
                let depth = s.length() / SPACING - 30.3;
                let w = (1.0 - depth / 10.0).max(0.0) * (1.0 - off / 6.0).max(0.0);
                *x += normal * opening * w * SPACING;
            }
        }
        let (exposed, report) = detect(&ring, 0.25, Some(4.0));
        // Is a grain well inside the ring (beyond the inner perimeter's
        // staircase) loaded?
        let deep: Vec<DVec2> = exposed
            .iter()
            .zip(&ring.sites)
            .filter(|(&e, &s)| e && s.length() > 32.0 * SPACING)
            .map(|(_, &s)| s)
            .collect();
        assert_eq!(!deep.is_empty(), floods, "opening {opening}");
        // The loaded grains line the crack: the two rows next to it.
        for s in &deep {
            assert!(s.dot(normal).abs() < 1.0 * SPACING, "{s}");
            assert!(s.length() < 37.0 * SPACING, "{s}");
        }
        assert!(!report.breached);
    }
}

#[test]
fn exposed_set_shrinks_monotonically_with_threshold() {
    // Radii 0.35–0.45 spacings, centres moved by ≤ 0.03 spacings per
    // coordinate: every clearance is ≥ 0.1 − 2·√2·0.03 ≈ 0.015 d_p > 0.
    let mut ring = HexRing::new(20.3, 28.0, DVec2::ZERO, 5, 0.0);
    let mut k = 0.0_f64;
    for r in ring.radii.iter_mut() {
        k = (k + 0.618_033_988_749_895) % 1.0;
        *r = SPACING * (0.35 + 0.1 * k);
    }
    ring.jiggle(6, 0.03);
    let mut previous: Option<Vec<bool>> = None;
    let mut counts = Vec::new();
    for threshold in [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 3.0, 1e3] {
        let (exposed, _) = detect(&ring, threshold, None);
        if let Some(prev) = &previous {
            assert!(
                exposed.iter().zip(prev).all(|(&e, &p)| !e || p),
                "{threshold}"
            );
        }
        counts.push(exposed.iter().filter(|&&e| e).count());
        previous = Some(exposed);
    }
    // Threshold 0: every positive clearance is open, and the jiggled
    // lattice has no touching pairs, so the whole ring is reached.
    // Threshold far above the cavity size: only the seed pore.
    assert_eq!(counts[0], ring.positions.len());
    assert_eq!(*counts.last().unwrap(), 3);
    assert!(counts.windows(2).all(|w| w[0] >= w[1]), "{counts:?}");
}

#[test]
fn deterministic_and_independent_of_order_and_threads() {
    let mut ring = HexRing::new(30.3, 40.0, DVec2::new(-0.2, 0.1), 7, 0.1);
    let notch = Notch::new(2.0, 30.3, 5.0, 2.0);
    ring.remove_sites(|s| notch.contains(s));
    ring.jiggle(8, 0.03);
    let p = params(0.25, Some(8.0));
    let run = || detect_exposure(&ring.positions, &ring.radii, ring.centre, &p).unwrap();
    let (reference, report) = run();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (again, report_again) = pool.install(run);
        assert_eq!(again, reference);
        assert_eq!(report_again, report);
    }
    // Reversed input order: same grains exposed.
    let rev_x: Vec<_> = ring.positions.iter().rev().copied().collect();
    let rev_r: Vec<_> = ring.radii.iter().rev().copied().collect();
    let (rev, _) = detect_exposure(&rev_x, &rev_r, ring.centre, &p).unwrap();
    let unreversed: Vec<_> = rev.into_iter().rev().collect();
    assert_eq!(unreversed, reference);
}

#[test]
fn band_state_carries_over_and_stays_exact_as_the_surface_deforms() {
    // Reuse one detector while a notch deepens: the band from the last
    // (shallower) exposure must widen itself to stay exact.
    let mut detector = ExposureDetector::new(params(0.25, Some(2.0))).unwrap();
    let mut exposed = Vec::new();
    for depth in [0.0, 3.0, 9.0] {
        let mut ring = HexRing::new(30.3, 45.0, DVec2::ZERO, 9, 0.05);
        let notch = Notch::new(-1.0, 30.3, depth, 2.5);
        ring.remove_sites(|s| notch.contains(s));
        let report = detector
            .detect(&ring.positions, &ring.radii, ring.centre, &mut exposed)
            .unwrap();
        let (full, _) = detect(&ring, 0.25, None);
        assert_eq!(exposed, full, "depth {depth}");
        if depth == 9.0 {
            assert!(report.band_retries > 0, "{report:?}");
        }
    }
}

#[test]
fn band_result_equals_full_result_on_disordered_packings() {
    // Strongly disordered rings (centres moved by up to 0.25 d_p) with a
    // low threshold, so the flood wanders deep and irregularly, and tiny
    // band margins, so the band edge cuts through flooded regions.
    for seed in 0..12u64 {
        let mut ring = HexRing::new(12.3, 20.0, DVec2::ZERO, 100 + seed, 0.15);
        ring.jiggle(200 + seed, 0.25);
        for (threshold, margin) in [(0.05, 0.3), (0.1, 0.7), (0.2, 1.5)] {
            let (full, _) = detect(&ring, threshold, None);
            let mut detector = ExposureDetector::new(params(threshold, Some(margin))).unwrap();
            let mut banded = Vec::new();
            // Twice: cold (band from the innermost grain) and warm.
            for _ in 0..2 {
                detector
                    .detect(&ring.positions, &ring.radii, ring.centre, &mut banded)
                    .unwrap();
                assert_eq!(banded, full, "seed {seed}, threshold {threshold}");
            }
        }
    }
}

#[test]
fn circumdisk_containment() {
    // Right triangle: circumcentre (0.5, 0.5), radius √2/2, so the disk
    // reaches √2 ≈ 1.414 from the origin.
    let points = [
        Point { x: 0.0, y: 0.0 },
        Point { x: 1.0, y: 0.0 },
        Point { x: 0.0, y: 1.0 },
    ];
    let tri = delaunator::triangulate(&points);
    assert_eq!(tri.len(), 1);
    let reach = std::f64::consts::SQRT_2;
    assert!(circumdisk_inside(&points, &tri, 0, reach * 1.0001));
    assert!(!circumdisk_inside(&points, &tri, 0, reach * 0.9999));
}

#[test]
fn breach_is_reported() {
    // A notch through the whole width connects the cavity to the outside.
    let mut ring = HexRing::new(15.3, 20.0, DVec2::ZERO, 10, 0.0);
    let channel = |s: DVec2| s.y.abs() < 1.2 * SPACING && s.x > 0.0;
    ring.remove_sites(channel);
    let (_, report) = detect(&ring, 0.25, Some(2.0));
    assert!(report.breached);
    let intact = HexRing::new(15.3, 20.0, DVec2::ZERO, 10, 0.0);
    let (_, report) = detect_exposure(
        &intact.positions,
        &intact.radii,
        intact.centre,
        &params(0.25, None),
    )
    .unwrap();
    assert!(!report.breached);
}

#[test]
fn bad_input_is_refused_with_the_key_named() {
    let ring = HexRing::new(10.3, 13.0, DVec2::ZERO, 11, 0.0);
    let bad = |p: ExposureParams| match ExposureDetector::new(p) {
        Err(Error::Invalid(m)) => m,
        other => panic!("{other:?}"),
    };
    assert!(bad(params(-0.1, None)).contains("throat_fraction"));
    assert!(bad(params(f64::NAN, None)).contains("throat_fraction"));
    assert!(bad(params(0.2, Some(0.0))).contains("band_margin"));
    let mut p = params(0.2, None);
    p.reference_diameter = Some(-1.0);
    assert!(bad(p).contains("reference_diameter"));

    let p = params(0.25, None);
    let err = detect_exposure(&ring.positions, &ring.radii[1..], ring.centre, &p).unwrap_err();
    assert!(matches!(err, Error::Invalid(m) if m.contains("radii")));
    let mut radii = ring.radii.clone();
    radii[3] = 0.0;
    let err = detect_exposure(&ring.positions, &radii, ring.centre, &p).unwrap_err();
    assert!(matches!(err, Error::Invalid(m) if m.contains("grain 3 radius")));
    let far = DVec2::new(1.0, 1.0);
    let err = detect_exposure(&ring.positions, &ring.radii, far, &p).unwrap_err();
    assert!(matches!(err, Error::Invalid(m) if m.contains("convex hull")));
    // Degenerate packings are answered, not panicked on.
    let (e, _) = detect_exposure(&[], &[], DVec2::ZERO, &p).unwrap();
    assert!(e.is_empty());
    let two = [DVec2::new(1.0, 0.0), DVec2::new(-1.0, 0.0)];
    let (e, _) = detect_exposure(&two, &[0.1, 0.1], DVec2::ZERO, &p).unwrap();
    assert_eq!(e, vec![true, true]);
}
