//! The fused row kernel of the finite-volume update: reconstruction (MUSCL
//! slopes, the Hancock predictor), the batched Riemann solves of a row's
//! faces, the conservative update with the geometric and nozzling sources,
//! and the new primitives, per block of rows (see the parent module's docs).

use super::*;

/// Primitive state of conserved values `(αρ, αρu, αρv, αE)` with 1/α given;
/// the signal rate `max((|u|+c)/Δr, (|v|+c)/(rΔθ))` or the failing quantity.
#[inline(always)]
fn primitive_of(
    q: [f64; 4],
    alpha: f64,
    inv_alpha: f64,
    gamma: f64,
    inv_dr: f64,
    inv_wt: f64,
    two_d: bool,
) -> Result<(W4, f64), (&'static str, f64)> {
    let m = q[0];
    let inv_m = 1.0 / m;
    let vel_u = q[1] * inv_m;
    let vel_v = q[2] * inv_m;
    let rho = m * inv_alpha;
    let p = (gamma - 1.0) * (q[3] - 0.5 * (q[1] * vel_u + q[2] * vel_v)) * inv_alpha;
    // Comparisons are false for NaN, so NaN states fail here too.
    if !(m > 0.0 && m < f64::INFINITY) {
        return Err((
            if m.is_nan() {
                "non-finite state"
            } else {
                "density"
            },
            rho,
        ));
    }
    if !(p > 0.0 && p < f64::INFINITY && vel_u.is_finite() && vel_v.is_finite()) {
        let what = if p.is_nan() || !vel_u.is_finite() || !vel_v.is_finite() {
            "non-finite state"
        } else {
            "pressure"
        };
        return Err((what, p));
    }
    // c² = γ p / ρ = γ p α / (αρ).
    let c_s = (gamma * p * alpha * inv_m).sqrt();
    let mut rate = (vel_u.abs() + c_s) * inv_dr;
    if two_d {
        rate = rate.max((vel_v.abs() + c_s) * inv_wt);
    }
    Ok(([rho, vel_u, vel_v, p], rate))
}

/// Primitives of `u` into `w` and the maximum signal rate; the first
/// unphysical cell (lowest j, then i) on failure.
pub(super) fn primitives_pass(
    grid: &Grid,
    gas: &IdealGas,
    col: &ColumnGeometry,
    por: &PorosityGeometry,
    u: &ConservedField,
    w: &mut [W4],
) -> Result<f64, BadCell> {
    let nr = grid.n_r();
    let nt = grid.n_theta();
    let res = rows_mut(par_ok(nr, nt), w, nr, |j, row| {
        let mut rate: f64 = 0.0;
        for (i, out) in row.iter_mut().enumerate() {
            let c = j * nr + i;
            let q = [u.mass[c], u.mom_r[c], u.mom_t[c], u.energy[c]];
            match primitive_of(
                q,
                por.alpha[c],
                por.inv_alpha[c],
                gas.gamma,
                col.inv_dr[i],
                col.inv_width_t[i],
                nt > 1,
            ) {
                Ok((wp, r)) => {
                    *out = wp;
                    rate = rate.max(r);
                }
                Err((quantity, value)) => {
                    return Err(BadCell {
                        i,
                        j,
                        quantity,
                        value,
                    })
                }
            }
        }
        Ok(rate)
    });
    let mut rate: f64 = 0.0;
    for r in res {
        rate = rate.max(r?);
    }
    Ok(rate)
}

pub(super) enum Stage<'a> {
    /// target = from + dt L.
    Euler { from: &'a ConservedField },
    /// target = ½ base + ½ (target + dt L)   (second SSP-RK2 stage, in place).
    Average { base: &'a ConservedField },
}

/// Reconstruction mode.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Recon {
    /// Piecewise constant (the positivity retry).
    FirstOrder,
    /// MUSCL slopes at the current time (SSP-RK2 stages).
    Muscl,
    /// MUSCL slopes plus the half-step predictor.
    Hancock,
}

