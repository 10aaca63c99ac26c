//! The channel route's coverage and rate: E_T F_I(T²/γ − σ²) per conditioning node on T's
//! grids with the Richardson check and refinement, the conditioning rule in u_k or v_k, the
//! channel's own domain check, and the rate by the toolkit's threshold integral.

#[allow(clippy::wildcard_imports)]
use super::*;

impl Prepared<'_> {
    /// P(SINR > γ | u) for each threshold: the Richardson-extrapolated value of T's grids of
    /// n and 2n cells, accepted when the estimate |c₂ₙ − cₙ|/3 of the fine grid's error is
    /// ≤ [`MAX_GRID_ERROR`] at every threshold (≤ [`MAX_FINAL_GRID_ERROR`] after the last
    /// refinement); otherwise n doubles, up to
    /// [`GRID_REFINEMENTS`] times, then a typed error.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when the grid does not converge; the conditional laws' errors.
    pub(super) fn conditional_coverage(&self, u: f64, thresholds: &[f64]) -> Result<Vec<f64>> {
        let conditional = self.conditional(u)?;
        let mut cells = self.t_grid;
        let mut worst = f64::NAN;
        for attempt in 0..=GRID_REFINEMENTS {
            let (values, err) = self.coverage_on_grid(&conditional, thresholds, cells)?;
            let last = attempt == GRID_REFINEMENTS;
            if err <= MAX_GRID_ERROR || (last && err <= MAX_FINAL_GRID_ERROR) {
                return Ok(values);
            }
            worst = err;
            cells *= 2;
        }
        Err(Error::Quadrature {
            what: "channel route: coverage on T's grid (Richardson error estimate after the refinements)",
            value: u,
            error: worst,
        })
    }

    /// One attempt of [`Self::conditional_coverage`] on T's grids of `cells` and 2·`cells`:
    /// the extrapolated values and the largest error estimate.
    pub(super) fn coverage_on_grid(
        &self,
        (kth, inner, table): &(Vec<Scale>, Vec<Scale>, InterferenceLaw),
        thresholds: &[f64],
        cells: usize,
    ) -> Result<(Vec<f64>, f64)> {
        let ch = self.net.channel();
        let n_ant = ch.antennas() as f64;
        let omega = self.net.fading().omega;
        let sigma2 = ch.normalized_noise();
        let laws: Vec<AmplitudeLaw> = self
            .states
            .laws
            .iter()
            .map(|s| AmplitudeLaw::new(s.m(), n_ant, omega))
            .collect();
        // T's law on grids of n and 2n cells: the coverage converges as dt² (cell-midpoint
        // rounding of each term, a variance k·dt²/12), so c₂ₙ + (c₂ₙ − cₙ)/3 removes the leading
        // term and |c₂ₙ − cₙ|/3 estimates the error of c₂ₙ (checked below).
        let [coarse, fine] = self.serving_law(kth, inner, &laws, cells)?;
        let half_k = 0.5 * self.net.k() as f64;
        // The first cell of each piece below which its mass is < 1e-14 (skipped).
        let first = |p: &Piece| {
            let mut cum = 0.0;
            p.masses
                .iter()
                .position(|&m| {
                    cum += m;
                    cum > 1e-14
                })
                .unwrap_or(0)
        };
        let t_lo = coarse
            .iter()
            .chain(&fine)
            .map(|p| (first(p) as f64 + half_k) * p.dt)
            .fold(f64::INFINITY, f64::min);
        let t_max = coarse
            .iter()
            .chain(&fine)
            .map(|p| (p.masses.len() as f64 + half_k) * p.dt)
            .fold(0.0, f64::max);
        let pos: Vec<f64> = thresholds.iter().copied().filter(|&g| g > 0.0).collect();
        if pos.is_empty() {
            return Ok((vec![1.0; thresholds.len()], 0.0));
        }
        let (gmin, gmax) = pos
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
        let void = (-table.count()).exp();
        let (e_i, var_i) = table.moments();
        let y_floor = 1e-9 * e_i;
        let y_lo = (t_lo * t_lo / gmax - sigma2).max(y_floor);
        let y_hi = (t_max * t_max / gmin - sigma2).max(y_lo * std::f64::consts::E);
        // Trim the grid to where F_I moves: decades around E[I] until F_I is within 1e-9 of
        // its void probability (below) or of 1 (above); F_I is monotone, so beyond those the
        // clamped ends are within 1e-9 (at most 12 extra inversions each way).
        let (mut y_lo, mut y_hi) = (y_lo, y_hi);
        if e_i > 0.0 {
            let mut y = e_i;
            for _ in 0..12 {
                y *= 10.0;
                if y >= y_hi || table.cdf(y)? > 1.0 - 1e-9 {
                    y_hi = y_hi.min(y);
                    break;
                }
            }
            let mut y = e_i;
            for _ in 0..12 {
                y /= 10.0;
                if y <= y_lo || table.cdf(y)? < void + 1e-9 {
                    y_lo = y_lo.max(y);
                    break;
                }
            }
            y_hi = y_hi.max(y_lo * std::f64::consts::E);
        }
        // Without interferers (E[I] = 0: e.g. the strongest association's far conditioning
        // counts) F_I = 1 on y > 0 and the sums below never read the grid: a placeholder.
        let (ly_lo, ly_hi) = if e_i > 0.0 {
            (y_lo.ln(), y_hi.ln())
        } else {
            (0.0, 1.0)
        };
        // The exact route's lattice rule: ≥ 8 points per unit of ln y, more where I is
        // concentrated about its mean (the Hermite error grows like (step/width)⁴).
        let per_unit = y_points_per_unit(e_i, var_i);
        let span = (ly_hi - ly_lo) * per_unit;
        if !(span.is_finite() && span <= MAX_Y_POINTS as f64) {
            return Err(Error::Quadrature {
                what: "channel route: the F_I grid in ln y would exceed its point budget",
                value: span,
                error: f64::NAN,
            });
        }
        let ny = span.ceil().max(Y_GRID as f64) as usize;
        let dy = (ly_hi - ly_lo) / (ny - 1) as f64;
        let cdf: Vec<f64> = if e_i > 0.0 {
            (0..ny)
                .map(|i| {
                    let v = table.cdf((ly_lo + i as f64 * dy).exp())?;
                    checked_probability("channel route: F_I on its grid", v)
                })
                .collect::<Result<_>>()?
        } else {
            vec![1.0; ny]
        };
        // E_T F_I(T²/g − σ²) per piece. y_j = t_j²/g − σ² increases with j, so the cells split
        // into runs where F_I is one constant — 0 (y ≤ 0), the void probability (y < y_floor),
        // the clamped ends of the grid — summed from prefix sums of the masses, and the run
        // inside the grid, the only one that needs the interpolant (cubic Hermite with the
        // slopes computed once: the values of `interp`, to rounding).
        let cdf_at = Hermite::new(ly_lo, dy, &cdf);
        let (below, above) = (cdf[0], cdf[ny - 1]);
        let prefix: Vec<Vec<f64>> = [&coarse, &fine]
            .iter()
            .flat_map(|ps| ps.iter())
            .map(|p| {
                let mut acc = 0.0;
                std::iter::once(0.0)
                    .chain(p.masses.iter().map(|&m| {
                        acc += m;
                        acc
                    }))
                    .collect()
            })
            .collect();
        let sum = |pieces: &[Piece], pre: &[Vec<f64>], g: f64| -> f64 {
            pieces
                .iter()
                .zip(pre)
                .map(|(p, pre)| {
                    let y_of = |j: usize| {
                        let t = (j as f64 + half_k) * p.dt;
                        t * t / g - sigma2
                    };
                    let n = p.masses.len();
                    // The first cell at or after `from` where `reached(y_j)` holds (y_j
                    // increases with j, so `reached` switches once).
                    let first_at = |from: usize, reached: &dyn Fn(f64) -> bool| {
                        let (mut lo, mut hi) = (from, n);
                        while lo < hi {
                            let mid = lo + (hi - lo) / 2;
                            if reached(y_of(mid)) {
                                hi = mid;
                            } else {
                                lo = mid + 1;
                            }
                        }
                        lo
                    };
                    let lowest = first(p);
                    let a = first_at(lowest, &|y| y > 0.0);
                    let base = if e_i <= 0.0 {
                        pre[n] - pre[a]
                    } else {
                        let b = first_at(a, &|y| y >= y_floor);
                        let c = first_at(b, &|y| y >= y_lo);
                        let d = first_at(c, &|y| y >= y_hi);
                        let run = |lo: usize, hi: usize| pre[hi] - pre[lo];
                        let inside: f64 = (c..d)
                            .map(|j| p.masses[j] * cdf_at.eval(y_of(j).ln()).clamp(0.0, 1.0))
                            .sum();
                        void * run(a, b) + below * run(b, c) + inside + above * run(d, n)
                    };
                    if sigma2 <= 0.0 {
                        return base;
                    }
                    // With noise F_I(t²/g − σ²) jumps at t* = √(gσ²), from 0 to at least the
                    // void probability (to 1 without interferers). Counted per cell at its
                    // lattice point, the jump gives an O(dt) sawtooth in g (T's cells are a
                    // lattice), which the Richardson step then misjudges; as in the rest of
                    // the sum, each cell's mass stands for a uniform spread over
                    // [t_j − dt/2, t_j + dt/2), so the cell holding t* counts only its share
                    // above t* (at F's value at the cell's top): second order in dt again.
                    let t_star = (g * sigma2).sqrt();
                    let cell = (t_star / p.dt - half_k + 0.5).floor();
                    if !(cell >= lowest as f64 && cell < n as f64) {
                        return base;
                    }
                    let cj = cell as usize;
                    let value_at = |y: f64| {
                        if y <= 0.0 {
                            0.0
                        } else if e_i <= 0.0 {
                            1.0
                        } else if y < y_floor {
                            void
                        } else if y < y_lo {
                            below
                        } else if y >= y_hi {
                            above
                        } else {
                            cdf_at.eval(y.ln()).clamp(0.0, 1.0)
                        }
                    };
                    let top = (cell + half_k + 0.5) * p.dt;
                    let share = ((top - t_star) / p.dt).clamp(0.0, 1.0);
                    let counted = p.masses[cj] * value_at(y_of(cj));
                    base - counted + p.masses[cj] * value_at(top * top / g - sigma2) * share
                })
                .sum()
        };
        let (pre_coarse, pre_fine) = prefix.split_at(coarse.len());
        let mut worst: f64 = 0.0;
        let values = thresholds
            .iter()
            .map(|&g| {
                if g <= 0.0 {
                    return 1.0;
                }
                let (c1, c2) = (sum(&coarse, pre_coarse, g), sum(&fine, pre_fine, g));
                let err = (c2 - c1).abs() / 3.0;
                worst = if err.is_nan() {
                    f64::NAN
                } else {
                    worst.max(err)
                };
                c2 + (c2 - c1) / 3.0
            })
            .collect();
        Ok((values, worst))
    }

    /// Conditioning nodes (u, weight) on [0, min(k + 12√k + 20, λπR²)]: [`U_PANELS`] panels
    /// graded as (i/P)³, [`U_POINTS`] Gauss points each; under the strongest association a
    /// panel is split at every breakpoint of [`Self::strongest_breaks`].
    ///
    pub(super) fn u_nodes(&self) -> Vec<(f64, f64)> {
        let kf = self.net.k() as f64;
        let u_top = (kf + 12.0 * kf.sqrt() + 20.0).min(self.net.mean_count());
        let gl = GaussLegendre::new(U_POINTS);
        let edge = |i: usize| u_top * (i as f64 / U_PANELS as f64).powi(3);
        let breaks = self.strongest_breaks(u_top);
        let mut out = Vec::new();
        for p in 0..U_PANELS {
            let (a, b) = (edge(p), edge(p + 1));
            let mut pts = vec![a];
            pts.extend(breaks.iter().copied().filter(|&v| v > a && v < b));
            pts.push(b);
            for w in pts.windows(2) {
                out.extend(gl.on(w[0], w[1]));
            }
        }
        out
    }

    /// Under the strongest association, the conditioning counts v in (0, u_top) at which the
    /// conditional laws given v are not smooth (sorted; empty for the nearest association).
    ///
    /// Why: the k-th strongest's state law and the serving/interferer laws given g = g(v) are
    /// integrals over the (h, w) region of each state cut by w = w*(g). That region changes
    /// shape when w* passes h² or R² + h² at an end (or knot) of the height law: the
    /// LoS-or-NLoS weight of the k-th strongest then jumps (fixed height) or kinks (a spread).
    /// Where the states' gain ranges do not overlap — high-rise urban, where NLoS links are
    /// ~30 dB down — the k-th strongest switches from LoS to NLoS at v = Λ_LoS(disk), inside
    /// the Gamma(k) mass, and 5 Gauss points across that step were the 1–2 % disagreement with
    /// simulation recorded in docs/reproduction.md. The breakpoints are
    /// v = Λ(G > G_ξ(w)) for w ∈ {h², R² + h²}, h the ends and knots of the height law.
    pub(super) fn strongest_breaks(&self, u_top: f64) -> Vec<f64> {
        if self.net.channel().association() != Association::StrongestAverage {
            return Vec::new();
        }
        let (hmin, hmax) = self.net.heights().range();
        let mut hs = vec![hmin, hmax];
        hs.extend(self.height_pieces.iter().map(|p| p.0));
        let mut out: Vec<f64> = Vec::new();
        for xi in 0..self.states.laws.len() {
            for &h in &hs {
                for w in [h * h, self.big_r2 + h * h] {
                    if w <= 0.0 {
                        continue;
                    }
                    let v = self.count_stronger(self.gain(xi, w));
                    if v > 0.0 && v < u_top {
                        out.push(v);
                    }
                }
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
        out
    }

    /// E over the conditioning variable ~ Gamma(k, 1) on [0, min(top, λπR²)].
    pub(super) fn coverage_curve(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let kf = self.net.k() as f64;
        let lg = ln_gamma(kf);
        let u_nodes = self.u_nodes();
        let per_node: Vec<Result<Vec<f64>>> = u_nodes
            .par_iter()
            .map(|&(u, _)| self.conditional_coverage(u, thresholds))
            .collect();
        let mut total = vec![0.0; thresholds.len()];
        for (&(u, w), c) in u_nodes.iter().zip(per_node) {
            let d = ((kf - 1.0) * u.ln() - u - lg).exp();
            for (t, ci) in total.iter_mut().zip(c?) {
                *t += w * d * ci;
            }
        }
        Ok(total.into_iter().map(|x| x.clamp(0.0, 1.0)).collect())
    }
}

/// What the channel route needs beyond the exact route's domain (checked by the evaluator):
/// heights above 0 where the serving path gains would be unbounded.
///
/// # Errors
/// [`Error::InvalidParameter`] for zero heights with k > 1 or the strongest association.
pub(crate) fn check_channel(net: &Network) -> Result<()> {
    let hmin = net.heights().range().0;
    let zero_h = hmin == 0.0;
    if zero_h && (net.k() > 1 || net.channel().association() == Association::StrongestAverage) {
        return Err(Error::InvalidParameter {
            name: "Hmin (m) for the channel route",
            value: 0.0,
            valid: "> 0 when k > 1 or with the strongest association (unbounded path gains)",
        });
    }
    Ok(())
}

/// The top of the rate's threshold integral in t = ln(1 + x): 20 (SIR, 87 dB), or with noise
/// ln(1 + T_max²/σ²) rounded up (clamped to [1, 60]), T_max the sum of k amplitude bounds
/// (quantile 1 − 1e-16) at the largest path gain (overhead at Hmin): SINR ≤ T²/σ².
pub(super) fn rate_top(net: &Network) -> u32 {
    let sigma2 = net.channel().normalized_noise();
    if sigma2 == 0.0 {
        return 20;
    }
    let laws = States::new(net).laws;
    let hmin = net.heights().range().0.max(1e-3);
    let g_max = laws
        .iter()
        .map(|s| s.path_gain(hmin * hmin))
        .fold(0.0, f64::max);
    let n = net.channel().antennas() as f64;
    let b = laws
        .iter()
        .map(|s| AmplitudeLaw::new(s.m(), n, net.fading().omega).bound())
        .fold(0.0, f64::max);
    let t = net.k() as f64 * g_max.sqrt() * b;
    (t * t / sigma2).ln_1p().clamp(1.0, 60.0).ceil() as u32
}

impl Network {
    /// Coverage P(SINR > γ) at linear thresholds for a non-default channel (exact route; the
    /// evaluator has checked the domain).
    ///
    /// # Errors
    /// The plane, numerical self-checks.
    pub(crate) fn channel_coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        Prepared::new(self)?.coverage_curve(thresholds)
    }

    /// Ergodic rate E[ln(1 + SINR)] (nats) for a non-default channel: the toolkit's threshold
    /// integral R = ∫₀^{τ_end} P(SINR > e^τ − 1) dτ ([`threshold_integral`]: panels graded
    /// towards τ = 0, unit panels above, all thresholds in one pass) with its tail check:
    /// τ_end = 20 (SIR, 87 dB), extended to 50 when P(SINR > e^20 − 1) > 1e-6, or with noise
    /// the largest SINR on T's grid ([`rate_top`]); refused when the coverage at τ_end is still
    /// above 1e-6. Accuracy: that of the coverage times τ_end plus ≤ 1e-7 nats of quadrature.
    ///
    /// # Errors
    /// As [`Self::channel_coverage`]; [`Error::Quadrature`] when the tail is not resolved.
    pub(crate) fn channel_ergodic_rate(&self) -> Result<f64> {
        let prep = Prepared::new(self)?;
        let t_top = rate_top(self);
        let curve = |th: &[f64]| prep.coverage_curve(th);
        let (mut rate, mut tail) = threshold_integral(t_top, curve)?;
        if tail > RATE_TAIL_TOLERANCE && t_top < 50 {
            (rate, tail) = threshold_integral(50, curve)?;
        }
        check_rate_tail(
            "channel ergodic rate: P(SINR > e^τ_end − 1) is above 1e-6, the tail is not resolved",
            tail,
        )?;
        checked_rate("channel ergodic rate", rate)
    }
}
