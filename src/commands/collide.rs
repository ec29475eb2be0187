//! `shockjet collide`: one binary impact (sphere–sphere, or sphere–wall with
//! `--wall`) through the full DEM engine; prints one JSON object.
//!
//! Defaults are the paper's quartz (Table 2) with r = 25 µm; the wall is Table 2
//! steel, whose e = 0.9 and μ = 0.3 apply to particle–wall pairs unless
//! `--restitution` / `--friction` are given.

use crate::case::{CoulombCapName, SlipArmName};
use dem::contact::{HertzMindlin, TangentialDamping};
use dem::impact::ImpactSetup;
use dem::Material;

/// Map an engine error onto the binary's error kinds.
pub(crate) fn dem_error(e: dem::Error) -> crate::Error {
    match e {
        dem::Error::Invalid(m) => crate::Error::Invalid(m),
        dem::Error::Parse {
            path,
            line,
            message,
        } => crate::Error::Invalid(format!("{}:{line}: {message}", path.display())),
        dem::Error::Io { path, source } => crate::Error::Io { path, source },
        dem::Error::Run(m) => crate::Error::Run(m),
    }
}

#[derive(Debug, Clone, clap::Args)]
pub struct CollideArgs {
    /// Sphere radius (m), > 0.
    #[arg(long, default_value_t = 25e-6, allow_negative_numbers = true)]
    pub radius: f64,
    /// Particle density (kg/m³), > 0.
    #[arg(long, default_value_t = 2700.0, allow_negative_numbers = true)]
    pub density: f64,
    /// Particle Young's modulus (Pa), > 0.
    #[arg(long, default_value_t = 71.9e9, allow_negative_numbers = true)]
    pub young: f64,
    /// Particle Poisson ratio, in (-1, 0.5).
    #[arg(long, default_value_t = 0.3, allow_negative_numbers = true)]
    pub poisson: f64,
    /// Coefficient of restitution of the pair, in (0, 1] (default 0.7; 0.9 with --wall).
    #[arg(long, allow_negative_numbers = true)]
    pub restitution: Option<f64>,
    /// Sliding friction coefficient of the pair, >= 0 (default 0.7; 0.3 with --wall).
    #[arg(long, allow_negative_numbers = true)]
    pub friction: Option<f64>,
    /// Relative normal approach speed (m/s), finite and > 0.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub normal_speed: f64,
    /// Relative tangential speed of the centres (m/s), finite.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tangential_speed: f64,
    /// Time step as a fraction of the Rayleigh time, in (0, 10].
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt_fraction: f64,
    /// Impact on a fixed plane wall of Table 2 steel instead of an equal sphere.
    #[arg(long)]
    pub wall: bool,
    /// Clamp the total normal force at zero (no attractive damping tail).
    #[arg(long)]
    pub clamp_attractive: bool,
    /// Use the paper-printed S_t = 2G*√(R*δ) in the tangential damping (default 8G*, LIGGGHTS).
    #[arg(long)]
    pub paper_tangential_damping: bool,
    #[command(flatten)]
    pub conventions: ConventionArgs,
}

/// The two contact conventions that differ between DEM codes ([`dem::CoulombCap`],
/// [`dem::SlipArm`]); `--coulomb-cap total --slip-arm radius` are LAMMPS's.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct ConventionArgs {
    /// Normal force of the Coulomb cap: `elastic` (μ|k_n δ_n|, the paper's) or
    /// `total` (μ|f_n| with damping, LAMMPS `pair granular`).
    #[arg(long, value_enum, default_value_t = CoulombCapName::Elastic)]
    pub coulomb_cap: CoulombCapName,
    /// Spins' lever arm in the slip velocity: `contact-point` (r − δ/2, the
    /// torque's) or `radius` (r, LAMMPS and LIGGGHTS).
    #[arg(long, value_enum, default_value_t = SlipArmName::ContactPoint)]
    pub slip_arm: SlipArmName,
}