/// Reconstruction of one row: cell-centre (predicted) state and half slopes,
/// with one ghost entry at each radial end (`n_r + 2`).
struct RowRecon {
    centre: Vec<W4>,
    half_r: Vec<W4>,
    half_t: Vec<W4>,
}

impl RowRecon {
    fn new(nr: usize) -> Self {
        RowRecon {
            centre: vec![[0.0; 4]; nr + 2],
            half_r: vec![[0.0; 4]; nr + 2],
            half_t: vec![[0.0; 4]; nr],
        }
    }
}

/// Structure-of-arrays face states and fluxes of one row of faces (the
/// batched Riemann solve vectorises on these).
struct FaceScratch {
    l: [Vec<f64>; 4],
    r: [Vec<f64>; 4],
    f: [Vec<f64>; 4],
}

impl FaceScratch {
    fn new(n: usize) -> Self {
        let z = || [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        FaceScratch {
            l: z(),
            r: z(),
            f: z(),
        }
    }

    /// Solve the `n` faces stored in `l`, `r` into `f`.
    #[inline(always)]
    fn solve<R: RiemannFlux>(&mut self, n: usize, k: &GasConstants) {
        let [f0, f1, f2, f3] = &mut self.f;
        R::flux_batch(
            [
                &self.l[0][..n],
                &self.l[1][..n],
                &self.l[2][..n],
                &self.l[3][..n],
            ],
            [
                &self.r[0][..n],
                &self.r[1][..n],
                &self.r[2][..n],
                &self.r[3][..n],
            ],
            [&mut f0[..n], &mut f1[..n], &mut f2[..n], &mut f3[..n]],
            k,
        );
    }
}

#[inline(always)]
fn mirror(w: W4) -> W4 {
    [w[0], -w[1], w[2], w[3]]
}

/// Mirror image of a half slope: space reversal flips every slope, the
/// normal velocity flips once more.
#[inline(always)]
fn mirror_slope(s: W4) -> W4 {
    [-s[0], s[1], -s[2], -s[3]]
}

#[inline(always)]
fn to_prim(x: W4) -> Primitive {
    Primitive {
        rho: x[0],
        u: x[1],
        v: x[2],
        p: x[3],
    }
}

impl Kernel<'_> {
    /// Ghost primitives at the inner and outer end of a row, for time t.
    #[inline(always)]
    fn ghosts(&self, row: &[W4], t: f64) -> (W4, W4) {
        let nr = self.nr;
        let (first, last) = (row[0], row[nr - 1]);
        let from_prim = |p: Primitive| [p.rho, p.u, p.v, p.p];
        let lo = match self.inner {
            Boundary::Reflecting => mirror(first),
            Boundary::Periodic => last,
            Boundary::Transmissive => first,
            b => from_prim(ghost_state(b, Side::Inner, to_prim(first), t, self.gas)),
        };
        let hi = match self.outer {
            Boundary::Reflecting => mirror(last),
            Boundary::Periodic => first,
            Boundary::Transmissive => last,
            b => from_prim(ghost_state(b, Side::Outer, to_prim(last), t, self.gas)),
        };
        (lo, hi)
    }

