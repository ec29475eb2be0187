use super::*;
use gas::grid::RadialSpacing;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::f64::consts::{PI, TAU};

/// Neumaier-compensated sum, so that the tests measure the operator's
/// round-off and not their own.
fn sum(values: impl IntoIterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for v in values {
        let t = s + v;
        c += if s.abs() >= v.abs() {
            (s - t) + v
        } else {
            (v - t) + s
        };
        s = t;
    }
    s + c
}

const D_P: f64 = 200e-6;
const GAP: f64 = 250e-6;

/// The four kinds of grid the transfer serves, with a stretched polar one.
fn grids() -> Vec<(&'static str, Grid)> {
    vec![
        ("planar 1D", Grid::planar(-0.01, 0.02, 60).unwrap()),
        (
            "planar 2D",
            Grid::planar_2d(-0.01, 0.02, 40, 0.012, 24).unwrap(),
        ),
        (
            "radial",
            Grid::radial(0.004, 0.03, 50, RadialSpacing::Uniform).unwrap(),
        ),
        (
            "polar",
            Grid::polar(
                0.004,
                0.03,
                40,
                64,
                RadialSpacing::Geometric { ratio: 1.02 },
            )
            .unwrap(),
        ),
        (
            "polar n_theta=2",
            Grid::polar(0.0, 0.03, 30, 2, RadialSpacing::Uniform).unwrap(),
        ),
    ]
}

fn params_for(grid: &Grid) -> TransferParams {
    let mut p = TransferParams::for_grains(D_P, GAP);
    if grid.geometry() == Geometry::Planar && grid.n_theta() == 1 {
        p.depth = CellDepth::CrossSection { area: 1e-4 };
    }
    p.origin = DVec2::new(0.3, -0.2);
    p
}

/// Random grains over (and a little beyond) the grid's extent, in the
/// grains' coordinates (shifted by the origin).
fn random_positions(grid: &Grid, origin: DVec2, n: usize, seed: u64) -> Vec<DVec2> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let (lo, hi) = (grid.r_min(), grid.r_max());
    let pad = 0.05 * (hi - lo);
    (0..n)
        .map(|_| {
            let s = rng.gen_range(lo - pad..hi + pad);
            let p = match grid.geometry() {
                Geometry::Planar => DVec2::new(s, rng.gen_range(-0.03..0.03)),
                Geometry::Cylindrical => DVec2::from_angle(rng.gen_range(0.0..TAU)) * s.max(0.0),
            };
            origin + p
        })
        .collect()
}

fn inside_count(t: &Transfer) -> usize {
    (0..t.grains()).filter(|&g| t.is_inside(g)).count()
}

#[test]
fn deposited_totals_equal_grain_totals() {
    for (name, grid) in grids() {
        let p = params_for(&grid);
        let mut t = Transfer::new(&grid, p).unwrap();
        let pos = random_positions(&grid, p.origin, 20_000, 7);
        t.update(&pos);
        assert!(
            t.outside() > 0 && t.outside() < pos.len(),
            "{name}: {}",
            t.outside()
        );
        assert_eq!(t.outside() + inside_count(&t), pos.len());
        let mut rng = Pcg64::seed_from_u64(11);
        let solid: Vec<f64> = (0..pos.len())
            .map(|_| sphere_volume(rng.gen_range(0.5..1.0) * D_P))
            .collect();
        let signed: Vec<f64> = (0..pos.len()).map(|_| rng.gen_range(-1.0..1.0)).collect();
        for q in [&solid, &signed] {
            let mut out = vec![0.0; t.cells()];
            t.deposit(q, &mut out).unwrap();
            let deposited = sum((0..t.cells()).map(|c| out[c] * t.gas_volume(c)));
            let grains = sum((0..pos.len()).filter(|&g| t.is_inside(g)).map(|g| q[g]));
            let scale = sum(q.iter().map(|v| v.abs()));
            let rel = (deposited - grains).abs() / scale;
            // Round-off of ~20 floating-point operations per entry (the
            // compact deposit, two Cholesky solves): well below 1e-14.
            assert!(rel < 1e-14, "{name}: relative conservation error {rel:e}");
        }
    }
}

