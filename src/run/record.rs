//! Diagnostics sampled during a run and the end-of-run analysis
//! (docs/diagnostics.md): time series, R_in(θ) and ΔV̂_r(θ) histories, kink, jets,
//! growth rates, χ correlations.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::setup::Ring;
use crate::diagnostics as diag;
use crate::{Error, Result};

/// The run loop's own time-series columns (name, unit), in row order; the
/// loading mode's columns (`coupling::LoadingMode::series_columns`) follow.
pub const COLUMNS: &[(&str, &str)] = &[
    ("tau", "1"),
    ("kinetic_energy", "J"),
    ("rotational_energy", "J"),
    ("elastic_energy", "J"),
    ("dissipated_normal_damping", "J"),
    ("dissipated_tangential_damping", "J"),
    ("dissipated_friction", "J"),
    ("external_work", "J"),
    ("energy_budget_error", "1"),
    ("r_inner_mean", "m"),
    ("r_trailing_edge", "m"),
    ("r_leading_edge", "m"),
    ("phi_star_slab", "1"),
    ("v_max", "m/s"),
    ("contacts_per_particle", "1"),
];

/// One sample's scalar values, in column order after `tau`.
#[derive(Debug, Clone, Default)]
pub struct Sample {
    pub time_s: f64,
    pub values: Vec<f64>,
}

/// Radial profiles kept at snapshot times (Fig. 5a, 7, 8), SI units.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProfileAt {
    /// Provisional τ of the sample.
    pub tau: f64,
    /// Bin mid radii (m).
    pub r: Vec<f64>,
    /// Slab volume fraction φ(R).
    pub slab_fraction: Vec<f64>,
    /// Mass-weighted radial velocity V(R) (m/s).
    pub radial_velocity: Vec<f64>,
    /// Contact points per unit area (m⁻²).
    pub contacts_per_area: Vec<f64>,
    /// Mean contacts per particle Z(R).
    pub contacts_per_particle: Vec<f64>,
    /// Mean deflection of strong force chains from the radial direction (rad), NaN where none.
    pub strong_deflection: Vec<f64>,
}

/// Azimuthal means of the gas fields at a snapshot time (gas modes), SI units.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GasProfileAt {
    /// Time of the snapshot, s.
    pub time_s: f64,
    /// Cell-centre radii, m.
    pub r: Vec<f64>,
    /// Azimuthal-mean pressure ⟨p⟩_θ(r), Pa.
    pub pressure: Vec<f64>,
    /// Azimuthal-mean gas volume fraction ⟨α⟩_θ(r).
    pub alpha: Vec<f64>,
}

impl GasProfileAt {
    /// The means over θ of each radial column of `fields` (the cells of a
    /// column have equal volumes, so the plain mean is the volume-weighted one).
    pub fn of(time_s: f64, fields: &coupling::GasFields) -> Result<Self> {
        let (n_r, n_theta) = (fields.r.len(), fields.theta.len());
        let mean = |name: &str, v: &[f64]| -> Result<Vec<f64>> {
            if n_r == 0 || n_theta == 0 || v.len() != n_r * n_theta {
                return Err(Error::Run(format!(
                    "gas profile at t = {time_s} s: {name} has {} values for {n_theta}×{n_r} cells",
                    v.len()
                )));
            }
            let mut m = vec![0.0; n_r];
            for row in v.chunks_exact(n_r) {
                for (mi, x) in m.iter_mut().zip(row) {
                    *mi += x;
                }
            }
            Ok(m.into_iter().map(|x| x / n_theta as f64).collect())
        };
        Ok(GasProfileAt {
            time_s,
            r: fields.r.clone(),
            pressure: mean("pressure", &fields.pressure)?,
            alpha: mean("alpha", &fields.alpha)?,
        })
    }
}

