//! Range checks of a typed case. Each error names the dotted key, the value
//! and the allowed range.

use super::schema::*;

/// A failed range check, rendered as "key = value: must be RANGE".
fn bad(key: &str, value: impl std::fmt::Display, range: &str) -> String {
    format!("key `{key}` = {value}: must be {range}")
}

fn finite_positive(key: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(key, v, "a finite number > 0"))
    }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64, range: &str) -> Result<(), String> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(key, v, range))
    }
}

fn material(prefix: &str, m: &MaterialSpec) -> Result<(), String> {
    finite_positive(&format!("{prefix}.density"), m.density)?;
    finite_positive(&format!("{prefix}.young"), m.young)?;
    let nu = m.poisson;
    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
        return Err(bad(&format!("{prefix}.poisson"), nu, "in (-1, 0.5)"));
    }
    let e = m.restitution;
    if !(e.is_finite() && e > 0.0 && e <= 1.0) {
        return Err(bad(&format!("{prefix}.restitution"), e, "in (0, 1]"));
    }
    let mu = m.friction;
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(bad(
            &format!("{prefix}.friction"),
            mu,
            "a finite number >= 0",
        ));
    }
    Ok(())
}

impl Case {
    /// Check every value against its allowed range.
    pub fn validate(&self) -> Result<(), String> {
        let g = &self.geometry;
        let ring = g.kind == SceneKind::Ring;
        if ring {
            for (key, v) in [
                ("geometry.inner_diameter_dp", g.inner_diameter_dp),
                ("geometry.width_dp", g.width_dp),
            ] {
                if v.is_nan() {
                    return Err(format!(
                        "key `{key}`: required for geometry.kind = \"ring\" (the default)"
                    ));
                }
            }
            in_range(
                "geometry.inner_diameter_dp",
                g.inner_diameter_dp,
                4.0,
                1.0e5,
                "in [4, 1e5] grain diameters",
            )?;
            in_range(
                "geometry.width_dp",
                g.width_dp,
                1.0,
                1.0e5,
                "in [1, 1e5] grain diameters",
            )?;
            self.refuse_curtain_keys()?;
        } else {
            self.validate_curtain()?;
        }
        in_range(
            "geometry.grain_diameter",
            g.grain_diameter,
            1e-9,
            1.0,
            "in [1e-9, 1] m",
        )?;
        if let SizeDistribution::Uniform { spread } = g.size_distribution {
            in_range(
                "geometry.size_distribution.spread",
                spread,
                0.0,
                0.9,
                "in [0, 0.9]",
            )?;
        }

        let p = &self.packing;
        in_range(
            "packing.target_area_fraction",
            p.target_area_fraction,
            0.3,
            0.84,
            "in [0.3, 0.84] (looser than the jammed band, φ_area ≈ 0.82–0.84)",
        )?;
        if p.relax_patience == 0 {
            return Err(bad("packing.relax_patience", 0, "an integer >= 1"));
        }
        if p.relax_max_steps == 0 {
            return Err(bad("packing.relax_max_steps", 0, "an integer >= 1"));
        }

        material("materials.particle", &self.materials.particle)?;
        material("materials.wall", &self.materials.wall)?;

        let c = &self.contact;
        in_range("contact.softening", c.softening, 1.0, 1e6, "in [1, 1e6]")?;
        in_range("contact.skin_dp", c.skin_dp, 1e-3, 2.0, "in [0.001, 2]")?;

        let t = &self.time;
        if !(t.dt_fraction.is_finite() && t.dt_fraction > 0.0 && t.dt_fraction <= 0.2) {
            return Err(bad("time.dt_fraction", t.dt_fraction, "in (0, 0.2]"));
        }
        finite_positive("time.hertz_v_max", t.hertz_v_max)?;
        match (t.end_tau, t.end_time) {
            (Some(_), Some(_)) => {
                return Err(
                    "keys `time.end_tau` and `time.end_time`: give exactly one, not both".into(),
                )
            }
            (None, None) => {
                return Err(
                    "key `time.end_tau` (or `time.end_time`): the end of the run is required"
                        .into(),
                )
            }
            (Some(tau), None) => finite_positive("time.end_tau", tau)?,
            (None, Some(s)) => finite_positive("time.end_time", s)?,
        }

        let l = &self.loading;
        // The loading crate checks its own types; its messages name the
        // field, we add the table path.
        match (&l.overpressure, ring) {
            (Some(o), true) => o
                .validate()
                .map_err(|e| format!("in `loading.overpressure`: {e}"))?,
            (None, true) => {
                return Err("key `loading.overpressure`: required for a ring (Δp0(t), Pa)".into())
            }
            (Some(_), false) => {
                return Err(
                    "key `loading.overpressure`: not used by a curtain, whose shock is \
                     `inflow.mach`; drop it"
                        .into(),
                )
            }
            (None, false) => {}
        }
        l.exposure
            .validate()
            .map_err(|e| format!("in `loading.exposure`: {e}"))?;
        if l.exposure_interval == 0 {
            return Err(bad(
                "loading.exposure_interval",
                0,
                "an integer >= 1 (DEM steps)",
            ));
        }

        if let Some(m) = self.inflow.mach {
            in_range("inflow.mach", m, 1.0 + 1e-9, 5.0, "in (1, 5]")?;
        }
        gas::shock::MachToOverpressure::from_name(&self.inflow.mapping)
            .map_err(|e| format!("key `inflow.mapping`: {e}"))?;

        let gs = &self.gas;
        in_range(
            "gas.cell_dp",
            gs.cell_dp,
            0.5,
            100.0,
            "in [0.5, 100] grain diameters",
        )?;
        if let Some(n) = gs.n_theta {
            if !(8..=8192).contains(&n) {
                return Err(bad("gas.n_theta", n, "an integer in [8, 8192]"));
            }
            if gs.azimuthal == Azimuthal::Axisymmetric {
                return Err(
                    "keys `gas.n_theta` and `gas.azimuthal = \"axisymmetric\"`: an axisymmetric \
                     grid has one azimuthal cell; drop gas.n_theta or use \"polar\""
                        .into(),
                );
            }
        }
        if let Some(x) = gs.switch_threshold_dp {
            if gs.azimuthal != Azimuthal::Adaptive {
                return Err(
                    "key `gas.switch_threshold_dp`: only used with gas.azimuthal = \"adaptive\"; \
                     drop it or set gas.azimuthal = \"adaptive\""
                        .into(),
                );
            }
            in_range(
                "gas.switch_threshold_dp",
                x,
                f64::MIN_POSITIVE,
                20.0,
                "in (0, 20] grain diameters",
            )?;
        }
        let r_in = 0.5 * g.inner_diameter_dp * g.grain_diameter;
        if let (Some(r0), true) = (gs.tube_radius, ring) {
            if !(r0.is_finite() && r0 > 0.0 && r0 < r_in) {
                return Err(bad(
                    "gas.tube_radius",
                    r0,
                    &format!("in (0, {r_in:e}) m (inside the ring's inner radius D_in/2)"),
                ));
            }
        }
        in_range(
            "gas.far_field_widths",
            gs.far_field_widths,
            0.5,
            100.0,
            "in [0.5, 100] ring widths",
        )?;
        in_range("gas.gap_extra", gs.gap_extra, 0.0, 1.0, "in [0, 1] m")?;
        in_range(
            "gas.ambient_pressure",
            gs.ambient_pressure,
            1.0,
            1e8,
            "in [1, 1e8] Pa",
        )?;
        in_range(
            "gas.ambient_temperature",
            gs.ambient_temperature,
            1.0,
            5000.0,
            "in [1, 5000] K",
        )?;
        in_range(
            "gas.gas_constant",
            gs.gas_constant,
            1.0,
            1e5,
            "in [1, 1e5] J/(kg K)",
        )?;
        if !(gs.gamma.is_finite() && gs.gamma > 1.0 && gs.gamma <= 3.0) {
            return Err(bad("gas.gamma", gs.gamma, "in (1, 3]"));
        }
        if !(gs.cfl.is_finite() && gs.cfl > 0.0 && gs.cfl <= 1.0) {
            return Err(bad("gas.cfl", gs.cfl, "in (0, 1]"));
        }
        in_range(
            "gas.filter_width_dp",
            gs.filter_width_dp,
            0.0,
            100.0,
            "in [0, 100] grain diameters",
        )?;
        if !(gs.alpha_min.is_finite() && gs.alpha_min > 0.0 && gs.alpha_min < 1.0) {
            return Err(bad("gas.alpha_min", gs.alpha_min, "in (0, 1)"));
        }
        if gs.max_subcycles == 0 {
            return Err(bad(
                "gas.max_subcycles",
                0,
                "an integer >= 1 (DEM steps per gas step)",
            ));
        }
        if ring && self.loading.mode != LoadingModeName::Force && gs.cell_dp > 0.5 * g.width_dp {
            return Err(bad(
                "gas.cell_dp",
                gs.cell_dp,
                &format!(
                    "at most half the ring width ({} grain diameters) in the gas modes: a coarser \
                     grid cannot resolve the ring",
                    0.5 * g.width_dp
                ),
            ));
        }

        match &self.scaling.sound_speed {
            SoundSpeed::Fixed(v) => finite_positive("scaling.sound_speed", *v)?,
            SoundSpeed::Keyword(k) if k == "measured" => {}
            SoundSpeed::Keyword(k) => {
                return Err(bad(
                    "scaling.sound_speed",
                    format!("{k:?}"),
                    "a speed in m/s > 0 or \"measured\"",
                ))
            }
        }

        let o = &self.output;
        finite_positive("output.snapshot_interval_tau", o.snapshot_interval_tau)?;
        finite_positive("output.series_interval_tau", o.series_interval_tau)?;
        if let Some(tau) = o.checkpoint_interval_tau {
            finite_positive("output.checkpoint_interval_tau", tau)?;
            if self.geometry.kind == SceneKind::Curtain {
                return Err(
                    "key `output.checkpoint_interval_tau`: only ring runs (geometry.kind = \"ring\") \
                     are checkpointed; remove the key for the curtain"
                        .into(),
                );
            }
        }

        let d = &self.diagnostics;
        in_range(
            "diagnostics.radial_bin_dp",
            d.radial_bin_dp,
            0.1,
            1e4,
            "in [0.1, 1e4] grain diameters",
        )?;
        if let (Some(n), true) = (d.sectors, ring) {
            let most = (std::f64::consts::PI * g.inner_diameter_dp / 1.5).floor();
            if n < 8 || n as f64 > most {
                return Err(bad(
                    "diagnostics.sectors",
                    n,
                    &format!("an integer in [8, {most}] (π·D̂_in/1.5: every sector must hold inner-perimeter grains)"),
                ));
            }
        }
        Ok(())
    }