#[test]
fn constant_fields_interpolate_to_the_constant_and_columns_sum_to_one() {
    for (name, grid) in grids() {
        let p = params_for(&grid);
        let mut t = Transfer::new(&grid, p).unwrap();
        let pos = random_positions(&grid, p.origin, 5_000, 3);
        t.update(&pos);
        let d = t.compact_weights();
        let mut col_sums = vec![0.0; t.grains()];
        for (w, (_, g)) in d.iter() {
            col_sums[g] += *w;
        }
        let field = vec![101_325.0; t.cells()];
        let mut at = vec![f64::NAN; t.grains()];
        t.interpolate(&field, &mut at).unwrap();
        for g in 0..t.grains() {
            if t.is_inside(g) {
                assert!(
                    (col_sums[g] - 1.0).abs() < 1e-15,
                    "{name}: column {g} sums to {}",
                    col_sums[g]
                );
                // Σ_c W_cg = 1 to the round-off of the two solves.
                assert!(
                    (at[g] / 101_325.0 - 1.0).abs() < 1e-13,
                    "{name}: grain {g}: {}",
                    at[g]
                );
            } else {
                assert_eq!(col_sums[g], 0.0);
                assert_eq!(at[g], 0.0);
            }
        }
    }
}

#[test]
fn interpolation_is_the_transpose_of_deposition() {
    // Σ_g Q_g ⟨u⟩_g = Σ_c V_c q_c u_c: the power the grains receive is the
    // power the gas gives.
    for (name, grid) in grids() {
        let p = params_for(&grid);
        let mut t = Transfer::new(&grid, p).unwrap();
        let pos = random_positions(&grid, p.origin, 8_000, 5);
        t.update(&pos);
        let mut rng = Pcg64::seed_from_u64(13);
        let q: Vec<f64> = (0..t.grains()).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let u: Vec<f64> = (0..t.cells()).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let mut dep = vec![0.0; t.cells()];
        let mut at = vec![0.0; t.grains()];
        t.deposit(&q, &mut dep).unwrap();
        t.interpolate(&u, &mut at).unwrap();
        let grain_side = sum((0..t.grains()).map(|g| q[g] * at[g]));
        let cell_side = sum((0..t.cells()).map(|c| t.gas_volume(c) * dep[c] * u[c]));
        let scale = sum((0..t.grains()).map(|g| (q[g] * at[g]).abs()));
        let rel = (grain_side - cell_side).abs() / scale;
        // Random signs make the sums cancel; relative to Σ|Q u| the two
        // orders of evaluation differ by round-off only.
        assert!(rel < 1e-13, "{name}: {grain_side} vs {cell_side} ({rel:e})");
    }
}