/// Everything sampled so far.
pub struct Recorder {
    ring: Ring,
    bins: diag::RadialBins,
    thresholds: diag::FrontThresholds,
    sectors: usize,
    /// Provisional time scale t* = w/D used for τ during the run (s).
    t_star: f64,
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// Scaled times τ of the samples (with the run's provisional D).
    pub tau: Vec<f64>,
    /// Column names and units: [`COLUMNS`], then the loading mode's.
    pub columns: Vec<(&'static str, &'static str)>,
    /// Rows of scalar values (`columns` order, `tau` included).
    pub rows: Vec<Vec<f64>>,
    /// R_in(θ) per sample (m).
    pub r_in: Vec<Vec<f64>>,
    /// ΔV̂_r(θ) in the jammed band per sample (None before a front exists).
    pub dv_r: Vec<Option<Vec<f64>>>,
    /// Radial profiles at snapshot times.
    pub profiles: Vec<ProfileAt>,
    /// Azimuthal-mean gas profiles at snapshot times (gas modes).
    pub gas_profiles: Vec<GasProfileAt>,
    /// Sector centres (rad).
    pub theta: Vec<f64>,
}

/// What a run checkpoint keeps of a [`Recorder`]: everything sampled so far
/// (the rest, the ring, bins, thresholds, columns and sectors, comes from
/// the case).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RecorderState {
    /// Sample times (s) and provisional τ.
    time_s: Vec<f64>,
    tau: Vec<f64>,
    rows: Vec<Vec<f64>>,
    /// R_in(θ) (m) and ΔV̂_r(θ) per sample.
    r_in: Vec<Vec<f64>>,
    dv_r: Vec<Option<Vec<f64>>>,
    profiles: Vec<ProfileAt>,
    gas_profiles: Vec<GasProfileAt>,
}

impl Recorder {
    /// The samples so far, for a run checkpoint.
    pub fn state(&self) -> RecorderState {
        RecorderState {
            time_s: self.time_s.clone(),
            tau: self.tau.clone(),
            rows: self.rows.clone(),
            r_in: self.r_in.clone(),
            dv_r: self.dv_r.clone(),
            profiles: self.profiles.clone(),
            gas_profiles: self.gas_profiles.clone(),
        }
    }

    /// Continue from the samples of a checkpoint (of a recorder built for the
    /// same case: refused when the rows have another number of columns).
    pub fn restore(&mut self, state: RecorderState) -> Result<()> {
        if let Some(row) = state.rows.iter().find(|r| r.len() != self.columns.len()) {
            return Err(Error::Invalid(format!(
                "checkpoint: a sample row has {} values, this run records {} columns",
                row.len(),
                self.columns.len()
            )));
        }
        self.time_s = state.time_s;
        self.tau = state.tau;
        self.rows = state.rows;
        self.r_in = state.r_in;
        self.dv_r = state.dv_r;
        self.profiles = state.profiles;
        self.gas_profiles = state.gas_profiles;
        Ok(())
    }
}

/// The state a sample reads (storage order; diagnostics are order-free).
pub struct State<'a> {
    pub time_s: f64,
    pub tau: f64,
    pub position: &'a [DVec2],
    pub velocity: &'a [DVec2],
    pub radius: &'a [f64],
    pub energy: dem::EnergyAccount,
    pub contacts_per_particle: f64,
    /// The loading mode's column values (`coupling::LoadingMode::series_values`).
    pub mode_values: &'a [f64],
    /// Particle contacts (slot i, slot j, normal force N), given at snapshot times.
    pub contacts: Option<&'a [diag::contacts::Contact]>,
}

