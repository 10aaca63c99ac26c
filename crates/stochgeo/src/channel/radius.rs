//! Al-Hourani's single-UAV coverage radius and optimal altitude (IEEE WCL 2014, Eq. (4)–(6),
//! (12)) from the mean path loss of a LoS/NLoS or aerial channel.

use crate::channel::{Channel, Propagation};
use crate::error::check;
use crate::{Error, Result};

impl Channel {
    /// The mean path loss in dB of Al-Hourani et al. (2014), Eq. (4)–(6), for a UAV at height
    /// h and horizontal distance r (m): FSPL(1 m) + P_LoS·(10α_LoS log₁₀d + η_LoS) +
    /// (1 − P_LoS)(10α_NLoS log₁₀d + η_NLoS) (dB), d = √(r² + (h − h_u)²) with the handset
    /// height h_u. With α = 2 this is their 20 log₁₀(4πfd/c) + P_LoS η_LoS + P_NLoS η_NLoS.
    /// For a 3GPP aerial channel the same mean over the states of TR 36.777's path losses.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] without noise (no carrier frequency) or for a single-state
    /// channel.
    pub fn mean_path_loss_db(&self, h: f64, r: f64) -> Result<f64> {
        let refused = || Error::InvalidParameter {
            name: "channel for the mean path loss",
            value: f64::NAN,
            valid: "a LoS/NLoS channel with a link budget (noise: carrier frequency)",
        };
        let noise = self.noise().ok_or_else(refused)?;
        let d = (h - self.handset_height()).hypot(r);
        let p = self.state_probability(0, r, h);
        let (l_los, l_nlos) = match self.propagation() {
            Propagation::Single => return Err(refused()),
            Propagation::LosNlos { los, nlos, .. } => {
                let l = |s: &crate::LinkState| 10.0 * s.alpha() * d.log10() + s.excess_loss_db();
                (l(los), l(nlos))
            }
            Propagation::Aerial { scenario, .. } => (
                scenario.path_loss_db(true, d, h),
                scenario.path_loss_db(false, d, h),
            ),
        };
        Ok(noise.reference_loss_db() + p * l_los + (1.0 - p) * l_nlos)
    }

    /// The single-UAV coverage radius of Al-Hourani et al. (2014): the largest horizontal
    /// distance R (m) at which the mean path loss ([`Self::mean_path_loss_db`]) of a UAV at
    /// height h (m) is at most `max_path_loss_db`; 0 if even r = 0 exceeds it.
    ///
    /// Method: the path loss is scanned outward on a geometric grid (factor 1.01) to its first
    /// crossing, then bisected to 1e-9 relative (80 halvings). Bounded loops: the scan stops at
    /// 1e7 m.
    ///
    /// # Errors
    /// As [`Self::mean_path_loss_db`]; h ≤ 0.
    pub fn coverage_radius(&self, h: f64, max_path_loss_db: f64) -> Result<f64> {
        check("UAV altitude h (m)", h, h > 0.0, "> 0 and finite")?;
        let over =
            |r: f64| -> Result<bool> { Ok(self.mean_path_loss_db(h, r)? > max_path_loss_db) };
        if over(0.0)? {
            return Ok(0.0);
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        while !over(hi)? {
            lo = hi;
            hi *= 1.01;
            if hi > 1e7 {
                return Err(Error::InvalidParameter {
                    name: "maximum path loss (dB)",
                    value: max_path_loss_db,
                    valid: "reached within 1e7 m",
                });
            }
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if over(mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok(lo)
    }

    /// The altitude (m) maximising [`Self::coverage_radius`], with that radius (m): golden-
    /// section search on [1, 10 000] m (120 steps, to ~1e-9 relative), after a coarse scan
    /// (the radius is unimodal in h in Al-Hourani's analysis).
    ///
    /// # Errors
    /// As [`Self::coverage_radius`].
    pub fn optimal_altitude(&self, max_path_loss_db: f64) -> Result<(f64, f64)> {
        let f = |h: f64| self.coverage_radius(h, max_path_loss_db);
        let mut best = (1.0, f(1.0)?);
        let mut h = 1.0;
        while h < 10_000.0 {
            h *= 1.05;
            let r = f(h)?;
            if r > best.1 {
                best = (h, r);
            }
        }
        let (mut a, mut b) = (best.0 / 1.05, best.0 * 1.05);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..120 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if f(c)? > f(d)? {
                b = d;
            } else {
                a = c;
            }
        }
        let h = 0.5 * (a + b);
        Ok((h, f(h)?))
    }
}