#[test]
fn vectors_conserve_force_torque_and_power() {
    for (name, grid) in grids() {
        let p = params_for(&grid);
        let mut t = Transfer::new(&grid, p).unwrap();
        let pos = random_positions(&grid, p.origin, 8_000, 17);
        t.update(&pos);
        let n_c = t.cells();
        let mut rng = Pcg64::seed_from_u64(19);
        let f: Vec<DVec2> = (0..t.grains())
            .map(|g| {
                let v = DVec2::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                if t.is_inside(g) {
                    v
                } else {
                    DVec2::ZERO
                }
            })
            .collect();
        let (ur, ut): (Vec<f64>, Vec<f64>) = (0..n_c)
            .map(|_| (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
            .unzip();
        let (mut fr, mut ft) = (vec![0.0; n_c], vec![0.0; n_c]);
        t.deposit_vec(&f, &mut fr, &mut ft).unwrap();
        let mut u_g = vec![DVec2::ZERO; t.grains()];
        t.interpolate_vec(&ur, &ut, &mut u_g).unwrap();
        let power_g = sum((0..t.grains()).map(|g| f[g].dot(u_g[g])));
        let power_c = sum((0..n_c).map(|c| t.gas_volume(c) * (fr[c] * ur[c] + ft[c] * ut[c])));
        let scale = sum((0..t.grains()).map(|g| f[g].abs().dot(u_g[g].abs())));
        assert!(
            (power_g - power_c).abs() < 1e-13 * scale,
            "{name}: power {power_g} vs {power_c}"
        );
        let fscale = sum(f.iter().map(|v| v.length()));
        match grid.geometry() {
            Geometry::Planar => {
                let fx = sum((0..n_c).map(|c| t.gas_volume(c) * fr[c]));
                let fy = sum((0..n_c).map(|c| t.gas_volume(c) * ft[c]));
                assert!(
                    (fx - sum(f.iter().map(|v| v.x))).abs() < 1e-14 * fscale,
                    "{name}"
                );
                assert!(
                    (fy - sum(f.iter().map(|v| v.y))).abs() < 1e-14 * fscale,
                    "{name}"
                );
            }
            Geometry::Cylindrical => {
                let rc = grid.r_centres();
                let torque_c = sum((0..n_c).map(|c| t.gas_volume(c) * rc[c % grid.n_r()] * ft[c]));
                let torque_g = sum((0..t.grains()).map(|g| (pos[g] - p.origin).perp_dot(f[g])));
                let tscale =
                    sum((0..t.grains()).map(|g| (pos[g] - p.origin).length() * f[g].length()));
                assert!(
                    (torque_c - torque_g).abs() < 1e-14 * tscale,
                    "{name}: torque {torque_c} vs {torque_g}"
                );
                let radial_c = sum((0..n_c).map(|c| t.gas_volume(c) * fr[c]));
                let radial_g = sum((0..t.grains()).map(|g| t.grain_basis(g).to_local(f[g]).x));
                assert!(
                    (radial_c - radial_g).abs() < 1e-14 * fscale,
                    "{name}: radial force"
                );
            }
        }
    }
}

#[test]
fn a_rigid_rotation_and_a_uniform_radial_flow_interpolate_exactly() {
    // u_θ = Ω r is carried as the angular velocity u_θ / r_c, which the
    // filter keeps (a constant); u_r = U likewise.
    let grid = Grid::polar(0.004, 0.03, 40, 64, RadialSpacing::Uniform).unwrap();
    let p = params_for(&grid);
    let mut t = Transfer::new(&grid, p).unwrap();
    let pos = random_positions(&grid, p.origin, 4_000, 23);
    t.update(&pos);
    let (omega, u) = (250.0, 3.0);
    let rc = grid.r_centres();
    let ur = vec![u; t.cells()];
    let ut: Vec<f64> = (0..t.cells()).map(|c| omega * rc[c % grid.n_r()]).collect();
    let mut at = vec![DVec2::ZERO; t.grains()];
    t.interpolate_vec(&ur, &ut, &mut at).unwrap();
    for g in (0..t.grains()).filter(|&g| t.is_inside(g)) {
        let s = pos[g] - p.origin;
        let exact = u * s.normalize() + omega * s.perp();
        assert!(
            (at[g] - exact).length() < 1e-12 * exact.length(),
            "{g}: {} vs {exact}",
            at[g]
        );
    }
}

#[test]
fn linear_fields_are_kept_away_from_the_ends() {
    // On a uniform grid the discrete diffusion of a linear field is zero in
    // the interior; the no-flux ends perturb it within a few filter lengths
    // ℓ = √b = w/2 (two steps), so at 12 w from the ends the error is
    // ~e^(−24) of the field's range, and cloud-in-cell is exact for linear
    // fields.
    let grid = Grid::planar(0.0, 0.06, 200).unwrap();
    let mut p = params_for(&grid);
    p.width = 1e-3; // 3.3 cells
    let mut t = Transfer::new(&grid, p).unwrap();
    let mut rng = Pcg64::seed_from_u64(29);
    let pos: Vec<DVec2> = (0..1000)
        .map(|_| p.origin + DVec2::new(rng.gen_range(0.012..0.048), 0.0))
        .collect();
    t.update(&pos);
    let q: Vec<f64> = grid.r_centres().iter().map(|&x| 5.0 + 1e3 * x).collect();
    let mut at = vec![0.0; t.grains()];
    t.interpolate(&q, &mut at).unwrap();
    for g in 0..t.grains() {
        let exact = 5.0 + 1e3 * (pos[g].x - p.origin.x);
        assert!(
            (at[g] - exact).abs() < 1e-9 * 60.0,
            "{g}: {} vs {exact}",
            at[g]
        );
    }
}

/// Point grains of volume `v` on a fine polar lattice filling
/// `r ∈ [r1, r2]`, `θ ∈ [0, θ_max)`, at `per_area` points per m².
fn band(r1: f64, r2: f64, theta_max: f64, spacing: f64) -> Vec<DVec2> {
    let mut pos = Vec::new();
    let nr = ((r2 - r1) / spacing).round() as usize;
    for a in 0..nr {
        let r = r1 + (a as f64 + 0.5) * (r2 - r1) / nr as f64;
        let nt = (r * theta_max / spacing).round() as usize;
        for b in 0..nt {
            // Golden-ratio shift per ring so the rings do not line up.
            let th = (b as f64 + (a as f64 * 0.618_033_988_75).fract()) * theta_max / nt as f64;
            pos.push(DVec2::from_angle(th) * r);
        }
    }
    pos
}

/// Volume-weighted restriction of a field on the 2×-refined grid `fine` onto `coarse`.
fn restrict(fine: &Grid, coarse: &Grid, q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; coarse.cells()];
    for jc in 0..coarse.n_theta() {
        for ic in 0..coarse.n_r() {
            let mut s = 0.0;
            let mut v = 0.0;
            for j in [2 * jc, 2 * jc + 1] {
                for i in [2 * ic, 2 * ic + 1] {
                    s += q[fine.index(i, j)] * fine.volume(i);
                    v += fine.volume(i);
                }
            }
            out[coarse.index(ic, jc)] = s / v;
        }
    }
    out
}

/// Largest difference of the deposited solid fraction of `pos` on `coarse`
/// and on its 2× refinement `fine` (restricted), relative to the peak.
fn coarse_fine_difference(coarse: &Grid, fine: &Grid, pos: &[DVec2], width: f64) -> f64 {
    let vol = vec![1.0; pos.len()];
    let mut fields = Vec::new();
    for g in [coarse, fine] {
        let mut p = TransferParams::for_grains(D_P, GAP);
        p.width = width;
        let mut t = Transfer::new(g, p).unwrap();
        t.update(pos);
        let mut phi = vec![0.0; g.cells()];
        t.deposit(&vol, &mut phi).unwrap();
        fields.push(phi);
    }
    let fine_on_coarse = restrict(fine, coarse, &fields[1]);
    let peak = fields[0].iter().cloned().fold(0.0, f64::max);
    let max_diff = fields[0]
        .iter()
        .zip(&fine_on_coarse)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    max_diff / peak
}

#[test]
fn band_solid_fraction_is_grid_independent() {
    // A half ring band r ∈ [20, 30] mm, θ ∈ [0, π), of point grains at
    // 0.1 mm spacing, on two polar grids with cells of 3 d_p and 1.5 d_p
    // (d_p = 0.2 mm) in r and comparable r Δθ at the band, width 3 d_p.
    let (r1, r2) = (0.020, 0.030);
    let pos = band(r1, r2, PI, 0.1e-3);
    let h = 3.0 * D_P;
    let (r0, rf) = (0.010, 0.040);
    let nr = ((rf - r0) / h).round() as usize;
    let nt = 2 * ((TAU * 0.025 / h / 2.0).round() as usize);
    let coarse = Grid::polar(r0, rf, nr, nt, RadialSpacing::Uniform).unwrap();
    let fine = Grid::polar(r0, rf, 2 * nr, 2 * nt, RadialSpacing::Uniform).unwrap();
    let filtered = coarse_fine_difference(&coarse, &fine, &pos, 3.0 * D_P);
    // One-cell smoothing (width 0) on each grid: the edges are as wide as
    // the cells, so the two grids disagree.
    let one_cell = coarse_fine_difference(&coarse, &fine, &pos, 0.0);
    eprintln!(
        "polar band: max |φ_coarse − φ_fine| / peak = {filtered:.4} with w = 3 d_p, \
         {one_cell:.4} with one-cell smoothing"
    );
    // Measured 0.023 with the width, at the band's corners (the sector
    // edges) where the coarse grid resolves w by one cell; the planar test
    // below shows the same size of error against the continuum answer,
    // halving per refinement. Measured 0.17 with one-cell smoothing.
    assert!(filtered < 0.03, "{filtered}");
    assert!(one_cell > 0.1, "{one_cell}");
}

#[test]
fn grains_off_the_grid_are_counted_and_ignored() {
    let grid = Grid::polar(0.004, 0.03, 20, 16, RadialSpacing::Uniform).unwrap();
    let p = params_for(&grid);
    let mut t = Transfer::new(&grid, p).unwrap();
    let pos = vec![
        p.origin,                           // at the centre, inside r_0
        p.origin + DVec2::new(0.002, 0.0),  // inside r_0
        p.origin + DVec2::new(0.0, 0.031),  // beyond r_far
        DVec2::new(f64::NAN, 0.0),          // not finite
        DVec2::new(f64::INFINITY, 1.0),     // not finite
        p.origin + DVec2::new(0.004, 0.0),  // on r_0: inside
        p.origin + DVec2::new(0.0, -0.03),  // on r_far: inside
        p.origin + DVec2::new(-0.01, 0.01), // inside
    ];
    t.update(&pos);
    assert_eq!(t.outside(), 5);
    let inside: Vec<bool> = (0..pos.len()).map(|g| t.is_inside(g)).collect();
    assert_eq!(
        inside,
        [false, false, false, false, false, true, true, true]
    );
    assert!(!t.is_inside(pos.len()));
    let q = vec![1.0; pos.len()];
    let mut dep = vec![0.0; t.cells()];
    t.deposit(&q, &mut dep).unwrap();
    let total = sum((0..t.cells()).map(|c| dep[c] * t.gas_volume(c)));
    assert!((total - 3.0).abs() < 1e-14 * 3.0, "{total}");
    let mut at = vec![f64::NAN; pos.len()];
    t.interpolate(&vec![2.0; t.cells()], &mut at).unwrap();
    for g in 0..pos.len() {
        let want = if inside[g] { 2.0 } else { 0.0 };
        assert!((at[g] - want).abs() < 1e-13, "{g}: {}", at[g]);
    }
    // No grains at all.
    t.update(&[]);
    assert_eq!((t.grains(), t.outside()), (0, 0));
    t.deposit(&[], &mut dep).unwrap();
    assert!(dep.iter().all(|&v| v == 0.0));
}

#[test]
fn results_are_bitwise_the_same_for_any_thread_count() {
    let grid = Grid::polar(
        0.004,
        0.03,
        40,
        64,
        RadialSpacing::Geometric { ratio: 1.02 },
    )
    .unwrap();
    let p = params_for(&grid);
    let pos = random_positions(&grid, p.origin, 30_000, 31);
    let mut rng = Pcg64::seed_from_u64(37);
    let f: Vec<DVec2> = (0..pos.len())
        .map(|_| DVec2::new(rng.gen(), rng.gen()))
        .collect();
    let u: Vec<f64> = (0..grid.cells()).map(|_| rng.gen()).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut t = Transfer::new(&grid, p).unwrap();
            t.update(&pos);
            let (mut a, mut b) = (vec![0.0; t.cells()], vec![0.0; t.cells()]);
            t.deposit_vec(&f, &mut a, &mut b).unwrap();
            let mut at = vec![DVec2::ZERO; t.grains()];
            t.interpolate_vec(&u, &u, &mut at).unwrap();
            let bits: Vec<u64> = a
                .iter()
                .chain(&b)
                .chain(at.iter().flat_map(|v| [&v.x, &v.y]))
                .map(|v| v.to_bits())
                .collect();
            (bits, t.compact_weights().clone())
        })
    };
    let one = run(1);
    for threads in [2, 3, 5] {
        let other = run(threads);
        assert!(one.0 == other.0, "{threads} threads differ");
        assert_eq!(one.1, other.1);
    }
}

