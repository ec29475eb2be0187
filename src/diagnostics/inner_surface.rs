//! Inner surface of the ring R_in(θ) and its normalised fluctuation
//! ΔR̂_in(θ) = (R_in(θ) − R̄_in)/R̄_in (paper Fig. 10, Table 1).
//!
//! **Definition.** The azimuth is cut into `n_theta` equal sectors about the
//! ring centre; a particle belongs to the sector holding its centre. R_in of a
//! sector is the innermost particle *surface* point in it,
//! `min_i (|x_i − c| − r_i)` (m); R̄_in is the plain mean over sectors (every
//! sector is an equal arc, so this is the azimuthal average). A sector must
//! hold at least one particle; choose `n_theta` ≲ π·D_in/d_p so that the
//! innermost layer fills every sector. O(n), min-reduction (exact, so
//! independent of the thread count).
//!
//! The run loop writes the profile to `delta_r_in.csv`
//! ([`write_delta_r_in_csv`]) and `shockjet correlate` reads it back
//! ([`read_delta_r_in_csv`]).

use std::io::Write;
use std::path::Path;

use glam::DVec2;

use super::geometry::{
    azimuth, check_centre, check_n_theta, check_particles, chunked_fold, sector_centres, sector_of,
};
use crate::{Error, Result};

/// Inner surface radius per azimuthal sector.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InnerSurface {
    /// Sector centre azimuths (rad), (k + ½)·2π/n_θ.
    pub theta: Vec<f64>,
    /// Innermost particle surface radius in each sector (m).
    pub r_in: Vec<f64>,
    /// Azimuthal mean R̄_in (m).
    pub mean: f64,
}

impl InnerSurface {
    /// ΔR̂_in(θ) = (R_in(θ) − R̄_in)/R̄_in (dimensionless), paper Fig. 10.
    pub fn delta_hat(&self) -> Vec<f64> {
        self.r_in
            .iter()
            .map(|r| (r - self.mean) / self.mean)
            .collect()
    }

    /// RMS spread of the sectors' inner radius about their mean,
    /// `sqrt(mean_k (R_in,k − R̄_in)²)` (m): the azimuthal non-uniformity
    /// of the inner surface (summed in sector order, so exact for any
    /// thread count).
    pub fn rms_spread(&self) -> f64 {
        let n = self.r_in.len().max(1) as f64;
        let s: f64 = self.r_in.iter().map(|r| (r - self.mean).powi(2)).sum();
        (s / n).sqrt()
    }
}

/// R_in(θ) in `n_theta` sectors about `centre` (m) from particle `positions`
/// (m) and `radii` (m).
pub fn inner_surface(
    centre: DVec2,
    positions: &[DVec2],
    radii: &[f64],
    n_theta: usize,
) -> Result<InnerSurface> {
    check_centre(centre)?;
    check_particles(positions, radii, None)?;
    check_n_theta(n_theta)?;
    let r_in = chunked_fold(
        positions.len(),
        || vec![f64::INFINITY; n_theta],
        |range, acc| {
            for i in range {
                let s = sector_of(azimuth(positions[i], centre), n_theta);
                let surface = (positions[i] - centre).length() - radii[i];
                if surface < acc[s] {
                    acc[s] = surface;
                }
            }
        },
        |t, p| {
            for (a, b) in t.iter_mut().zip(p) {
                *a = a.min(b);
            }
        },
    );
    if let Some(k) = r_in.iter().position(|r| r.is_infinite()) {
        return Err(Error::Invalid(format!(
            "n_theta = {n_theta}: azimuthal sector {k} holds no particle; use fewer \
             sectors (at most ~π·D_in/d_p)"
        )));
    }
    finish(r_in, n_theta)
}