    /// Limited slopes and (Hancock) the half-step predictor of row j.
    #[inline(always)]
    fn reconstruct_row<L: SlopeLimiter>(
        &self,
        mode: Recon,
        w: &[W4],
        j: usize,
        t: f64,
        dt: f64,
        out: &mut RowRecon,
    ) {
        let (nr, nt) = (self.nr, self.nt);
        let row = &w[j * nr..(j + 1) * nr];
        let (g_lo, g_hi) = self.ghosts(row, t);
        let cen = &mut out.centre[..nr + 2];
        let hr = &mut out.half_r[..nr + 2];
        let ht = &mut out.half_t[..nr];
        if mode == Recon::FirstOrder {
            cen[1..=nr].copy_from_slice(row);
            hr.fill([0.0; 4]);
            ht.fill([0.0; 4]);
        } else {
            let two_d = nt > 1;
            let down = &w[((j + nt - 1) % nt) * nr..][..nr];
            let up = &w[((j + 1) % nt) * nr..][..nr];
            let col = self.col;
            let por = self.por;
            let gamma = self.k.gamma;
            let half_dt = 0.5 * dt;
            let lg_r = &por.log_grad_r[j * nr..][..nr];
            let lg_t = &por.log_grad_t[j * nr..][..nr];
            for i in 0..nr {
                let wc = row[i];
                let wl = if i == 0 { g_lo } else { row[i - 1] };
                let wr = if i + 1 == nr { g_hi } else { row[i + 1] };
                let sl = col.diff_scale_l[i];
                let sr = col.diff_scale_r[i];
                let mut dr = [0.0; 4];
                let mut dtn = [0.0; 4];
                for n in 0..4 {
                    dr[n] = L::slope((wc[n] - wl[n]) * sl, (wr[n] - wc[n]) * sr);
                }
                if two_d {
                    let wd = down[i];
                    let wu = up[i];
                    for n in 0..4 {
                        dtn[n] = L::slope(wc[n] - wd[n], wu[n] - wc[n]);
                    }
                }
                let mut c = wc;
                if mode == Recon::Hancock {
                    // Primitive-form predictor with the quasi-1D / cylindrical
                    // sources: d ln(αA)/dr and the v²/r, uv/r terms.
                    let [rho, u, v, p] = wc;
                    let inv_rho = 1.0 / rho;
                    let ir = col.inv_dr[i];
                    let it = col.inv_width_t[i];
                    let div = u * lg_r[i] + v * lg_t[i];
                    let irc = col.inv_rc[i];
                    let gp = gamma * p;
                    let d_rho = -(u * dr[0] + rho * dr[1]) * ir
                        - (v * dtn[0] + rho * dtn[2]) * it
                        - rho * div;
                    let d_u = -(u * dr[1] + dr[3] * inv_rho) * ir - v * dtn[1] * it + v * v * irc;
                    let d_v =
                        -(u * dr[2]) * ir - (v * dtn[2] + dtn[3] * inv_rho) * it - u * v * irc;
                    let d_p =
                        -(u * dr[3] + gp * dr[1]) * ir - (v * dtn[3] + gp * dtn[2]) * it - gp * div;
                    c = [
                        rho + half_dt * d_rho,
                        u + half_dt * d_u,
                        v + half_dt * d_v,
                        p + half_dt * d_p,
                    ];
                }
                let h_r = [0.5 * dr[0], 0.5 * dr[1], 0.5 * dr[2], 0.5 * dr[3]];
                let h_t = [0.5 * dtn[0], 0.5 * dtn[1], 0.5 * dtn[2], 0.5 * dtn[3]];
                // Positivity of all four face values (NaN fails too).
                let ok = c[0] > h_r[0].abs()
                    && c[0] > h_t[0].abs()
                    && c[3] > h_r[3].abs()
                    && c[3] > h_t[3].abs();
                if ok {
                    cen[i + 1] = c;
                    hr[i + 1] = h_r;
                    ht[i] = h_t;
                } else {
                    cen[i + 1] = wc;
                    hr[i + 1] = [0.0; 4];
                    ht[i] = [0.0; 4];
                }
            }
        }
        // Ghost reconstructions.
        let (c0, h0, cl, hl) = (cen[1], hr[1], cen[nr], hr[nr]);
        (cen[0], hr[0]) = match self.inner {
            Boundary::Reflecting => (mirror(c0), mirror_slope(h0)),
            Boundary::Periodic => (cl, hl),
            Boundary::Transmissive => (c0, [0.0; 4]),
            _ => (g_lo, [0.0; 4]),
        };
        (cen[nr + 1], hr[nr + 1]) = match self.outer {
            Boundary::Reflecting => (mirror(cl), mirror_slope(hl)),
            Boundary::Periodic => (c0, h0),
            Boundary::Transmissive => (cl, [0.0; 4]),
            _ => (g_hi, [0.0; 4]),
        };
    }