impl Recorder {
    /// A recorder with [`COLUMNS`] followed by `mode_columns`.
    pub fn new(
        ring: Ring,
        t_star: f64,
        radial_bin_dp: f64,
        sectors: usize,
        mode_columns: &[(&'static str, &'static str)],
    ) -> Result<Self> {
        let d = ring.grain_diameter;
        let width = radial_bin_dp * d;
        // From a little inside the initial inner surface to well beyond the
        // outer one: the ring expands outwards under the load.
        let r_min = (ring.inner_radius - 2.0 * d).max(0.0);
        let r_max = ring.outer_radius + ring.width();
        let n_bins = ((r_max - r_min) / width).ceil().max(1.0) as usize;
        Ok(Recorder {
            ring,
            bins: diag::RadialBins {
                r_min,
                width,
                n_bins,
            },
            thresholds: diag::FrontThresholds::default(),
            sectors,
            t_star,
            columns: COLUMNS.iter().chain(mode_columns).copied().collect(),
            time_s: Vec::new(),
            tau: Vec::new(),
            rows: Vec::new(),
            r_in: Vec::new(),
            dv_r: Vec::new(),
            profiles: Vec::new(),
            gas_profiles: Vec::new(),
            theta: diag::geometry::sector_centres(sectors),
        })
    }

    /// Take one sample; `keep_profile` stores the radial profile for plots.
    pub fn sample(&mut self, s: &State<'_>, keep_profile: bool) -> Result<()> {
        let c = self.ring.centre;
        let profile = diag::radial_profile(c, s.position, s.radius, s.velocity, &self.bins)?;
        let front = diag::jamming_front(&profile, &self.thresholds)?;
        // After t = 0 a sector may empty because the ring has vented there:
        // that is a result (the cavity reaches through), not an error.
        let inner = if self.rows.is_empty() {
            diag::inner_surface(c, s.position, s.radius, self.sectors)?
        } else {
            diag::inner_surface_vented(c, s.position, s.radius, self.sectors)?.0
        };
        let dv = match &front {
            Some(f) if f.trailing_edge > inner.mean => {
                // A band thinner than a grain can leave sectors empty early
                // on: then ΔV̂_r is undefined for this sample, not an error.
                let band = diag::RadialBand::jammed(inner.mean, f.trailing_edge)?;
                diag::azimuthal_velocity(c, s.position, s.radius, s.velocity, &band, self.sectors)
                    .and_then(|az| az.radial_fluctuation())
                    .ok()
            }
            _ => None,
        };
        let e = s.energy;
        let nan = f64::NAN;
        let mut row = vec![
            s.tau,
            e.kinetic,
            e.rotational,
            e.elastic(),
            e.dissipated_normal_damping,
            e.dissipated_tangential_damping,
            e.dissipated_friction,
            e.external_work,
            e.budget_error(),
            inner.mean,
            front.as_ref().map_or(nan, |f| f.trailing_edge),
            front.as_ref().map_or(nan, |f| f.leading_edge),
            front.as_ref().map_or(nan, |f| f.phi_star),
            front.as_ref().map_or(nan, |f| f.v_max),
            s.contacts_per_particle,
        ];
        row.extend_from_slice(s.mode_values);
        if row.len() != self.columns.len() {
            return Err(Error::Run(format!(
                "diagnostics sample: {} values for {} columns",
                row.len(),
                self.columns.len()
            )));
        }
        if keep_profile {
            let contacts = match s.contacts {
                Some(list) => Some(diag::contact_radial_profile(
                    c, s.position, s.radius, list, &self.bins,
                )?),
                None => None,
            };
            let nan = vec![f64::NAN; profile.r.len()];
            self.profiles.push(ProfileAt {
                tau: s.tau,
                r: profile.r.clone(),
                slab_fraction: profile.slab_fraction.clone(),
                radial_velocity: profile.radial_velocity.clone(),
                contacts_per_area: contacts
                    .as_ref()
                    .map_or(nan.clone(), |p| p.contacts_per_area.clone()),
                contacts_per_particle: contacts
                    .as_ref()
                    .map_or(nan.clone(), |p| p.contacts_per_particle.clone()),
                strong_deflection: contacts.map_or(nan, |p| p.strong_deflection),
            });
        }
        self.time_s.push(s.time_s);
        self.tau.push(s.tau);
        self.rows.push(row);
        self.r_in.push(inner.r_in);
        self.dv_r.push(dv);
        Ok(())
    }

