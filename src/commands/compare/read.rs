//! Reading one `shockjet run` directory for `compare`: summary.json (as
//! JSON, each key checked with the file and key named), run.h5 (fronts,
//! packing, the last snapshot's radial momentum) and delta_r_in.csv.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use crate::case::Case;
use crate::diagnostics::read_delta_r_in_csv;
use crate::output::h5::H5File;
use crate::{Error, Result};

/// Where a run's impulse figure came from.
const IMPULSE_FROM_SUMMARY: &str = "summary.json impulse_radial_ns";
const IMPULSE_FROM_GAS_SPLIT: &str =
    "summary.json impulse_drag_radial_ns + impulse_pressure_gradient_radial_ns";
const IMPULSE_FROM_MOMENTUM: &str =
    "estimate: radial momentum Σ m v·r̂ of the grains at the last snapshot (run.h5); \
     summary.json has no impulse key";

/// Everything `compare` reads from one run, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct RunDiagnostics {
    pub dir: String,
    pub case: String,
    pub status: String,
    /// "force", "coupled" or "one-way".
    pub loading: String,
    /// The overpressure history Δp0(t) as in summary.json.
    pub overpressure: coupling::OverpressureHistory,
    /// Peak of Δp0(t) (Pa).
    pub overpressure_peak_pa: f64,
    /// summary.json `overpressure_source`; None for runs that did not record it.
    pub overpressure_source: Option<String>,
    pub n_particles: u64,
    pub packing_source: String,
    /// Kink (unjamming onset) τ, and in seconds (τ · t*).
    pub kink_tau: Option<f64>,
    pub kink_time_s: Option<f64>,
    /// Whether the kink was tested (summary.json `kink_p_value` is a number):
    /// a run without a kink is then one with no significant break before
    /// the front's arrival, not one whose window was too short to tell.
    pub kink_tested: bool,
    /// t* = w/D (s) of the run's final τ.
    pub t_star_s: f64,
    pub n_jet: u64,
    pub w_jet: Option<f64>,
    /// Jet growth rates after the kink (m/s).
    pub jet_growth_rate_mean: Option<f64>,
    pub jet_growth_rate_max: Option<f64>,
    /// φ* of the jammed band (slab volume fraction).
    pub jammed_band_phi_slab: Option<f64>,
    /// Mean inner radius R_in at the first and last sample (m).
    pub r_in_start_m: Option<f64>,
    pub r_in_end_m: Option<f64>,
    /// R_in(end) − R_in(0) (m).
    pub r_in_displacement_m: Option<f64>,
    /// Trailing (R_TJ) and leading (R_LJ) jamming-front radii at the last sample (m).
    pub r_trailing_edge_end_m: Option<f64>,
    pub r_leading_edge_end_m: Option<f64>,
    pub end_tau: f64,
    pub end_time_s: f64,
    pub wall_time_s: f64,
    /// Radial impulse delivered to the ring (N·s) and where it came from.
    pub impulse_radial_ns: Option<f64>,
    pub impulse_source: String,
    /// The gas modes' split of the impulse (N·s), when the summary has it.
    pub impulse_drag_radial_ns: Option<f64>,
    pub impulse_pressure_gradient_radial_ns: Option<f64>,
    /// Σ m v·r̂ of the grains at the last snapshot (N·s), None when it could
    /// not be computed (then `radial_momentum_note` says why).
    pub radial_momentum_end_ns: Option<f64>,
    pub radial_momentum_time_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radial_momentum_note: Option<String>,
    #[serde(skip)]
    pub fronts: Fronts,
    #[serde(skip)]
    pub profile: (Vec<f64>, Vec<f64>),
    #[serde(skip)]
    pub(super) packing: (Vec<[f64; 2]>, Vec<f64>),
}

/// R_in, R_TJ, R_LJ (m) against t (s), from run.h5 `/timeseries`.
#[derive(Debug, Clone, Default)]
pub struct Fronts {
    pub time_s: Vec<f64>,
    pub r_in: Vec<f64>,
    pub r_tj: Vec<f64>,
    pub r_lj: Vec<f64>,
}

/// `summary.json` of one run, read as JSON with errors naming the file and key.
struct SummaryFile {
    path: PathBuf,
    v: Value,
}