/// As [`inner_surface`], for a ring that may have vented: a sector that
/// holds no grain is one the cavity reaches through, so its inner surface is
/// put at the outermost grain surface of the whole ring, max |x − c| + r
/// (the furthest any jet has got), instead of being an error. Returns the
/// surface and the number of such sectors. The run's samples after t = 0
/// use this; at t = 0 an empty sector means too many sectors, and
/// [`inner_surface`] refuses it.
pub fn inner_surface_vented(
    centre: DVec2,
    positions: &[DVec2],
    radii: &[f64],
    n_theta: usize,
) -> Result<(InnerSurface, usize)> {
    match inner_surface(centre, positions, radii, n_theta) {
        Ok(s) => Ok((s, 0)),
        Err(_) if !positions.is_empty() && n_theta > 0 => {
            check_centre(centre)?;
            check_particles(positions, radii, None)?;
            check_n_theta(n_theta)?;
            let mut r_in = vec![f64::INFINITY; n_theta];
            let mut outermost = f64::NEG_INFINITY;
            for (x, r) in positions.iter().zip(radii) {
                let s = sector_of(azimuth(*x, centre), n_theta);
                let d = (*x - centre).length();
                r_in[s] = r_in[s].min(d - r);
                outermost = outermost.max(d + r);
            }
            let mut vented = 0;
            for r in r_in.iter_mut().filter(|r| r.is_infinite()) {
                *r = outermost;
                vented += 1;
            }
            Ok((finish(r_in, n_theta)?, vented))
        }
        Err(e) => Err(e),
    }
}

/// The mean and sector centres of per-sector inner radii (m).
fn finish(r_in: Vec<f64>, n_theta: usize) -> Result<InnerSurface> {
    let mean = r_in.iter().sum::<f64>() / n_theta as f64;
    if mean.is_nan() || mean <= 0.0 {
        return Err(Error::Invalid(format!(
            "mean inner surface radius is {mean} m: the ring centre must lie inside the ring"
        )));
    }
    Ok(InnerSurface {
        theta: sector_centres(n_theta),
        r_in,
        mean,
    })
}

/// Write `theta,delta_r_in` (rad, dimensionless) with full round-trip precision.
pub fn write_delta_r_in_csv(path: &Path, theta: &[f64], delta_r_in: &[f64]) -> Result<()> {
    if theta.len() != delta_r_in.len() {
        return Err(Error::Invalid(format!(
            "delta_r_in.csv: {} azimuths but {} values",
            theta.len(),
            delta_r_in.len()
        )));
    }
    let mut s = String::from("theta,delta_r_in\n");
    for (t, d) in theta.iter().zip(delta_r_in) {
        s.push_str(&format!("{t:e},{d:e}\n"));
    }
    std::fs::File::create(path)
        .and_then(|mut f| f.write_all(s.as_bytes()))
        .map_err(|e| Error::io(path, e))
}