#[test]
fn gas_fraction_of_a_uniform_lattice_is_exact_and_floored() {
    // Point grains on a lattice of spacing h/4 aligned with the cell centres
    // of a planar 2D periodic grid: cloud-in-cell deposits a uniform density
    // exactly (also in the end cells, see `GridGeometry::locate`) and the
    // filter keeps a constant, so φ = N V_s / (A H) in every cell.
    let (nx, ny, h) = (24, 12, 1e-3);
    let grid = Grid::planar_2d(0.0, nx as f64 * h, nx, ny as f64 * h, ny).unwrap();
    let mut p = TransferParams::for_grains(D_P, GAP);
    p.origin = DVec2::new(-1.0, 2.0);
    let mut t = Transfer::new(&grid, p).unwrap();
    let mut pos = Vec::new();
    for a in 0..4 * nx {
        for b in 0..4 * ny {
            pos.push(p.origin + DVec2::new((a as f64 + 0.5) * h / 4.0, (b as f64 + 0.5) * h / 4.0));
        }
    }
    t.update(&pos);
    let radius = 0.4 * D_P;
    let v = vec![sphere_volume(radius); pos.len()];
    let phi = pos.len() as f64 * sphere_volume(radius) / (grid.total_volume() * GAP);
    let mut alpha = vec![0.0; t.cells()];
    let report = t.gas_fraction(&v, &mut alpha).unwrap();
    assert_eq!(report.floored_cells, 0);
    for a in &alpha {
        assert!((a - (1.0 - phi)).abs() < 1e-13, "{a} vs {}", 1.0 - phi);
    }
    assert!((report.min_unfloored - (1.0 - phi)).abs() < 1e-13);
    // Sixty times the volume: 1 − φ < 0 ⇒ every cell at the floor.
    let heavy: Vec<f64> = v.iter().map(|x| 60.0 * x).collect();
    let report = t.gas_fraction(&heavy, &mut alpha).unwrap();
    assert!(60.0 * phi > 1.0);
    assert_eq!(report.floored_cells, t.cells());
    assert!((report.min_unfloored - (1.0 - 60.0 * phi)).abs() < 1e-12);
    assert!(alpha.iter().all(|&a| a == DEFAULT_ALPHA_MIN));
}

