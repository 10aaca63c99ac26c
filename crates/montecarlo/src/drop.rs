//! One drop: the network realisation and the SIR of each scheme on it.

use geometry::{Containing, Point2, Triangulation2, simplex};
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Gamma, Poisson};
use serde::{Deserialize, Serialize};
use stochgeo::{HeightLaw, Network};

/// How the CoMP set Φ0 of the typical user is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Scheme {
    /// The paper's scheme: the k nearest UAVs by horizontal distance (default k = 4).
    Proposed {
        /// CoMP set size.
        k: usize,
    },
    /// No CoMP: the nearest UAV by horizontal distance.
    WithoutComp,
    /// Conventional CoMP: the n UAVs of largest instantaneous received power d^{−α}‖h‖²
    /// (CSI-based exhaustive search).
    Conventional {
        /// CoMP set size.
        n: usize,
    },
    /// The n nearest UAVs in 3D distance (largest mean received power).
    Nearest3d {
        /// CoMP set size.
        n: usize,
    },
    /// The three UAVs whose projected Delaunay triangle contains the user (Fig. 2).
    DelaunayTriangle,
}

impl Scheme {
    /// CoMP set size.
    pub fn size(&self) -> usize {
        match self {
            Self::Proposed { k } => *k,
            Self::WithoutComp => 1,
            Self::Conventional { n } | Self::Nearest3d { n } => *n,
            Self::DelaunayTriangle => 3,
        }
    }

    /// Stable name: `proposed`, `without`, `conventional{n}`, `nearest3d{n}`, `delaunay`
    /// (`proposed{k}` for k ≠ 4).
    pub fn name(&self) -> String {
        match self {
            Self::Proposed { k: 4 } => "proposed".into(),
            Self::Proposed { k } => format!("proposed{k}"),
            Self::WithoutComp => "without".into(),
            Self::Conventional { n } => format!("conventional{n}"),
            Self::Nearest3d { n } => format!("nearest3d{n}"),
            Self::DelaunayTriangle => "delaunay".into(),
        }
    }

    /// Parses [`Self::name`].
    pub fn parse(s: &str) -> Option<Self> {
        let num = |p: &str| {
            s.strip_prefix(p)
                .and_then(|r| r.parse::<usize>().ok())
                .filter(|&n| n >= 1)
        };
        match s {
            "proposed" => Some(Self::Proposed { k: 4 }),
            "without" => Some(Self::WithoutComp),
            "delaunay" => Some(Self::DelaunayTriangle),
            _ => num("conventional")
                .map(|n| Self::Conventional { n })
                .or_else(|| num("nearest3d").map(|n| Self::Nearest3d { n }))
                .or_else(|| num("proposed").map(|k| Self::Proposed { k })),
        }
    }
}

/// One UAV of a drop, in the unit-rate coordinates of the analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DropUav {
    /// u = λπr² (dimensionless), increasing along the drop.
    pub u: f64,
    /// Height (m).
    pub h: f64,
    /// Azimuth (rad).
    pub phi: f64,
    /// d^{−α} (m^{−α}).
    pub path_gain: f64,
    /// Serving amplitude ‖h‖ (Nakagami-m).
    pub amplitude: f64,
    /// Interference power gain |g|² ~ Gamma(m, Ω/m).
    pub interference_gain: f64,
}

/// A full drop: every UAV in the disk, sorted by horizontal distance.
#[derive(Clone, Debug, Default)]
pub struct Drop {
    /// The UAVs, nearest (horizontally) first.
    pub uavs: Vec<DropUav>,
}

/// Signal power S, interference I and SIR of one scheme on one drop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DropSample {
    /// S = (Σ_{Φ0} d^{−α/2}‖h‖)².
    pub signal: f64,
    /// I = Σ_{∉Φ0} d^{−α}|g|².
    pub interference: f64,
}

impl DropSample {
    /// S / I (∞ when there is no interferer).
    pub fn sir(&self) -> f64 {
        self.signal / self.interference
    }
}

/// Samplers prepared once per run.
#[derive(Clone, Debug)]
pub(crate) struct Samplers {
    lambda_pi: f64,
    half_alpha: f64,
    u_max: f64,
    heights: HeightLaw,
    /// Integer m ≤ 8: Gamma(m) as −ln Π U (exact, cheaper than Marsaglia–Tsang).
    int_m: Option<u32>,
    gamma: Gamma<f64>,
    scale: f64,
    alpha4: bool,
}

