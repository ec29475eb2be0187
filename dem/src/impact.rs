//! Binary impacts (sphere–sphere or sphere–plane wall) run through the full
//! engine, with the measurements used to verify the contact law.

use glam::DVec2;

use crate::contact::{HertzMindlin, TangentialDamping};
use crate::{hertz_time, timestep::hertz_max_overlap, DemParams, Error, Material, PairProps};
use crate::{ParticleSet, System, Wall};

/// One binary impact.
#[derive(Debug, Clone, Copy)]
pub struct ImpactSetup {
    /// Particle material (both spheres).
    pub particle: Material,
    /// Sphere radius (m).
    pub radius: f64,
    /// `Some(wall material)`: sphere against a fixed plane wall; `None`: two equal spheres.
    pub wall: Option<Material>,
    /// Pair restitution override (default: the pair rule of [`crate::PairTable`]).
    pub restitution: Option<f64>,
    /// Pair friction override.
    pub friction: Option<f64>,
    /// Relative normal approach speed (m/s), > 0.
    pub normal_speed: f64,
    /// Relative tangential speed of the centres (m/s).
    pub tangential_speed: f64,
    /// Time step as a fraction of the Rayleigh time.
    pub dt_fraction: f64,
    /// Contact law options.
    pub law: HertzMindlin,
}

impl Default for ImpactSetup {
    fn default() -> Self {
        ImpactSetup {
            particle: Material::quartz(),
            radius: 25e-6,
            wall: None,
            restitution: None,
            friction: None,
            normal_speed: 1.0,
            tangential_speed: 0.0,
            dt_fraction: 0.01,
            law: HertzMindlin {
                tangential_damping: TangentialDamping::Liggghts8G,
                ..HertzMindlin::default()
            },
        }
    }
}

/// Measured outcome of an impact.
#[derive(Debug, Clone, Copy, Default)]
pub struct ImpactResult {
    /// Contact duration (s), end interpolated linearly between steps.
    pub contact_time: f64,
    /// Maximum overlap (m).
    pub max_overlap: f64,
    /// Maximum total normal force (N).
    pub max_normal_force: f64,
    /// Normal restitution −v_n,after / v_n,before of the centres (dimensionless).
    pub restitution: f64,
    /// Relative tangential velocity of the centres after impact (m/s), along the
    /// initial tangential direction (+y for spheres, +x for the wall).
    pub tangential_speed_after: f64,
    /// Relative tangential velocity of the contact points after impact (m/s).
    pub contact_tangential_speed_after: f64,
    /// Angular velocities after impact, one per body (rad/s).
    pub angular_velocity_after: [f64; 2],
    /// Number of bodies (1 with a wall).
    pub bodies: usize,
    /// Elastic normal impulse ∫ k_n δ_n dt (N s).
    pub normal_elastic_impulse: f64,
    /// Tangential impulse on body 1 (the second sphere, or the sphere at the wall) (N s).
    pub tangential_impulse: f64,
    /// Steps in contact where the Coulomb cap was active.
    pub sliding_steps: u64,
    /// Steps while in contact.
    pub contact_steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Energy budget error at the end (dimensionless).
    pub energy_budget_error: f64,
    /// Elastic Hertz contact time 2.87 (m*²/(R* Y*² v))^(1/5) (s).
    pub hertz_contact_time: f64,
    /// Elastic Hertz maximum overlap (15 m* v² / (16 Y* √R*))^(2/5) (m).
    pub hertz_max_overlap: f64,
    /// Effective mass m* (kg).
    pub m_eff: f64,
}