impl SummaryFile {
    fn missing(&self, key: &str, what: &str) -> Error {
        Error::Invalid(format!(
            "{}: key `{key}` {what}; is this the summary.json of `shockjet run`?",
            self.path.display()
        ))
    }
    fn get(&self, key: &str) -> Result<&Value> {
        self.v.get(key).ok_or_else(|| self.missing(key, "missing"))
    }
    fn f64(&self, key: &str) -> Result<f64> {
        self.get(key)?
            .as_f64()
            .ok_or_else(|| self.missing(key, "is not a number"))
    }
    /// A key that is always written, null when undefined.
    fn nullable_f64(&self, key: &str) -> Result<Option<f64>> {
        match self.get(key)? {
            Value::Null => Ok(None),
            v => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| self.missing(key, "is neither a number nor null")),
        }
    }
    /// A key that only some runs write.
    fn optional_f64(&self, key: &str) -> Option<f64> {
        self.v.get(key).and_then(Value::as_f64)
    }
    fn u64(&self, key: &str) -> Result<u64> {
        self.get(key)?
            .as_u64()
            .ok_or_else(|| self.missing(key, "is not a whole number >= 0"))
    }
    fn string(&self, key: &str) -> Result<String> {
        self.get(key)?
            .as_str()
            .map(str::to_owned)
            .ok_or_else(|| self.missing(key, "is not a string"))
    }
}

/// A file of the run directory, refused with a clear message when absent.
fn run_file(dir: &Path, arg: &str, name: &str) -> Result<PathBuf> {
    if !dir.is_dir() {
        return Err(Error::io(
            dir,
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("{arg}: no such directory (give the --out directory of `shockjet run`)"),
            ),
        ));
    }
    let path = dir.join(name);
    if !path.is_file() {
        return Err(Error::io(
            &path,
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!(
                    "{arg}: {name} missing; a finished `shockjet run` directory holds \
                     summary.json, analysis.json, delta_r_in.csv and run.h5"
                ),
            ),
        ));
    }
    Ok(path)
}

pub(super) fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Peak of Δp0(t) (Pa).
fn peak_overpressure(h: &coupling::OverpressureHistory) -> f64 {
    use coupling::OverpressureHistory as H;
    match h {
        H::Step { overpressure, .. } | H::StepExponential { overpressure, .. } => *overpressure,
        H::Table { overpressures, .. } => overpressures.iter().copied().fold(0.0, f64::max),
    }
}

/// Σ m v·r̂ of the last snapshot in `file` (N·s) and its time (s). The mass
/// comes from `dem::ParticleSet` (the DEM's own sphere mass) with the case's
/// particle density; r̂ points from the ring centre.
fn radial_momentum(file: &H5File) -> Result<(f64, f64)> {
    let text = file.read_text("case/text")?;
    let origin = format!("{} /case/text", file.path().display());
    let case = Case::from_toml_str(&text, &origin, &[])?;
    let centre = crate::run::setup::Ring::of(&case).centre;
    let last = *file.snapshot_indices()?.last().ok_or_else(|| {
        Error::Invalid(format!("{}: no particle snapshot", file.path().display()))
    })?;
    let snap = file.snapshot(last)?;
    let material = dem::Material {
        density: case.materials.particle.density,
        ..dem::Material::quartz()
    };
    let pos: Vec<glam::DVec2> = snap
        .position
        .iter()
        .map(|&p| glam::DVec2::from(p))
        .collect();
    let grains = dem::ParticleSet::from_positions(&pos, &snap.radius, &material);
    // Summed in file order: the same file gives the same number.
    let p: f64 = pos
        .iter()
        .zip(&snap.velocity)
        .zip(&grains.mass)
        .map(|((x, v), m)| {
            let r_hat = (*x - centre).normalize_or_zero();
            m * glam::DVec2::from(*v).dot(r_hat)
        })
        .sum();
    Ok((p, snap.time_s))
}

