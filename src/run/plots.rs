//! The run's PNG figures, named after the paper's: fronts (Fig. 5b),
//! radial profiles (Fig. 5a), contacts and force-chain deflection (Figs. 7–8),
//! ΔV̂_r(θ) (Fig. 6a), ΔR̂_in(θ) (Fig. 10), the
//! energy budget, and a particle snapshot shaded by speed (Fig. 3); in the
//! gas modes also the gas pressure on the grid with the grains over it
//! (Fig. 3 analogue), the azimuthal-mean p(r) and α(r) at the snapshot times
//! and the radial impulse of drag and pressure-gradient force against time.

use std::path::Path;

use super::record::{Analysis, Recorder};
use super::setup::Ring;
use crate::plot::{LinePlot, Series, SeriesStyle};
use crate::Result;

fn series(label: &str, x: &[f64], y: &[f64]) -> Series {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    Series::new(label, pts)
}

/// Up to `n` indices spread evenly over `0..len`.
fn spread(len: usize, n: usize) -> Vec<usize> {
    if len == 0 {
        return vec![];
    }
    let n = n.min(len);
    (0..n)
        .map(|k| {
            if n == 1 {
                len - 1
            } else {
                k * (len - 1) / (n - 1)
            }
        })
        .collect()
}

/// The gas state at the end of a gas-mode run, for its pressure picture.
#[derive(Debug, Clone, Copy)]
pub struct GasNow<'a> {
    pub grid: &'a gas::Grid,
    pub fields: &'a coupling::GasFields,
    /// Time of the state, s.
    pub time_s: f64,
}

/// Write every figure into `dir/plots/` (the gas figures when `gas` is given).
pub fn write_all(
    dir: &Path,
    rec: &Recorder,
    analysis: &Analysis,
    system: &dem::System,
    tau_scale: f64,
    ring: &Ring,
    gas: Option<GasNow<'_>>,
) -> Result<()> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| crate::Error::io(&plots, e))?;
    let d = ring.grain_diameter;
    let tau: Vec<f64> = rec.tau.iter().map(|t| t * tau_scale).collect();
    let hat = |name: &str| -> Vec<f64> { rec.column(name).iter().map(|r| r / d).collect() };

    // Fig. 5b: R_in, R_TJ, R_LJ (in d_p) vs τ.
    let mut fronts = LinePlot::new("Inner surface and jamming front (Fig. 5b)")
        .labels("τ = t/(w/D)", "R / d_p")
        .add(series("R_in", &tau, &hat("r_inner_mean")))
        .add(series("R_TJ", &tau, &hat("r_trailing_edge")))
        .add(series("R_LJ", &tau, &hat("r_leading_edge")));
    if let Some(k) = analysis.kink_tau {
        let r = hat("r_inner_mean");
        let (lo, hi) = r
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if lo.is_finite() {
            fronts = fronts.add(Series::new("kink", vec![(k, lo), (k, hi)]));
        }
    }
    fronts.write_png(&plots.join("fronts.png"))?;

    // Fig. 5a: φ/φ* and V/V_max vs R/d_p at up to three snapshot times.
    let mut phi_plot = LinePlot::new("Packing fraction φ/φ* (Fig. 5a)").labels("R / d_p", "φ/φ*");
    let mut vel_plot =
        LinePlot::new("Radial velocity V/V_max (Fig. 5a)").labels("R / d_p", "V/V_max");
    for k in spread(rec.profiles.len(), 3) {
        let p = &rec.profiles[k];
        let r: Vec<f64> = p.r.iter().map(|r| r / d).collect();
        let phi_star = p
            .slab_fraction
            .iter()
            .cloned()
            .fold(0.0, f64::max)
            .max(1e-300);
        let v_max = p
            .radial_velocity
            .iter()
            .cloned()
            .fold(0.0, f64::max)
            .max(1e-300);
        let phi: Vec<f64> = p.slab_fraction.iter().map(|x| x / phi_star).collect();
        let vel: Vec<f64> = p.radial_velocity.iter().map(|x| x / v_max).collect();
        let label = format!("τ = {:.1}", p.tau * tau_scale);
        phi_plot = phi_plot.add(series(&label, &r, &phi));
        vel_plot = vel_plot.add(series(&label, &r, &vel));
    }
    crate::plot::write_panels_png(
        &[phi_plot, vel_plot],
        2,
        (1400, 550),
        &plots.join("profiles.png"),
    )?;

    // Fig. 7–8: contacts per particle and strong-chain deflection vs R.
    let mut z_plot = LinePlot::new("Contacts per particle Z(R) (Fig. 7)").labels("R / d_p", "Z");
    let mut delta_plot =
        LinePlot::new("Strong force-chain deflection δ(R) (Fig. 8)").labels("R / d_p", "δ (deg)");
    for k in spread(rec.profiles.len(), 3) {
        let p = &rec.profiles[k];
        let r: Vec<f64> = p.r.iter().map(|r| r / d).collect();
        let deg: Vec<f64> = p.strong_deflection.iter().map(|a| a.to_degrees()).collect();
        let label = format!("τ = {:.1}", p.tau * tau_scale);
        z_plot = z_plot.add(series(&label, &r, &p.contacts_per_particle));
        delta_plot = delta_plot.add(series(&label, &r, &deg));
    }
    crate::plot::write_panels_png(
        &[z_plot, delta_plot],
        2,
        (1400, 550),
        &plots.join("contacts.png"),
    )?;

    // Fig. 6a: ΔV̂_r(θ) in the jammed band at a few times.
    let theta_deg: Vec<f64> = analysis.theta.iter().map(|t| t.to_degrees()).collect();
    let with_dv: Vec<usize> = (0..rec.dv_r.len())
        .filter(|&k| rec.dv_r[k].is_some())
        .collect();
    let mut dv_plot = LinePlot::new("Radial velocity fluctuation in the jammed band (Fig. 6a)")
        .labels("θ (deg)", "ΔV̂_r");
    for k in spread(with_dv.len(), 4) {
        let s = with_dv[k];
        let y = rec.dv_r[s].as_ref().expect("filtered");
        dv_plot = dv_plot.add(series(&format!("τ = {:.1}", tau[s]), &theta_deg, y));
    }
    dv_plot.write_png(&plots.join("delta_v_r.png"))?;

    // Fig. 10: ΔR̂_in(θ) at the end.
    LinePlot::new(format!(
        "Inner surface ΔR̂_in(θ), N_jet = {} (Fig. 10)",
        analysis.n_jet
    ))
    .labels("θ (deg)", "ΔR̂_in")
    .add(series("end of run", &theta_deg, &analysis.delta_r_in))
    .write_png(&plots.join("delta_r_in.png"))?;

    // Energy budget.
    let cols = [
        ("kinetic", "kinetic_energy"),
        ("rotational", "rotational_energy"),
        ("elastic", "elastic_energy"),
        ("normal damping", "dissipated_normal_damping"),
        ("tangential damping", "dissipated_tangential_damping"),
        ("friction", "dissipated_friction"),
        ("loading work", "external_work"),
    ];
    let mut e_plot = LinePlot::new("Energy budget").labels("τ", "energy (J)");
    for (label, col) in cols {
        e_plot = e_plot.add(series(label, &tau, &rec.column(col)).with_style(SeriesStyle::Line));
    }
    e_plot.write_png(&plots.join("energy.png"))?;

    // Fig. 3: the final state shaded by speed.
    let p = system.particles();
    let pos: Vec<[f64; 2]> = p.position.iter().map(|x| x.to_array()).collect();
    let speed: Vec<f64> = p.velocity.iter().map(|v| v.length()).collect();
    let extent = p
        .position
        .iter()
        .zip(&p.radius)
        .map(|(x, r)| (*x - ring.centre).abs().max_element() + r)
        .fold(ring.outer_radius, f64::max);
    let frame = crate::plot::snapshot::Frame {
        title: format!(
            "Grains at τ = {:.1}, shaded by speed (Fig. 3)",
            tau.last().copied().unwrap_or(0.0)
        ),
        centre: ring.centre.to_array(),
        half: 1.05 * extent,
        pixels: 1000,
    };
    crate::plot::snapshot::write_snapshot_png(
        &plots.join("snapshot.png"),
        &frame,
        &pos,
        &p.radius,
        &speed,
    )?;
    match gas {
        Some(g) => write_gas(&plots, rec, ring, &pos, &p.radius, g),
        None => Ok(()),
    }
}