    /// α_f A_f-scaled fluxes through the azimuthal faces between row
    /// `below` and row `above` (whose lower faces they are, row index `j`).
    #[inline(always)]
    fn azimuthal_fluxes<R: RiemannFlux>(
        &self,
        below: &RowRecon,
        above: &RowRecon,
        j: usize,
        sc: &mut FaceScratch,
        out: &mut [W4],
    ) {
        let nr = self.nr;
        let area = &self.por.alpha_area_t[j * nr..][..nr];
        let (cb, hb) = (&below.centre[1..=nr], &below.half_t[..nr]);
        let (ca, ha) = (&above.centre[1..=nr], &above.half_t[..nr]);
        // Face frame: normal = θ (v), tangential = r (u).
        const FRAME: [usize; 4] = [0, 2, 1, 3];
        for (n, &q) in FRAME.iter().enumerate() {
            let (l, r) = (&mut sc.l[n][..nr], &mut sc.r[n][..nr]);
            for i in 0..nr {
                l[i] = cb[i][q] + hb[i][q];
                r[i] = ca[i][q] - ha[i][q];
            }
        }
        sc.solve::<R>(nr, &self.k);
        let f = &sc.f;
        let (f0, f1, f2, f3) = (&f[0][..nr], &f[1][..nr], &f[2][..nr], &f[3][..nr]);
        for i in 0..nr {
            let s = area[i];
            out[i] = [s * f0[i], s * f2[i], s * f1[i], s * f3[i]];
        }
    }