impl Samplers {
    pub(crate) fn new(net: &Network) -> crate::Result<Self> {
        let f = net.fading();
        let u_max = net.mean_count();
        if !u_max.is_finite() {
            return Err(crate::Error::InvalidParameter {
                name: "region radius (m)",
                value: f64::INFINITY,
                valid: "finite: simulate on a disk",
            });
        }
        let int_m = (f.m.fract() == 0.0 && f.m <= 8.0).then_some(f.m as u32);
        Ok(Self {
            lambda_pi: net.lambda_pi(),
            half_alpha: net.alpha() / 2.0,
            u_max,
            heights: net.heights().clone(),
            int_m,
            gamma: Gamma::new(f.m, 1.0).expect("m >= 0.5 validated"),
            scale: f.omega / f.m,
            alpha4: net.alpha() == 4.0,
        })
    }

    #[inline]
    fn power_gain<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let g = match self.int_m {
            Some(m) => {
                let mut prod = 1.0;
                for _ in 0..m {
                    // (0, 1]: avoids ln 0.
                    prod *= 1.0 - rng.random::<f64>();
                }
                -prod.ln()
            }
            None => self.gamma.sample(rng),
        };
        g * self.scale
    }

    #[inline]
    fn path_gain(&self, u: f64, h: f64) -> f64 {
        let d2 = u / self.lambda_pi + h * h;
        if self.alpha4 {
            1.0 / (d2 * d2)
        } else {
            (-self.half_alpha * d2.ln()).exp()
        }
    }

    #[inline]
    fn height<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match &self.heights {
            HeightLaw::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            other => other.sample(rng),
        }
    }

    #[inline]
    fn exp1<R: Rng + ?Sized>(rng: &mut R) -> f64 {
        -(1.0 - rng.random::<f64>()).ln()
    }

    /// The full drop, by the ordered construction u_n = Σ E_i (an exact PPP on the disk).
    pub(crate) fn full_drop<R: Rng + ?Sized>(&self, rng: &mut R, drop: &mut Drop) {
        drop.uavs.clear();
        let mut u = 0.0;
        loop {
            u += Self::exp1(rng);
            if u > self.u_max {
                break;
            }
            let h = self.height(rng);
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let amplitude = self.power_gain(rng).sqrt();
            let interference_gain = self.power_gain(rng);
            drop.uavs.push(DropUav {
                u,
                h,
                phi,
                path_gain: self.path_gain(u, h),
                amplitude,
                interference_gain,
            });
        }
    }

    /// Fast path for `Proposed { k }`: k ordered distances, then a PPP on the annulus beyond.
    /// Returns `None` when the disk holds fewer than k UAVs.
    pub(crate) fn proposed_fast<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        k: usize,
    ) -> Option<DropSample> {
        let mut u = 0.0;
        let mut t = 0.0;
        for _ in 0..k {
            u += Self::exp1(rng);
            if u > self.u_max {
                return None;
            }
            let h = self.height(rng);
            t += self.path_gain(u, h).sqrt() * self.power_gain(rng).sqrt();
        }
        let rest = self.u_max - u;
        let n = Poisson::new(rest).map_or(0, |p| p.sample(rng) as u64);
        let mut i = 0.0;
        for _ in 0..n {
            let v = u + rest * rng.random::<f64>();
            let h = self.height(rng);
            i += self.path_gain(v, h) * self.power_gain(rng);
        }
        Some(DropSample {
            signal: t * t,
            interference: i,
        })
    }
}

fn select_smallest(keys: &[f64], n: usize, out: &mut Vec<usize>) {
    out.clear();
    out.extend(0..keys.len());
    if n < out.len() {
        out.select_nth_unstable_by(n - 1, |&a, &b| keys[a].total_cmp(&keys[b]).then(a.cmp(&b)));
        out.truncate(n);
    }
}