/// Microseconds per second: the gas figures give times in µs.
const US: f64 = 1e6;

/// The gas figures: pressure map, p(r) and α(r) profiles, radial impulses.
fn write_gas(
    plots: &Path,
    rec: &Recorder,
    ring: &Ring,
    position: &[[f64; 2]],
    radius: &[f64],
    g: GasNow<'_>,
) -> Result<()> {
    let d = ring.grain_diameter;
    // The pressure on the whole grid (out to the far-field boundary), kPa.
    let p_kpa: Vec<f64> = g.fields.pressure.iter().map(|p| p / 1e3).collect();
    let frame = crate::plot::snapshot::Frame {
        title: format!(
            "Gas pressure at t = {:.1} µs, grains as dots (Fig. 3)",
            g.time_s * US
        ),
        centre: ring.centre.to_array(),
        half: 1.02 * g.grid.r_max(),
        pixels: 1000,
    };
    crate::plot::snapshot::write_gas_field_png(
        &plots.join("gas_pressure.png"),
        &frame,
        &crate::plot::snapshot::GridField {
            grid: g.grid,
            origin: ring.centre.to_array(),
            values: &p_kpa,
            caption: "p (kPa)",
        },
        position,
        radius,
    )?;

    // Azimuthal-mean p(r) and α(r) at up to six snapshot times.
    let mut p_plot = LinePlot::new("Gas pressure, azimuthal mean").labels("r / d_p", "p (kPa)");
    let mut a_plot = LinePlot::new("Gas volume fraction, azimuthal mean").labels("r / d_p", "α");
    for k in spread(rec.gas_profiles.len(), 6) {
        let gp = &rec.gas_profiles[k];
        let r: Vec<f64> = gp.r.iter().map(|r| r / d).collect();
        let p: Vec<f64> = gp.pressure.iter().map(|p| p / 1e3).collect();
        let label = format!("t = {:.1} µs", gp.time_s * US);
        p_plot = p_plot.add(series(&label, &r, &p).with_style(SeriesStyle::Line));
        a_plot = a_plot.add(series(&label, &r, &gp.alpha).with_style(SeriesStyle::Line));
    }
    crate::plot::write_panels_png(
        &[p_plot, a_plot],
        2,
        (1400, 550),
        &plots.join("gas_profiles.png"),
    )?;

    // Radial impulse delivered to the ring by each gas force.
    let t_us: Vec<f64> = rec.time_s.iter().map(|t| t * US).collect();
    let mut j_plot =
        LinePlot::new("Radial impulse of the gas on the ring").labels("t (µs)", "J_r (N s)");
    for (label, col) in [
        ("drag", "impulse_drag_radial"),
        ("pressure gradient", "impulse_pressure_gradient_radial"),
    ] {
        if rec.has_column(col) {
            j_plot =
                j_plot.add(series(label, &t_us, &rec.column(col)).with_style(SeriesStyle::Line));
        }
    }
    j_plot.write_png(&plots.join("gas_impulse.png"))
}