/// Read a `theta,delta_r_in` CSV (rad, dimensionless): header required, one
/// row per sector, azimuths strictly increasing within [0, 2π]; at least 3 rows.
pub fn read_delta_r_in_csv(path: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let p = path.display();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    match lines.next() {
        Some((_, h)) if h.trim().replace(' ', "") == "theta,delta_r_in" => {}
        Some((_, h)) => {
            return Err(Error::Invalid(format!(
                "{p}: header must be `theta,delta_r_in`, found `{}`",
                h.trim()
            )))
        }
        None => return Err(Error::Invalid(format!("{p}: file is empty"))),
    }
    let mut theta = Vec::new();
    let mut value = Vec::new();
    for (ln, line) in lines {
        let mut cols = line.split(',');
        let parse = |c: Option<&str>, name: &str| -> Result<f64> {
            let c = c.map(str::trim).unwrap_or("");
            c.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::Invalid(format!(
                        "{p} line {}: {name} must be a finite number, found `{c}`",
                        ln + 1
                    ))
                })
        };
        let t = parse(cols.next(), "theta")?;
        let d = parse(cols.next(), "delta_r_in")?;
        if cols.next().is_some() {
            return Err(Error::Invalid(format!(
                "{p} line {}: expected 2 columns `theta,delta_r_in`",
                ln + 1
            )));
        }
        if !(0.0..=std::f64::consts::TAU).contains(&t) || theta.last().is_some_and(|&l| t <= l) {
            return Err(Error::Invalid(format!(
                "{p} line {}: theta = {t} rad must lie in [0, 2π] and increase strictly",
                ln + 1
            )));
        }
        theta.push(t);
        value.push(d);
    }
    if theta.len() < 3 {
        return Err(Error::Invalid(format!(
            "{p}: needs at least 3 sectors, found {}",
            theta.len()
        )));
    }
    Ok((theta, value))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::test_support::{lobed_ring, Rng};
    use std::f64::consts::TAU;

    #[test]
    fn circle_of_grains_has_known_inner_surface() {
        // Grains of radius r with centres on a circle of radius R0: R_in = R0 − r
        // in every sector, ΔR̂_in ≡ 0.
        let c = DVec2::new(0.2, 0.1);
        let n = 720;
        let pos: Vec<DVec2> = (0..n)
            .map(|k| c + 5e-3 * DVec2::from_angle(TAU * (k as f64 + 0.5) / n as f64))
            .collect();
        let radii = vec![20e-6; n];
        let s = inner_surface(c, &pos, &radii, 360).unwrap();
        for r in &s.r_in {
            // Grain centres on a circle: R_in is exact, round-off only.
            assert!((r - (5e-3 - 20e-6)).abs() < 1e-15);
        }
        // A circle has no ΔR̂_in: round-off.
        assert!(s.delta_hat().iter().all(|d| d.abs() < 1e-12));
    }

    #[test]
    fn lobed_surface_is_recovered() {
        // R_in(θ) = R0 (1 + A cos 12θ) sampled by grains at the surface plus a
        // bulk behind it: each sector's minimum lies within one grain spacing of the
        // analytic surface.
        let mut rng = Rng::new(3);
        let (pos, radii, r0, amp) = lobed_ring(&mut rng, 12, 0.0);
        let s = inner_surface(DVec2::ZERO, &pos, &radii, 360).unwrap();
        for (t, r) in s.theta.iter().zip(&s.r_in) {
            let analytic = r0 * (1.0 + amp * (12.0 * t).cos());
            assert!(
                (r - analytic).abs() < 2.0 * 50e-6,
                "θ={t}: {r} vs {analytic}"
            );
        }
    }

    #[test]
    fn a_vented_sector_reaches_the_outermost_grain() {
        // Grains on a circle of radius 1 at 8 azimuths, one of them at
        // radius 3, in 16 sectors: the 8 empty sectors are vented and get
        // the outermost surface 3 + r; the others keep 1 − r (exactly the
        // serial minimum: one grain per sector).
        let r = 0.1;
        let mut pos: Vec<DVec2> = (0..8)
            .map(|k| {
                let a = (k as f64 + 0.5) * std::f64::consts::TAU / 8.0;
                DVec2::new(a.cos(), a.sin())
            })
            .collect();
        pos[3] *= 3.0;
        let radii = vec![r; 8];
        assert!(inner_surface(DVec2::ZERO, &pos, &radii, 16).is_err());
        let (s, vented) = inner_surface_vented(DVec2::ZERO, &pos, &radii, 16).unwrap();
        assert_eq!(vented, 8);
        let outer = s.r_in.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((outer - (3.0 + r)).abs() < 1e-12, "{outer}");
        let inner = s.r_in.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((inner - (1.0 - r)).abs() < 1e-12, "{inner}");
        // Without an empty sector it is the strict surface, bit for bit.
        let strict = inner_surface(DVec2::ZERO, &pos, &radii, 8).unwrap();
        assert_eq!(
            inner_surface_vented(DVec2::ZERO, &pos, &radii, 8).unwrap(),
            (strict, 0)
        );
    }

    #[test]
    fn empty_sector_is_an_error_naming_n_theta() {
        let pos = [DVec2::new(1.0, 0.0), DVec2::new(-1.0, 0.0)];
        let e = inner_surface(DVec2::ZERO, &pos, &[0.1, 0.1], 4)
            .unwrap_err()
            .to_string();
        assert!(e.contains("n_theta = 4"), "{e}");
    }

    #[test]
    fn csv_round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("shockjet-diag-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("delta_r_in.csv");
        let theta = sector_centres(8);
        let d: Vec<f64> = theta
            .iter()
            .map(|t| 0.01 * (3.0 * t).sin() + 1e-17)
            .collect();
        write_delta_r_in_csv(&f, &theta, &d).unwrap();
        let (t2, d2) = read_delta_r_in_csv(&f).unwrap();
        assert_eq!(t2, theta);
        assert_eq!(d2, d);
        std::fs::write(&f, "theta,dr\n0,1\n").unwrap();
        assert!(read_delta_r_in_csv(&f)
            .unwrap_err()
            .to_string()
            .contains("header"));
        std::fs::write(&f, "theta,delta_r_in\n0,1\n1,x\n2,3\n").unwrap();
        let e = read_delta_r_in_csv(&f).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("delta_r_in"), "{e}");
        std::fs::write(&f, "theta,delta_r_in\n1,1\n0.5,1\n2,3\n").unwrap();
        assert!(read_delta_r_in_csv(&f)
            .unwrap_err()
            .to_string()
            .contains("increase"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