impl ConventionArgs {
    /// `law` with these conventions.
    pub fn apply(&self, law: HertzMindlin) -> HertzMindlin {
        HertzMindlin {
            coulomb_cap: self.coulomb_cap.into(),
            slip_arm: self.slip_arm.into(),
            ..law
        }
    }
}

impl CollideArgs {
    fn validate(&self) -> crate::Result<()> {
        let bad = |opt: &str, v: f64, range: &str| {
            Err(crate::Error::Invalid(format!(
                "--{opt} {v}: must be {range}"
            )))
        };
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return bad("radius", self.radius, "finite and > 0 (m)");
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return bad("density", self.density, "finite and > 0 (kg/m^3)");
        }
        if !(self.young.is_finite() && self.young > 0.0) {
            return bad("young", self.young, "finite and > 0 (Pa)");
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return bad("poisson", self.poisson, "in (-1, 0.5)");
        }
        if let Some(e) = self.restitution {
            if !(e > 0.0 && e <= 1.0) {
                return bad("restitution", e, "in (0, 1]");
            }
        }
        if let Some(m) = self.friction {
            if !(m.is_finite() && m >= 0.0) {
                return bad("friction", m, "finite and >= 0");
            }
        }
        if !(self.normal_speed.is_finite() && self.normal_speed > 0.0) {
            return bad("normal-speed", self.normal_speed, "finite and > 0 (m/s)");
        }
        if !self.tangential_speed.is_finite() {
            return bad("tangential-speed", self.tangential_speed, "finite (m/s)");
        }
        if !(self.dt_fraction.is_finite() && self.dt_fraction > 0.0 && self.dt_fraction <= 10.0) {
            return bad("dt-fraction", self.dt_fraction, "in (0, 10]");
        }
        Ok(())
    }

    /// The impact this command line describes.
    pub fn setup(&self) -> crate::Result<ImpactSetup> {
        self.validate()?;
        let particle = Material {
            density: self.density,
            young: self.young,
            poisson: self.poisson,
            restitution: self.restitution.unwrap_or(0.7),
            friction: self.friction.unwrap_or(0.7),
            is_wall: false,
        };
        Ok(ImpactSetup {
            particle,
            radius: self.radius,
            wall: self.wall.then(Material::steel_wall),
            restitution: self.restitution,
            friction: self.friction,
            normal_speed: self.normal_speed,
            tangential_speed: self.tangential_speed,
            dt_fraction: self.dt_fraction,
            law: self.conventions.apply(HertzMindlin {
                tangential_damping: if self.paper_tangential_damping {
                    TangentialDamping::Paper2G
                } else {
                    TangentialDamping::Liggghts8G
                },
                clamp_attractive: self.clamp_attractive,
                ..HertzMindlin::default()
            }),
        })
    }
}

pub fn run(args: &CollideArgs) -> crate::Result<()> {
    let setup = args.setup()?;
    let r = setup.run().map_err(dem_error)?;
    let omega: Vec<f64> = r.angular_velocity_after[..r.bodies].to_vec();
    let out = serde_json::json!({
        "mode": if args.wall { "sphere-wall" } else { "sphere-sphere" },
        "contact_time": r.contact_time,
        "max_overlap": r.max_overlap,
        "max_normal_force": r.max_normal_force,
        "restitution": r.restitution,
        "tangential_speed_after": r.tangential_speed_after,
        "contact_tangential_speed_after": r.contact_tangential_speed_after,
        "angular_velocity_after": omega,
        "normal_elastic_impulse": r.normal_elastic_impulse,
        "tangential_impulse": r.tangential_impulse,
        "sliding_fraction": r.sliding_steps as f64 / r.contact_steps.max(1) as f64,
        "dt": r.dt,
        "contact_steps": r.contact_steps,
        "energy_budget_error": r.energy_budget_error,
        "hertz_contact_time": r.hertz_contact_time,
        "hertz_max_overlap": r.hertz_max_overlap,
    });
    println!("{out}");
    Ok(())
}