    /// Curtain keys in a ring case are an error naming the key.
    fn refuse_curtain_keys(&self) -> Result<(), String> {
        let g = &self.geometry;
        let d = &self.diagnostics;
        for (key, set) in [
            ("geometry.thickness_dp", g.thickness_dp.is_some()),
            ("geometry.height_dp", g.height_dp.is_some()),
            (
                "geometry.solid_volume_fraction",
                g.solid_volume_fraction.is_some(),
            ),
            ("geometry.upstream_dp", g.upstream_dp.is_some()),
            ("geometry.downstream_dp", g.downstream_dp.is_some()),
            (
                "diagnostics.probe_upstream_dp",
                d.probe_upstream_dp.is_some(),
            ),
            (
                "diagnostics.probe_downstream_dp",
                d.probe_downstream_dp.is_some(),
            ),
            (
                "diagnostics.cloud_interval_us",
                d.cloud_interval_us.is_some(),
            ),
        ] {
            if set {
                return Err(format!(
                    "key `{key}`: applies to geometry.kind = \"curtain\" only, not to a ring"
                ));
            }
        }
        Ok(())
    }

    /// The curtain's own keys, and the ring keys and modes a curtain refuses.
    fn validate_curtain(&self) -> Result<(), String> {
        let g = &self.geometry;
        for (key, v) in [
            ("geometry.inner_diameter_dp", g.inner_diameter_dp),
            ("geometry.width_dp", g.width_dp),
        ] {
            if !v.is_nan() {
                return Err(format!(
                    "key `{key}`: a ring key; geometry.kind = \"curtain\" is sized by \
                     geometry.thickness_dp and geometry.height_dp"
                ));
            }
        }
        let c = CurtainKeys::of(self);
        in_range(
            "geometry.thickness_dp",
            c.thickness_dp,
            1.0,
            1e4,
            "in [1, 1e4] grain diameters",
        )?;
        in_range(
            "geometry.height_dp",
            c.height_dp,
            4.0,
            1e4,
            "in [4, 1e4] grain diameters",
        )?;
        if !(c.solid_volume_fraction > 0.0 && c.solid_volume_fraction <= 0.5) {
            return Err(bad(
                "geometry.solid_volume_fraction",
                c.solid_volume_fraction,
                "in (0, 0.5] (a random monolayer without overlaps jams near 0.36)",
            ));
        }
        in_range(
            "geometry.upstream_dp",
            c.upstream_dp,
            20.0,
            1e5,
            "in [20, 1e5] grain diameters",
        )?;
        in_range(
            "geometry.downstream_dp",
            c.downstream_dp,
            20.0,
            1e5,
            "in [20, 1e5] grain diameters",
        )?;
        if !(c.probe_upstream_dp > 0.0 && c.probe_upstream_dp < c.upstream_dp) {
            return Err(bad(
                "diagnostics.probe_upstream_dp",
                c.probe_upstream_dp,
                &format!(
                    "in (0, {}) grain diameters (inside the upstream gas)",
                    c.upstream_dp
                ),
            ));
        }
        if !(c.probe_downstream_dp > 0.0 && c.probe_downstream_dp < c.downstream_dp) {
            return Err(bad(
                "diagnostics.probe_downstream_dp",
                c.probe_downstream_dp,
                &format!(
                    "in (0, {}) grain diameters (inside the downstream gas)",
                    c.downstream_dp
                ),
            ));
        }
        if !(c.cloud_interval_us > 0.0 && c.cloud_interval_us <= 1e6) {
            return Err(bad(
                "diagnostics.cloud_interval_us",
                c.cloud_interval_us,
                "in (0, 1e6] µs",
            ));
        }
        if self.loading.mode == LoadingModeName::Force {
            return Err(
                "key `loading.mode` = \"force\": the cusp loading is the ring's; a curtain is \
                 loaded by its gas: use \"coupled\" or \"one-way\""
                    .into(),
            );
        }
        if self.inflow.mach.is_none() {
            return Err(
                "key `inflow.mach`: required for geometry.kind = \"curtain\" (the incident \
                 shock's Mach number, in (1, 5])"
                    .into(),
            );
        }
        if self.gas.azimuthal != Azimuthal::Polar
            || self.gas.n_theta.is_some()
            || self.gas.switch_threshold_dp.is_some()
        {
            return Err(
                "keys `gas.azimuthal`, `gas.n_theta`, `gas.switch_threshold_dp`: a curtain's gas is \
                 planar 1D; drop them"
                    .into(),
            );
        }
        if self.gas.tube_radius.is_some() {
            return Err(
                "key `gas.tube_radius`: a ring key; the curtain's shock enters at \
                 x = −geometry.upstream_dp"
                    .into(),
            );
        }
        if self.scaling.sound_speed == SoundSpeed::Keyword("measured".into()) {
            return Err(
                "key `scaling.sound_speed` = \"measured\": a ring's compaction-wave speed; a \
                 curtain's time scale is its thickness over the incident shock speed"
                    .into(),
            );
        }
        if self.diagnostics.sectors.is_some() {
            return Err("key `diagnostics.sectors`: a ring key, not used by a curtain".into());
        }
        Ok(())
    }
}