    /// Whether the samples have a column `name`.
    pub fn has_column(&self, name: &str) -> bool {
        self.columns.iter().any(|(n, _)| *n == name)
    }

    /// Column `name` over all samples.
    pub fn column(&self, name: &str) -> Vec<f64> {
        let k = self
            .columns
            .iter()
            .position(|(n, _)| *n == name)
            .expect("known column");
        self.rows.iter().map(|r| r[k]).collect()
    }
}

/// End-of-run analysis (docs/diagnostics.md), all in SI units or as stated.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// Sound speed D used for τ (m/s) and how it was set.
    pub sound_speed: f64,
    pub sound_speed_source: String,
    /// Kink (unjamming onset) of R_in, R_TJ, R_LJ vs τ (paper τ̂ ≈ 30), in the
    /// window before the front reaches the outer surface; None unless the
    /// F-test finds it significant (`kink`, `summary.kink_verdict` say why).
    pub kink_tau: Option<f64>,
    /// The kink's window, test and verdict, times in τ.
    pub kink: diag::WindowedKink,
    /// φ* of the jammed band: the mean of its saturated plateau (paper φ* ≈ 0.55).
    pub jammed_band_phi_slab: Option<f64>,
    /// The plateau φ* is the mean of, times in τ.
    pub jammed_band_phi_plateau: Option<diag::Plateau>,
    /// The headline numbers of the kink and φ* analyses for `summary.json`
    /// (in analysis.json already as `kink` and `jammed_band_phi_plateau`).
    #[serde(skip)]
    pub summary: AnalysisSummary,
    /// N_jet: peaks of ΔR̂_in(θ) at the end of the run.
    pub n_jet: usize,
    /// Dominant azimuthal Fourier mode of ΔR̂_in(θ).
    pub dominant_mode: usize,
    /// ŵ_jet: mean jet spacing in grain diameters.
    pub w_jet: Option<f64>,
    /// Mean and max jet growth rates after the kink (m/s).
    pub jet_growth_rate_mean: Option<f64>,
    pub jet_growth_rate_max: Option<f64>,
    /// ΔR̂_in(θ) at the end of the run, with the sector azimuths (rad).
    pub theta: Vec<f64>,
    pub delta_r_in: Vec<f64>,
    /// χ_Vr,0(τ, τ+Δτ) with Δτ ≈ 3.5 and χ_Vr,0(τ, τ_end), per sample (NaN where undefined).
    pub chi_lag_tau: f64,
    pub chi_lag: Vec<f64>,
    pub chi_last: Vec<f64>,
    /// Radial profiles (φ, V, contact density, force-chain deflection) at the snapshot times.
    pub profiles: Vec<ProfileAt>,
}

/// The analysis' keys in `summary.json` beyond `kink_tau` and
/// `jammed_band_phi_slab` (docs/diagnostics.md "Kink", "Jammed-band packing fraction φ*").
#[derive(Debug, Clone, Default, Serialize)]
pub struct AnalysisSummary {
    /// Sample standard deviation of the slab fraction on the φ* plateau.
    pub jammed_band_phi_slab_spread: Option<f64>,
    /// τ of the plateau's first and last sample, and its sample count.
    pub jammed_band_phi_plateau_start_tau: Option<f64>,
    pub jammed_band_phi_plateau_end_tau: Option<f64>,
    pub jammed_band_phi_plateau_samples: usize,
    /// τ at which the leading edge R_LJ reached R_out − d_p (None: not during the run).
    pub front_arrival_tau: Option<f64>,
    /// τ of the last sample of the kink's window and the samples in it.
    pub kink_window_end_tau: Option<f64>,
    pub kink_window_samples: usize,
    /// F statistic of the hinge against straight lines and its p-value (None: not tested).
    pub kink_f_statistic: Option<f64>,
    pub kink_p_value: Option<f64>,
    /// Level the p-value is compared with.
    pub kink_significance_level: f64,
    /// Why there is or is not a kink, in words.
    pub kink_verdict: String,
}