impl ImpactSetup {
    /// Check the set-up; messages name the option and the allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        self.particle.validate("particle")?;
        if let Some(w) = &self.wall {
            w.validate("wall")?;
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(Error::Invalid(format!(
                "radius = {} must be finite and > 0 m",
                self.radius
            )));
        }
        if let Some(e) = self.restitution {
            if !(e > 0.0 && e <= 1.0) {
                return Err(Error::Invalid(format!(
                    "restitution = {e} must be in (0, 1]"
                )));
            }
        }
        if let Some(m) = self.friction {
            if !(m.is_finite() && m >= 0.0) {
                return Err(Error::Invalid(format!(
                    "friction = {m} must be finite and >= 0"
                )));
            }
        }
        if !(self.normal_speed.is_finite() && self.normal_speed > 0.0) {
            return Err(Error::Invalid(format!(
                "normal_speed = {} must be finite and > 0 m/s",
                self.normal_speed
            )));
        }
        if !self.tangential_speed.is_finite() {
            return Err(Error::Invalid(format!(
                "tangential_speed = {} must be finite (m/s)",
                self.tangential_speed
            )));
        }
        if !(self.dt_fraction.is_finite() && self.dt_fraction > 0.0) {
            return Err(Error::Invalid(format!(
                "dt_fraction = {} must be finite and > 0",
                self.dt_fraction
            )));
        }
        Ok(())
    }

    /// Run the impact to separation.
    pub fn run(&self) -> Result<ImpactResult, Error> {
        self.validate()?;
        let r = self.radius;
        let (vn, vt) = (self.normal_speed, self.tangential_speed);
        let mut materials = vec![self.particle];
        let mut particles = ParticleSet::new();
        let mut walls = Vec::new();
        let wall_mode = self.wall.is_some();
        if let Some(w) = self.wall {
            materials.push(w);
            walls.push(Wall::plane(DVec2::ZERO, DVec2::Y, 1));
            particles.push(
                DVec2::new(0.0, r),
                DVec2::new(vt, -vn),
                r,
                &self.particle,
                0,
            );
        } else {
            particles.push(
                DVec2::ZERO,
                DVec2::new(0.5 * vn, -0.5 * vt),
                r,
                &self.particle,
                0,
            );
            particles.push(
                DVec2::new(2.0 * r, 0.0),
                DVec2::new(-0.5 * vn, 0.5 * vt),
                r,
                &self.particle,
                0,
            );
        }
        let params = DemParams {
            dt_fraction: self.dt_fraction,
            skin: 0.5 * r,
            max_overlap_ratio: f64::INFINITY,
            ..DemParams::default()
        };
        let mut sys = System::with_law(particles, materials.clone(), walls, params, self.law)?;
        let (a, b) = (0usize, if wall_mode { 1 } else { 0 });
        let pair_default = *sys_pair(&mut sys, a, b);
        let e = self.restitution.unwrap_or(pair_default.restitution);
        let mu = self.friction.unwrap_or(pair_default.friction);
        // The pair table is built from the (softened) materials the system holds.
        let soft = sys.materials().to_vec();
        sys.pairs_mut().set_pair(&soft, a, b, e, mu);
        let m = sys.particles().mass[0];
        let m_eff = if wall_mode { m } else { 0.5 * m };
        let r_eff = if wall_mode { r } else { 0.5 * r };
        let y_eff = sys_pair(&mut sys, a, b).young_eff;
        let dt = sys.dt();
        let mut res = ImpactResult {
            dt,
            bodies: if wall_mode { 1 } else { 2 },
            m_eff,
            hertz_contact_time: hertz_time(m_eff, r_eff, y_eff, vn),
            hertz_max_overlap: hertz_max_overlap(m_eff, r_eff, y_eff, vn),
            ..Default::default()
        };
        let overlap_of = |s: &System<HertzMindlin>| {
            let p = s.particles();
            if wall_mode {
                r - p.position[0].y
            } else {
                2.0 * r - (p.position[1] - p.position[0]).length()
            }
        };
        let v_body1_before = sys.particles().velocity[if wall_mode { 0 } else { 1 }];
        let max_steps = (1000.0 * res.hertz_contact_time / dt).ceil() as u64 + 1000;
        let mut prev_overlap = 0.0;
        let mut touched = false;
        let mut end_time = None;
        while sys.steps() < max_steps {
            sys.step()?;
            sys.synchronize()?;
            let d = overlap_of(&sys);
            if d > 0.0 {
                touched = true;
                res.contact_steps += 1;
                res.max_overlap = res.max_overlap.max(d);
                let (fnorm, fel, sliding) = if wall_mode {
                    let c = sys.wall_contacts();
                    let c = c.first().copied();
                    c.map(|c| {
                        let cap = mu * c.normal_force_elastic.abs();
                        (
                            c.normal_force,
                            c.normal_force_elastic,
                            c.tangential_force.abs() >= cap * (1.0 - 1e-12) && cap > 0.0,
                        )
                    })
                    .unwrap_or((0.0, 0.0, false))
                } else {
                    sys.contacts()
                        .next()
                        .map(|c| {
                            let cap = mu * c.normal_force_elastic.abs();
                            (
                                c.normal_force,
                                c.normal_force_elastic,
                                c.tangential_force.abs() >= cap * (1.0 - 1e-12) && cap > 0.0,
                            )
                        })
                        .unwrap_or((0.0, 0.0, false))
                };
                res.max_normal_force = res.max_normal_force.max(fnorm);
                // Samples at every step; zero at both ends: the sum is the trapezoid rule.
                res.normal_elastic_impulse += fel * dt;
                if sliding {
                    res.sliding_steps += 1;
                }
            } else if touched {
                end_time = Some(sys.time() - dt + dt * prev_overlap / (prev_overlap - d));
                break;
            }
            prev_overlap = d;
        }
        let Some(t_end) = end_time else {
            return Err(Error::Run(format!(
                "impact did not separate within {max_steps} steps (dt = {dt:.3e} s)"
            )));
        };
        res.contact_time = t_end;
        let p = sys.particles();
        if wall_mode {
            let v = p.velocity[0];
            res.restitution = v.y / vn;
            res.tangential_speed_after = v.x;
            res.contact_tangential_speed_after = v.x + p.angular_velocity[0] * r;
            res.angular_velocity_after = [p.angular_velocity[0], 0.0];
            res.tangential_impulse = m * (v.x - v_body1_before.x);
        } else {
            let d = p.position[1] - p.position[0];
            let n = d / d.length();
            let t = DVec2::new(-n.y, n.x);
            let dv = p.velocity[1] - p.velocity[0];
            res.restitution = dv.dot(n) / vn;
            res.tangential_speed_after = dv.dot(t);
            res.contact_tangential_speed_after =
                dv.dot(t) - (p.angular_velocity[0] + p.angular_velocity[1]) * r;
            res.angular_velocity_after = [p.angular_velocity[0], p.angular_velocity[1]];
            res.tangential_impulse = m * (p.velocity[1] - v_body1_before).y;
        }
        res.energy_budget_error = sys.energy().budget_error();
        Ok(res)
    }
}

fn sys_pair(sys: &mut System<HertzMindlin>, a: usize, b: usize) -> &PairProps {
    sys.pairs_mut().get(a, b)
}