/// A curtain case's curtain keys with their defaults applied (lengths in
/// grain diameters d_p, the interval in µs).
#[derive(Debug, Clone, Copy)]
pub struct CurtainKeys {
    pub thickness_dp: f64,
    pub height_dp: f64,
    pub solid_volume_fraction: f64,
    pub upstream_dp: f64,
    pub downstream_dp: f64,
    pub probe_upstream_dp: f64,
    pub probe_downstream_dp: f64,
    pub cloud_interval_us: f64,
}

impl CurtainKeys {
    /// The keys of `case`, defaults where not given.
    pub fn of(case: &Case) -> CurtainKeys {
        let g = &case.geometry;
        let d = &case.diagnostics;
        CurtainKeys {
            thickness_dp: g.thickness_dp.unwrap_or(20.0),
            height_dp: g.height_dp.unwrap_or(80.0),
            solid_volume_fraction: g.solid_volume_fraction.unwrap_or(0.21),
            upstream_dp: g.upstream_dp.unwrap_or(400.0),
            downstream_dp: g.downstream_dp.unwrap_or(600.0),
            probe_upstream_dp: d.probe_upstream_dp.unwrap_or(50.0),
            probe_downstream_dp: d.probe_downstream_dp.unwrap_or(50.0),
            cloud_interval_us: d.cloud_interval_us.unwrap_or(10.0),
        }
    }
}