fn finite_or_none(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Recorder {
    /// Analyse the histories. `tau_scale` maps the provisional τ to the final
    /// one (1 unless D is measured).
    pub fn analyse(&self, sound_speed: f64, source: String, tau_scale: f64) -> Result<Analysis> {
        if self.rows.is_empty() {
            return Err(Error::Run("no diagnostics sample was taken".into()));
        }
        let d = self.ring.grain_diameter;
        let tau: Vec<f64> = self.tau.iter().map(|t| t * tau_scale).collect();

        // Kink: common break of R_in, R_TJ, R_LJ over samples where all exist.
        let (r_in, r_tj, r_lj) = (
            self.column("r_inner_mean"),
            self.column("r_trailing_edge"),
            self.column("r_leading_edge"),
        );
        // Only before the compaction front reaches the outer surface: there
        // R_LJ stops, a break of the ring's finite width, not the unjamming.
        let front_arrival = diag::front_arrival(&tau, &r_lj, self.ring.outer_radius - d);
        let ok: Vec<usize> = (0..tau.len())
            .filter(|&k| r_in[k].is_finite() && r_tj[k].is_finite() && r_lj[k].is_finite())
            .collect();
        let pick = |v: &[f64]| ok.iter().map(|&k| v[k] / d).collect::<Vec<f64>>();
        let t: Vec<f64> = ok.iter().map(|&k| tau[k]).collect();
        let (a, b, c) = (pick(&r_in), pick(&r_tj), pick(&r_lj));
        let kink = diag::windowed_kink(
            &t,
            &[&a, &b, &c],
            front_arrival,
            diag::KINK_SIGNIFICANCE_LEVEL,
        )?;
        let kink_tau = kink.kink;

        // φ*: the plateau of the band's slab fraction over the jammed stage,
        // the samples whose band [R̄_in, R_TJ] holds a whole radial bin, so
        // that the profile's densest bin (`phi_star_slab`) can lie in it.
        let phi = self.column("phi_star_slab");
        let jammed: Vec<bool> = (0..tau.len())
            .map(|k| r_tj[k].is_finite() && r_tj[k] - r_in[k] >= self.bins.width)
            .collect();
        let plateau = diag::saturated_plateau(
            &tau,
            &phi,
            &jammed,
            diag::plateau::PHI_PLATEAU_TOLERANCE,
            diag::plateau::PHI_PLATEAU_SMOOTHING,
        )?;
        let jammed_band_phi_slab = plateau.as_ref().map(|p| p.mean);
        let summary = AnalysisSummary {
            jammed_band_phi_slab_spread: plateau.as_ref().map(|p| p.spread),
            jammed_band_phi_plateau_start_tau: plateau.as_ref().map(|p| p.start_time),
            jammed_band_phi_plateau_end_tau: plateau.as_ref().map(|p| p.end_time),
            jammed_band_phi_plateau_samples: plateau.as_ref().map_or(0, |p| p.samples),
            front_arrival_tau: front_arrival,
            kink_window_end_tau: kink.window_end,
            kink_window_samples: kink.window_samples,
            kink_f_statistic: kink.test.as_ref().map(|t| t.f_statistic),
            kink_p_value: kink.test.as_ref().map(|t| t.p_value),
            kink_significance_level: diag::KINK_SIGNIFICANCE_LEVEL,
            kink_verdict: kink.verdict.clone(),
        };

        // Jets at the end of the run.
        let last = self.r_in.last().expect("non-empty");
        let mean = last.iter().sum::<f64>() / last.len() as f64;
        let delta_r_in: Vec<f64> = last.iter().map(|r| (r - mean) / mean).collect();
        let jets = diag::count_jets(&delta_r_in, &diag::PeakCriteria::default())?;
        let peaks: Vec<usize> = jets.peaks.iter().map(|p| p.index).collect();
        let w_jet = if jets.n_jet >= 1 {
            diag::jet_spacing(&peaks, self.sectors, mean, d)
                .ok()
                .map(|s| s.mean_normalised)
        } else {
            None
        };
        let (mut g_mean, mut g_max) = (None, None);
        if jets.n_jet >= 1 && self.r_in.len() >= 3 {
            let half = (self.sectors / (4 * jets.n_jet.max(1))).max(1);
            if let Ok(hist) = diag::track_jets(&self.r_in, &peaks, half) {
                // Growth after the kink: τ_final = t/(t*/scale) so t_kink = τ_kink·t*/scale.
                let t_end = *self.time_s.last().expect("non-empty");
                let window = kink_tau.map(|k| (k * self.t_star / tau_scale, t_end));
                if let Ok(g) = diag::growth_rates(&self.time_s, &hist, window)
                    .or_else(|_| diag::growth_rates(&self.time_s, &hist, None))
                {
                    g_mean = finite_or_none(g.mean);
                    g_max = finite_or_none(g.max);
                }
            }
        }

        // χ of ΔV̂_r between samples Δτ ≈ 3.5 apart and with the last one.
        let dtau = if tau.len() >= 2 {
            (tau[tau.len() - 1] - tau[0]) / (tau.len() - 1) as f64
        } else {
            1.0
        };
        let lag = ((3.5 / dtau).round() as usize).max(1);
        let corr = |a: &Option<Vec<f64>>, b: &Option<Vec<f64>>| match (a, b) {
            (Some(a), Some(b)) => diag::zero_shift_correlation(a, b).unwrap_or(f64::NAN),
            _ => f64::NAN,
        };
        let n = self.dv_r.len();
        let chi_lag: Vec<f64> = (0..n)
            .map(|k| {
                if k + lag < n {
                    corr(&self.dv_r[k], &self.dv_r[k + lag])
                } else {
                    f64::NAN
                }
            })
            .collect();
        let chi_last: Vec<f64> = (0..n)
            .map(|k| corr(&self.dv_r[k], &self.dv_r[n - 1]))
            .collect();

        Ok(Analysis {
            sound_speed,
            sound_speed_source: source,
            kink_tau,
            kink,
            jammed_band_phi_slab,
            jammed_band_phi_plateau: plateau,
            summary,
            n_jet: jets.n_jet,
            dominant_mode: jets.dominant_mode,
            w_jet,
            jet_growth_rate_mean: g_mean,
            jet_growth_rate_max: g_max,
            theta: self.theta.clone(),
            delta_r_in,
            chi_lag_tau: lag as f64 * dtau,
            chi_lag,
            chi_last,
            profiles: self.profiles.clone(),
        })
    }

    /// Speed of the compaction wave's leading edge, m/s: least-squares slope
    /// of R_LJ(t) over the samples where the front is still inside the
    /// initial ring (R_LJ < R_out − d_p); once it reaches the free outer
    /// surface R_LJ stops moving and says nothing about the wave speed.
    /// Used as D when `scaling.sound_speed = "measured"`; None with fewer
    /// than three such samples.
    pub fn leading_edge_speed(&self) -> Option<f64> {
        let r_lj = self.column("r_leading_edge");
        let limit = self.ring.outer_radius - self.ring.grain_diameter;
        let (t, r): (Vec<f64>, Vec<f64>) = self
            .time_s
            .iter()
            .zip(&r_lj)
            .take_while(|(_, r)| !(r.is_finite() && **r >= limit))
            .filter(|(_, r)| r.is_finite())
            .map(|(t, r)| (*t, *r))
            .unzip();
        if t.len() < 3 {
            return None;
        }
        diag::growth::least_squares_slope(&t, &r)
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
    }
}

#[cfg(test)]
#[path = "record_tests.rs"]
mod tests;