    /// Radial fluxes along row j, the conservative update of its cells into
    /// the target rows and their new primitives into `w_out`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_row<R: RiemannFlux>(
        &self,
        rec: &RowRecon,
        g_lo: &[W4],
        g_hi: &[W4],
        j: usize,
        dt: f64,
        stage: &Stage<'_>,
        sc: &mut FaceScratch,
        target: [&mut [f64]; 4],
        out: RowOut<'_>,
    ) -> Result<f64, BadCell> {
        let RowOut {
            w: w_out,
            nozzling_pressure,
        } = out;
        let (nr, nt) = (self.nr, self.nt);
        let two_d = nt > 1;
        let por = self.por;
        let col = self.col;
        let k = self.k;
        let jp = (j + 1) % nt;
        let aar = &por.alpha_area_r[j * (nr + 1)..][..nr + 1];
        let aat_lo = &por.alpha_area_t[j * nr..][..nr];
        let aat_hi = &por.alpha_area_t[jp * nr..][..nr];
        let refl_in = matches!(self.inner, Boundary::Reflecting);
        let refl_out = matches!(self.outer, Boundary::Reflecting);
        let cen = &rec.centre[..nr + 2];
        let hr = &rec.half_r[..nr + 2];
        // All radial faces of the row in one batch.
        for n in 0..4 {
            let (l, r) = (&mut sc.l[n][..nr + 1], &mut sc.r[n][..nr + 1]);
            for f in 0..=nr {
                l[f] = cen[f][n] + hr[f][n];
                r[f] = cen[f + 1][n] - hr[f + 1][n];
            }
        }
        sc.solve::<R>(nr + 1, &k);
        {
            let [f0, f1, f2, f3] = &mut sc.f;
            for f in 0..=nr {
                let s = aar[f];
                f0[f] *= s;
                f1[f] *= s;
                f2[f] *= s;
                f3[f] *= s;
            }
            // Solid walls: only the pressure force crosses them.
            for (wall, f) in [(refl_in, 0), (refl_out, nr)] {
                if wall {
                    f0[f] = 0.0;
                    f2[f] = 0.0;
                    f3[f] = 0.0;
                }
            }
        }
        let fl = &sc.f;
        let radial_flux = |f: usize| -> W4 { [fl[0][f], fl[1][f], fl[2][f], fl[3][f]] };
        let [m, mr, mt, e] = target;
        let (m, mr, mt, e) = (&mut m[..nr], &mut mr[..nr], &mut mt[..nr], &mut e[..nr]);
        let w_out = &mut w_out[..nr];
        let gamma = k.gamma;
        let mut rate: f64 = 0.0;
        let (uv_lo, uv_hi) = (&col.uv_weight_lo[..nr], &col.uv_weight_hi[..nr]);
        let mut f_lo = radial_flux(0);
        for i in 0..nr {
            let f_hi = radial_flux(i + 1);
            let c = j * nr + i;
            let h = cen[i + 1];
            let ph = h[3];
            if self.record_nozzling {
                nozzling_pressure[i] = ph;
            }
            let mut d = [
                f_lo[0] - f_hi[0],
                f_lo[1] - f_hi[1],
                f_lo[2] - f_hi[2],
                f_lo[3] - f_hi[3],
            ];
            if two_d {
                let (a, b) = (g_lo[i], g_hi[i]);
                for n in 0..4 {
                    d[n] += a[n] - b[n];
                }
            }
            // Geometric + nozzling sources (see module docs); the pressure
            // products match the rest-state fluxes bit for bit.
            let arho_w = por.alpha[c] * h[0] * col.inv_r_integral[i];
            d[1] += (ph * aar[i + 1] - ph * aar[i]) + arho_w * h[2] * h[2];
            // uv/r from the radial θ-momentum fluxes: angular momentum
            // conserving (module docs).
            let s_uv = uv_lo[i] * f_lo[2] + uv_hi[i] * f_hi[2];
            if two_d {
                d[2] += (ph * aat_hi[i] - ph * aat_lo[i]) - s_uv;
            } else {
                d[2] -= s_uv;
            }
            let iv = col.inv_volume[i] * dt;
            let mut l = [d[0] * iv, d[1] * iv, d[2] * iv, d[3] * iv];
            if let Some(s) = self.sources {
                l[0] += dt * s.mass[c];
                l[1] += dt * s.mom_r[c];
                l[2] += dt * s.mom_t[c];
                l[3] += dt * s.energy[c];
            }
            let q = match stage {
                Stage::Euler { from } => [
                    from.mass[c] + l[0],
                    from.mom_r[c] + l[1],
                    from.mom_t[c] + l[2],
                    from.energy[c] + l[3],
                ],
                Stage::Average { base } => [
                    0.5 * base.mass[c] + 0.5 * (m[i] + l[0]),
                    0.5 * base.mom_r[c] + 0.5 * (mr[i] + l[1]),
                    0.5 * base.mom_t[c] + 0.5 * (mt[i] + l[2]),
                    0.5 * base.energy[c] + 0.5 * (e[i] + l[3]),
                ],
            };
            m[i] = q[0];
            mr[i] = q[1];
            mt[i] = q[2];
            e[i] = q[3];
            f_lo = f_hi;
        }
        // New primitives and signal rate, branch-free (vectorises); the
        // first bad cell is looked up only if the row has one.
        let (alpha, inv_alpha) = (&por.alpha[j * nr..][..nr], &por.inv_alpha[j * nr..][..nr]);
        let (inv_dr, inv_wt) = (&col.inv_dr[..nr], &col.inv_width_t[..nr]);
        let mut all_good = true;
        for i in 0..nr {
            let inv_m = 1.0 / m[i];
            let vel_u = mr[i] * inv_m;
            let vel_v = mt[i] * inv_m;
            let p = (gamma - 1.0) * (e[i] - 0.5 * (mr[i] * vel_u + mt[i] * vel_v)) * inv_alpha[i];
            let good = (m[i] > 0.0) & (m[i] < f64::INFINITY) & (p > 0.0) & (p < f64::INFINITY);
            all_good &= good;
            let c_s = (gamma * p * alpha[i] * inv_m).sqrt();
            let mut r = (vel_u.abs() + c_s) * inv_dr[i];
            if two_d {
                r = r.max((vel_v.abs() + c_s) * inv_wt[i]);
            }
            rate = rate.max(r);
            w_out[i] = [m[i] * inv_alpha[i], vel_u, vel_v, p];
        }
        if !all_good {
            for i in 0..nr {
                let c = j * nr + i;
                let q = [m[i], mr[i], mt[i], e[i]];
                if let Err((quantity, value)) = primitive_of(
                    q,
                    por.alpha[c],
                    por.inv_alpha[c],
                    gamma,
                    col.inv_dr[i],
                    col.inv_width_t[i],
                    two_d,
                ) {
                    return Err(BadCell {
                        i,
                        j,
                        quantity,
                        value,
                    });
                }
            }
        }
        Ok(rate)
    }

    /// One forward-Euler (or RK-average) stage over all rows, fused per
    /// block of rows: reconstruct, azimuthal fluxes, radial fluxes, update,
    /// new primitives. Returns the new maximum signal rate.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pass<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        mode: Recon,
        w: &[W4],
        w_out: &mut [W4],
        t: f64,
        dt: f64,
        stage: Stage<'_>,
        target: &mut ConservedField,
        nozzling_pressure: &mut [f64],
    ) -> Result<f64, BadCell> {
        let (nr, nt) = (self.nr, self.nt);
        let two_d = nt > 1;
        let block = rows_per_block(nt);
        let stage = &stage;
        let body = |buf: &mut BlockBuffers,
                    b: usize,
                    (((m, mr), mt), e): Rows4<'_>,
                    (wo, po): (&mut [W4], &mut [f64])| {
            let args = BlockArgs {
                mode,
                w,
                t,
                dt,
                stage,
                b,
                block,
            };
            #[cfg(target_arch = "x86_64")]
            if self.avx2 {
                // SAFETY: `avx2` is set only when the CPU reports AVX2.
                return unsafe { self.block_avx2::<L, R>(args, [m, mr, mt, e], wo, po, buf) };
            }
            self.block_plain::<L, R>(args, [m, mr, mt, e], wo, po, buf)
        };
        let chunk = block * nr;
        let res: Vec<Result<f64, BadCell>> = if par_ok(nr, nt) {
            target
                .mass
                .par_chunks_mut(chunk)
                .zip(target.mom_r.par_chunks_mut(chunk))
                .zip(target.mom_t.par_chunks_mut(chunk))
                .zip(target.energy.par_chunks_mut(chunk))
                .zip(
                    w_out
                        .par_chunks_mut(chunk)
                        .zip(nozzling_pressure.par_chunks_mut(chunk)),
                )
                .with_min_len(MIN_ROWS_PER_TASK)
                .enumerate()
                .map_init(
                    || BlockBuffers::new(nr, two_d),
                    |buf, (b, (t4, wo))| body(buf, b, t4, wo),
                )
                .collect()
        } else {
            let mut buf = BlockBuffers::new(nr, two_d);
            target
                .mass
                .chunks_mut(chunk)
                .zip(target.mom_r.chunks_mut(chunk))
                .zip(target.mom_t.chunks_mut(chunk))
                .zip(target.energy.chunks_mut(chunk))
                .zip(
                    w_out
                        .chunks_mut(chunk)
                        .zip(nozzling_pressure.chunks_mut(chunk)),
                )
                .enumerate()
                .map(|(b, (t4, wo))| body(&mut buf, b, t4, wo))
                .collect()
        };
        let mut rate: f64 = 0.0;
        for r in res {
            rate = rate.max(r?);
        }
        Ok(rate)
    }
}