/// Evaluates `scheme` on a full drop. `None` if the drop holds too few UAVs for it (or, for the
/// Delaunay scheme, if the user is outside the hull).
pub(crate) fn evaluate(
    drop: &Drop,
    scheme: Scheme,
    lambda_pi: f64,
    total_interference: f64,
    scratch: &mut Vec<usize>,
    keys: &mut Vec<f64>,
) -> Option<DropSample> {
    let n = scheme.size();
    if drop.uavs.len() < n || n == 0 {
        return None;
    }
    let set: &[usize] = match scheme {
        Scheme::Proposed { k } => {
            scratch.clear();
            scratch.extend(0..k);
            scratch
        }
        Scheme::WithoutComp => {
            scratch.clear();
            scratch.push(0);
            scratch
        }
        Scheme::Conventional { n } => {
            keys.clear();
            keys.extend(
                drop.uavs
                    .iter()
                    .map(|x| -(x.path_gain * x.amplitude * x.amplitude)),
            );
            select_smallest(keys, n, scratch);
            scratch
        }
        Scheme::Nearest3d { n } => {
            keys.clear();
            keys.extend(drop.uavs.iter().map(|x| x.u / lambda_pi + x.h * x.h));
            select_smallest(keys, n, scratch);
            scratch
        }
        Scheme::DelaunayTriangle => {
            delaunay_set(drop, lambda_pi, scratch)?;
            scratch
        }
    };
    let mut t = 0.0;
    let mut own = 0.0;
    for &i in set {
        let x = &drop.uavs[i];
        t += x.path_gain.sqrt() * x.amplitude;
        own += x.path_gain * x.interference_gain;
    }
    // I = Σ_all − Σ_{Φ0}: the serving UAVs' interference gains are never used, so this is the
    // sum over the complement (to rounding; serving terms are a modest share of the total).
    Some(DropSample {
        signal: t * t,
        interference: (total_interference - own).max(0.0),
    })
}

/// The Delaunay triangle containing the origin, from the points inside a growing radius,
/// accepted only when its circumcircle lies inside that radius (so the points outside cannot
/// violate its empty-circle property: it is a triangle of the full triangulation).
fn delaunay_set(drop: &Drop, lambda_pi: f64, out: &mut Vec<usize>) -> Option<()> {
    let mut m = 32.min(drop.uavs.len());
    loop {
        let pts: Vec<Point2> = drop.uavs[..m]
            .iter()
            .map(|x| {
                let r = (x.u / lambda_pi).sqrt();
                Point2::new(r * x.phi.cos(), r * x.phi.sin())
            })
            .collect();
        let radius = (drop.uavs[m - 1].u / lambda_pi).sqrt();
        if let Ok(t) = Triangulation2::new(&pts)
            && let Containing::Triangle(ti) = t.containing(Point2::origin())
        {
            let [a, b, c] = t.triangles()[ti];
            if let Some(cc) = simplex::triangle_circumcenter(&pts[a], &pts[b], &pts[c]) {
                let rc = (cc - pts[a]).norm();
                if cc.coords.norm() + rc < radius || m == drop.uavs.len() {
                    out.clear();
                    out.extend([a, b, c]);
                    return Some(());
                }
            }
        }
        if m == drop.uavs.len() {
            return None;
        }
        m = (2 * m).min(drop.uavs.len());
    }
}

/// Simulates one drop and evaluates every scheme on it (common random numbers). Entries are
/// `None` for a scheme the drop cannot serve (too few UAVs).
///
/// # Errors
/// A network on the infinite plane.
pub fn simulate_drop<R: Rng + ?Sized>(
    net: &Network,
    schemes: &[Scheme],
    rng: &mut R,
) -> crate::Result<Vec<Option<DropSample>>> {
    let s = Samplers::new(net)?;
    let mut d = Drop::default();
    s.full_drop(rng, &mut d);
    Ok(evaluate_all(&s, &d, schemes, &mut Scratch::default()).to_vec())
}

/// Reusable buffers of the per-drop evaluation, so the Monte Carlo loop does not allocate.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    idx: Vec<usize>,
    keys: Vec<f64>,
    samples: Vec<Option<DropSample>>,
}

pub(crate) fn evaluate_all<'a>(
    s: &Samplers,
    d: &Drop,
    schemes: &[Scheme],
    scratch: &'a mut Scratch,
) -> &'a [Option<DropSample>] {
    let total: f64 = d
        .uavs
        .iter()
        .map(|x| x.path_gain * x.interference_gain)
        .sum();
    scratch.samples.clear();
    for &sc in schemes {
        let x = evaluate(
            d,
            sc,
            s.lambda_pi,
            total,
            &mut scratch.idx,
            &mut scratch.keys,
        );
        scratch.samples.push(x);
    }
    &scratch.samples
}