/// Read one run directory (`arg` names it in messages: "RUN_A"/"RUN_B").
pub fn read_run(dir: &Path, arg: &str) -> Result<RunDiagnostics> {
    let summary_path = run_file(dir, arg, "summary.json")?;
    let s = SummaryFile {
        v: crate::output::summary::read_json::<Value>(&summary_path)?,
        path: summary_path,
    };
    // A curtain's summary has no ring diagnostics to compare.
    if let Some(scene) = s.v.get("scene").and_then(Value::as_str) {
        if scene != "ring" {
            return Err(Error::Invalid(format!(
                "{arg} ({}): a {scene} run; `compare` compares ring runs (fronts, kink, jets, \
                 ΔR_in); a curtain's results are its summary.json (docs/curtain.md)",
                dir.display()
            )));
        }
    }
    let h5_path = run_file(dir, arg, "run.h5")?;
    run_file(dir, arg, "delta_r_in.csv")?;
    let overpressure: coupling::OverpressureHistory =
        serde_json::from_value(s.get("overpressure")?.clone()).map_err(|e| {
            s.missing(
                "overpressure",
                &format!("is not an overpressure history ({e})"),
            )
        })?;
    let t_star_s = s.f64("t_star_s")?;
    let kink_tau = s.nullable_f64("kink_tau")?;

    let file = H5File::open(&h5_path)?;
    let series = file.timeseries()?;
    let column = |name: &str| -> Result<Vec<f64>> {
        series.column(name).map(<[f64]>::to_vec).ok_or_else(|| {
            Error::Invalid(format!(
                "{}: /timeseries has no column `{name}` (columns: {})",
                h5_path.display(),
                series.names().join(", ")
            ))
        })
    };
    let fronts = Fronts {
        time_s: series.time_s().to_vec(),
        r_in: column("r_inner_mean")?,
        r_tj: column("r_trailing_edge")?,
        r_lj: column("r_leading_edge")?,
    };
    let first = |v: &[f64]| v.first().copied().and_then(finite);
    let last = |v: &[f64]| v.last().copied().and_then(finite);
    let r_in_start_m = first(&fronts.r_in);
    let r_in_end_m = last(&fronts.r_in);
    let packing = (
        file.read_vec2("packing/position")?,
        file.read_1d::<f64>("packing/radius")?,
    );
    let (radial_momentum_end_ns, radial_momentum_time_s, radial_momentum_note) =
        match radial_momentum(&file) {
            Ok((p, t)) => (Some(p), Some(t), None),
            Err(e) => (None, None, Some(format!("not computed: {e}"))),
        };

    let drag = s.optional_f64("impulse_drag_radial_ns");
    let pressure_gradient = s.optional_f64("impulse_pressure_gradient_radial_ns");
    let (impulse_radial_ns, impulse_source) =
        match (s.optional_f64("impulse_radial_ns"), drag, pressure_gradient) {
            (Some(j), _, _) => (Some(j), IMPULSE_FROM_SUMMARY.to_string()),
            (None, Some(d), Some(g)) => (Some(d + g), IMPULSE_FROM_GAS_SPLIT.to_string()),
            _ => match &radial_momentum_note {
                None => (radial_momentum_end_ns, IMPULSE_FROM_MOMENTUM.to_string()),
                Some(why) => (
                    None,
                    format!("unavailable: summary.json has no impulse key and Σ m v·r̂ was {why}"),
                ),
            },
        };

    let profile = read_delta_r_in_csv(&dir.join("delta_r_in.csv"))?;
    Ok(RunDiagnostics {
        dir: dir.display().to_string(),
        case: s.string("case")?,
        status: s.string("status")?,
        loading: s.string("loading")?,
        overpressure_peak_pa: peak_overpressure(&overpressure),
        overpressure,
        overpressure_source: s
            .v
            .get("overpressure_source")
            .and_then(|v| v.as_str())
            .map(str::to_owned),
        n_particles: s.u64("n_particles")?,
        packing_source: s.string("packing_source")?,
        kink_time_s: kink_tau.map(|k| k * t_star_s),
        kink_tested: s.optional_f64("kink_p_value").is_some(),
        kink_tau,
        t_star_s,
        n_jet: s.u64("n_jet")?,
        w_jet: s.nullable_f64("w_jet")?,
        jet_growth_rate_mean: s.nullable_f64("jet_growth_rate_mean")?,
        jet_growth_rate_max: s.nullable_f64("jet_growth_rate_max")?,
        jammed_band_phi_slab: s.nullable_f64("jammed_band_phi_slab")?,
        r_in_start_m,
        r_in_end_m,
        r_in_displacement_m: r_in_start_m.zip(r_in_end_m).map(|(a, b)| b - a),
        r_trailing_edge_end_m: last(&fronts.r_tj),
        r_leading_edge_end_m: last(&fronts.r_lj),
        end_tau: s.f64("end_tau")?,
        end_time_s: s.f64("end_time_s")?,
        wall_time_s: s.f64("wall_time_s")?,
        impulse_radial_ns,
        impulse_source,
        impulse_drag_radial_ns: drag,
        impulse_pressure_gradient_radial_ns: pressure_gradient,
        radial_momentum_end_ns,
        radial_momentum_time_s,
        radial_momentum_note,
        fronts,
        profile,
        packing,
    })
}