/// What one row's update writes besides the conserved state.
struct RowOut<'a> {
    /// New primitives of the row.
    w: &'a mut [W4],
    /// The nozzling pressure of each cell (written while recording), Pa.
    nozzling_pressure: &'a mut [f64],
}

/// Scratch of one block (reused across the blocks a rayon job runs; every
/// entry is written before it is read, so reuse cannot change results).
struct BlockBuffers {
    cur: RowRecon,
    next: RowRecon,
    g_lo: Vec<W4>,
    g_hi: Vec<W4>,
    sc: FaceScratch,
}

impl BlockBuffers {
    fn new(nr: usize, two_d: bool) -> Self {
        let g = vec![[0.0; 4]; if two_d { nr } else { 0 }];
        BlockBuffers {
            cur: RowRecon::new(nr),
            next: RowRecon::new(nr),
            g_lo: g.clone(),
            g_hi: g,
            sc: FaceScratch::new(nr + 1),
        }
    }
}

/// Arguments of one block of the fused pass.
#[derive(Clone, Copy)]
struct BlockArgs<'a, 'b> {
    mode: Recon,
    w: &'a [W4],
    t: f64,
    dt: f64,
    stage: &'a Stage<'b>,
    b: usize,
    block: usize,
}

impl Kernel<'_> {
    /// Rows `[b·block, b·block + rows)` of the fused pass.
    #[inline(always)]
    fn block_body<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        args: BlockArgs<'_, '_>,
        target: [&mut [f64]; 4],
        wo: &mut [W4],
        po: &mut [f64],
        buf: &mut BlockBuffers,
    ) -> Result<f64, BadCell> {
        let BlockArgs {
            mode,
            w,
            t,
            dt,
            b,
            block,
            ..
        } = args;
        let (nr, nt) = (self.nr, self.nt);
        let two_d = nt > 1;
        let [m, mr, mt, e] = target;

        let j0 = b * block;
        let rows = m.len() / nr;
        let BlockBuffers {
            cur,
            next,
            g_lo,
            g_hi,
            sc,
        } = buf;
        self.reconstruct_row::<L>(mode, w, j0, t, dt, cur);
        if two_d {
            let jm = (j0 + nt - 1) % nt;
            self.reconstruct_row::<L>(mode, w, jm, t, dt, next);
            self.azimuthal_fluxes::<R>(next, cur, j0, sc, g_lo);
        }
        let mut rate: f64 = 0.0;
        for r in 0..rows {
            let j = j0 + r;
            if two_d {
                let jp = (j + 1) % nt;
                self.reconstruct_row::<L>(mode, w, jp, t, dt, next);
                self.azimuthal_fluxes::<R>(cur, next, jp, sc, g_hi);
            }
            let span = r * nr..(r + 1) * nr;
            let tgt = [
                &mut m[span.clone()],
                &mut mr[span.clone()],
                &mut mt[span.clone()],
                &mut e[span.clone()],
            ];
            let out = RowOut {
                w: &mut wo[span.clone()],
                nozzling_pressure: &mut po[span],
            };
            let rr = self.update_row::<R>(cur, g_lo, g_hi, j, dt, args.stage, sc, tgt, out)?;
            rate = rate.max(rr);
            std::mem::swap(cur, next);
            std::mem::swap(g_lo, g_hi);
        }
        Ok(rate)
    }

    #[inline(never)]
    fn block_plain<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        args: BlockArgs<'_, '_>,
        target: [&mut [f64]; 4],
        wo: &mut [W4],
        po: &mut [f64],
        buf: &mut BlockBuffers,
    ) -> Result<f64, BadCell> {
        self.block_body::<L, R>(args, target, wo, po, buf)
    }

    /// The same code compiled with AVX2 (4-wide batched Riemann solves and
    /// primitive recovery). IEEE add/mul/div/sqrt/min/max give the same bits
    /// at any vector width and no FMA contraction is enabled, so results are
    /// identical to [`Self::block_plain`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn block_avx2<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        args: BlockArgs<'_, '_>,
        target: [&mut [f64]; 4],
        wo: &mut [W4],
        po: &mut [f64],
        buf: &mut BlockBuffers,
    ) -> Result<f64, BadCell> {
        self.block_body::<L, R>(args, target, wo, po, buf)
    }
}