#[test]
fn planar_1d_gas_volume_uses_the_cross_section() {
    let grid = Grid::planar(0.0, 0.01, 10).unwrap();
    let mut p = TransferParams::for_grains(D_P, GAP);
    p.depth = CellDepth::CrossSection { area: 2e-4 };
    let t = Transfer::new(&grid, p).unwrap();
    assert!((t.gas_volume(3) - 1e-3 * 2e-4).abs() < 1e-20);
    let polar = Grid::polar(0.01, 0.02, 10, 8, RadialSpacing::Uniform).unwrap();
    let t = Transfer::new(&polar, TransferParams::for_grains(D_P, GAP)).unwrap();
    let exact = 0.5 * (0.011f64.powi(2) - 0.01f64.powi(2)) * TAU / 8.0 * GAP;
    assert!((t.gas_volume(10) - exact).abs() < 1e-14 * exact);
}

#[test]
fn bad_parameters_are_refused_with_the_key_named() {
    let grid = Grid::polar(0.01, 0.02, 10, 8, RadialSpacing::Uniform).unwrap();
    let base = TransferParams::for_grains(D_P, GAP);
    let cases: Vec<(TransferParams, &str)> = vec![
        (
            TransferParams {
                width: -1.0,
                ..base
            },
            "width",
        ),
        (
            TransferParams {
                width: f64::NAN,
                ..base
            },
            "width",
        ),
        (
            TransferParams {
                filter_steps: 0,
                ..base
            },
            "filter_steps",
        ),
        (
            TransferParams {
                filter_steps: 9,
                ..base
            },
            "filter_steps",
        ),
        (
            TransferParams {
                depth: CellDepth::Gap { height: 0.0 },
                ..base
            },
            "gap height",
        ),
        (
            TransferParams {
                depth: CellDepth::CrossSection { area: 1e-4 },
                ..base
            },
            "planar 1D",
        ),
        (
            TransferParams {
                alpha_min: 0.0,
                ..base
            },
            "alpha_min",
        ),
        (
            TransferParams {
                alpha_min: 1.0,
                ..base
            },
            "alpha_min",
        ),
        (
            TransferParams {
                origin: DVec2::new(f64::NAN, 0.0),
                ..base
            },
            "origin",
        ),
    ];
    for (p, key) in cases {
        let e = Transfer::new(&grid, p).unwrap_err().to_string();
        assert!(e.contains(key), "{e}");
    }
    let mut t = Transfer::new(&grid, base).unwrap();
    t.update(&[DVec2::new(0.015, 0.0)]);
    let e = t
        .deposit(&[1.0, 2.0], &mut vec![0.0; t.cells()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("deposit input") && e.contains("expected 1"),
        "{e}"
    );
    let e = t.interpolate(&[1.0], &mut [0.0]).unwrap_err().to_string();
    assert!(e.contains("interpolate input"), "{e}");
}

#[test]
fn the_bucketed_radial_search_equals_a_binary_search() {
    for spacing in [
        RadialSpacing::Uniform,
        RadialSpacing::Geometric { ratio: 1.3 },
        RadialSpacing::Geometric { ratio: 0.6 },
    ] {
        let grid = Grid::radial(0.01, 0.05, 30, spacing).unwrap();
        let geom = map::GridGeometry::new(&grid, DVec2::ZERO);
        let c = grid.r_centres();
        let mut rng = Pcg64::seed_from_u64(43);
        let probes = (0..20_000)
            .map(|_| rng.gen_range(c[0]..c[29]))
            .chain(c[1..29].iter().copied())
            .chain(c[1..29].iter().map(|x| f64::from_bits(x.to_bits() - 1)))
            .chain(grid.r_faces()[1..29].iter().copied());
        for r in probes {
            if r <= c[0] || r >= c[29] {
                continue;
            }
            assert_eq!(
                geom.first_centre_above(r),
                c.partition_point(|&x| x <= r),
                "{r}"
            );
        }
    }
}

#[test]
fn local_basis_round_trips() {
    let b = LocalBasis::at_angle(0.7);
    let v = DVec2::new(-2.0, 5.0);
    let l = b.to_local(v);
    assert!((b.to_cartesian(l) - v).length() < 1e-15 * v.length());
    assert!((l.length() - v.length()).abs() < 1e-15 * v.length());
    // Radial point: r̂ along the position.
    let s = DVec2::from_angle(0.7) * 3.0;
    assert!((b.to_local(s) - DVec2::new(3.0, 0.0)).length() < 1e-15);
}

/// CPU time of the calling thread (ns), from `/proc/thread-self/schedstat`
/// (Linux); wall time is meaningless on a machine shared by many builds.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Cost of `update` (locating 10⁵ grains, both sparse forms) and of the
/// deposits and interpolations on a 10⁴-cell polar grid, in CPU time of one
/// thread. Timing only, run by hand:
/// `cargo test --release -p coupling --lib transfer::tests::timing -- --ignored --nocapture`.
#[test]
#[ignore]
fn timing() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let Some(_) = thread_cpu_ns() else {
            eprintln!("no /proc/thread-self/schedstat: no timing");
            return;
        };
        // The kernel updates the counter at scheduler ticks: average over
        // enough calls that a tick is well below the total.
        let cpu_ms = |f: &mut dyn FnMut()| {
            f();
            let a = thread_cpu_ns().unwrap();
            for _ in 0..40 {
                f();
            }
            (thread_cpu_ns().unwrap() - a) as f64 * 1e-6 / 40.0
        };
        let grid = Grid::polar(0.01, 0.06, 100, 100, RadialSpacing::Uniform).unwrap();
        for (steps, solver) in [
            (1, FilterSolver::Spectral),
            (2, FilterSolver::Spectral),
            (2, FilterSolver::Cholesky),
        ] {
            let mut p = TransferParams::for_grains(D_P, GAP);
            p.filter_steps = steps;
            p.solver = solver;
            let a = thread_cpu_ns().unwrap();
            let mut t = Transfer::new(&grid, p).unwrap();
            let prepare = (thread_cpu_ns().unwrap() - a) as f64 * 1e-6;
            let pos = random_positions(&grid, p.origin, 100_000, 41);
            // Two position sets in turn: the same positions twice keep the weights.
            let pos2 = random_positions(&grid, p.origin, 100_000, 42);
            let q = vec![1.0; pos.len()];
            let f = vec![DVec2::ONE; pos.len()];
            let u = vec![1.0; grid.cells()];
            let (mut a, mut b) = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
            let mut at = vec![DVec2::ZERO; pos.len()];
            let mut at1 = vec![0.0; pos.len()];
            let mut flip = false;
            let update = cpu_ms(&mut || {
                flip = !flip;
                t.update(if flip { &pos } else { &pos2 })
            });
            let dep = cpu_ms(&mut || t.deposit(&q, &mut a).unwrap());
            let dep_vec = cpu_ms(&mut || t.deposit_vec(&f, &mut a, &mut b).unwrap());
            let interp = cpu_ms(&mut || t.interpolate(&u, &mut at1).unwrap());
            let interp_vec = cpu_ms(&mut || t.interpolate_vec(&u, &u, &mut at).unwrap());
            let mut work = vec![1.0; grid.cells()];
            let filter = cpu_ms(&mut || t.filter.apply(&mut work, 1, false));
            let mut work2 = vec![1.0; 2 * grid.cells()];
            let filter2 = cpu_ms(&mut || t.filter.apply(&mut work2, 2, false));
            let mut work7 = vec![1.0; 7 * grid.cells()];
            let filter7 = cpu_ms(&mut || t.filter.apply(&mut work7, 7, false));
            let locate = cpu_ms(&mut || {
                let mut acc = 0.0;
                for &x in &pos {
                    let (f, w) = t.geom.locate(x);
                    acc += f.r + w.w_r;
                }
                std::hint::black_box(acc);
            });
            eprintln!(
                "{solver:?}, {steps} filter steps: filter alone 1 field {filter:.2}, 2 fields \
                 {filter2:.2}, 7 fields {filter7:.2}; locating alone {locate:.2}"
            );
            eprintln!(
                "{} cells, {} grains, CPU ms of one thread (mean of 40): prepare {prepare:.2}; \
                 update {update:.2}; deposit {dep:.2}; deposit_vec {dep_vec:.2}; interpolate \
                 {interp:.2}; interpolate_vec {interp_vec:.2}",
                grid.cells(),
                pos.len(),
            );
        }
    });
}

/// The spectral solve and the sparse Cholesky solve the same system: on
/// every kind of test grid (stretched radial spacing and n_θ = 2 included)
/// and for one, two and three fields at once (an odd count leaves one
/// complex solve half empty), the filtered fields agree to 1e-12 of the
/// field's scale. Both are direct solves of a strictly diagonally dominant
/// symmetric system (condition number below 1 + 4 max b/h², a few hundred
/// here), so each is accurate to about ε·κ·log n ≈ 1e-13; 1e-12 leaves a
/// factor of ten.
#[test]
fn spectral_and_cholesky_filters_agree() {
    let mut rng = Pcg64::seed_from_u64(7);
    for (name, grid) in grids() {
        let mut p = params_for(&grid);
        p.solver = FilterSolver::Cholesky;
        let chol = Transfer::new(&grid, p).unwrap();
        p.solver = FilterSolver::Spectral;
        let spec = Transfer::new(&grid, p).unwrap();
        let n = grid.cells();
        for k in 1..=3 {
            let fields: Vec<f64> = (0..k * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
            for extensive in [false, true] {
                let (mut a, mut b) = (fields.clone(), fields.clone());
                chol.filter.apply(&mut a, k, extensive);
                spec.filter.apply(&mut b, k, extensive);
                let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let worst = a
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                assert!(
                    worst <= 1e-12 * scale,
                    "{name}, {k} fields, extensive {extensive}: spectral and Cholesky differ by \
                     {worst:e} (scale {scale:e})"
                );
            }
        }
    }
}

/// Cumulative distribution of the continuum kernel of two backward-Euler
/// steps of total variance `w²` in 1D: the Green's function of
/// `(1 − ℓ² d²/dx²)²` with `ℓ = w/2`, `(1 + |x|/ℓ) e^(−|x|/ℓ) / (4ℓ)`.
fn two_step_cdf(x: f64, w: f64) -> f64 {
    let a = x.abs() / (0.5 * w);
    let tail = (2.0 + a) * (-a).exp() / 4.0;
    if x <= 0.0 {
        tail
    } else {
        1.0 - tail
    }
}

#[test]
fn planar_band_matches_the_continuum_filter_on_two_grids() {
    // A uniform band x ∈ [20, 40] mm of point grains at 5 µm spacing on a
    // planar 1D channel [0, 60] mm with cells of 3 d_p and 1.5 d_p: the
    // deposit equals the continuum kernel's smoothed top hat to the grid's
    // discretisation error, the same width on both grids.
    let (x1, x2): (f64, f64) = (0.020, 0.040);
    let spacing = 5e-6;
    let n = ((x2 - x1) / spacing).round() as usize;
    let pos: Vec<DVec2> = (0..n)
        .map(|k| DVec2::new(x1 + (k as f64 + 0.5) * spacing, 0.0))
        .collect();
    let w = DEFAULT_WIDTH_PER_DIAMETER * D_P;
    let mut errs = Vec::new();
    for cells_per_width in [1usize, 2] {
        let grid = Grid::planar(0.0, 0.06, 100 * cells_per_width).unwrap();
        let mut p = TransferParams::for_grains(D_P, GAP);
        p.depth = CellDepth::CrossSection { area: 1.0 };
        let mut t = Transfer::new(&grid, p).unwrap();
        t.update(&pos);
        let vol = vec![spacing; n]; // φ0 = 1 with a 1 m² cross-section
        let mut phi = vec![0.0; grid.cells()];
        t.deposit(&vol, &mut phi).unwrap();
        let err = (0..grid.cells())
            .map(|c| {
                let x = grid.r_centre(c);
                (phi[c] - (two_step_cdf(x - x1, w) - two_step_cdf(x - x2, w))).abs()
            })
            .fold(0.0, f64::max);
        errs.push(err);
    }
    // Measured 0.0088 (h = w) and 0.0039 (h = w/2): the filter's
    // discretisation error at the band edges, about halved per refinement.
    eprintln!("planar band: max |φ − φ_continuum| = {errs:?} of φ0 for h = w, w/2");
    assert!(errs[0] < 0.012 && errs[1] < 0.005, "{errs:?}");
}
