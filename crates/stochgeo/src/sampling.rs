//! Sampling of the point processes, as pure functions of an `Rng`.

use crate::network::{HeightLaw, Network, Region};
use crate::{Error, Result};
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Poisson};

/// One UAV: planar position (m) and height (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uav {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Height h (m).
    pub h: f64,
}

impl Uav {
    /// Horizontal distance to the origin (m).
    pub fn horizontal_distance(&self) -> f64 {
        self.x.hypot(self.y)
    }
    /// 3D distance to the typical user at the origin (m).
    pub fn distance(&self) -> f64 {
        (self.x * self.x + self.y * self.y + self.h * self.h).sqrt()
    }
}

impl HeightLaw {
    /// Draws one height (m). Uniform: inverse CDF; tabulated: exact inverse CDF of the
    /// piecewise-linear density (the panel masses were accumulated once at construction; two
    /// uniforms a draw, no rejection loop).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self {
            Self::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            Self::Fixed(h) => *h,
            Self::Tabulated(t) => {
                let u = rng.random::<f64>();
                t.quantile(u, rng.random::<f64>())
            }
        }
    }
}

/// Samples the marked PPP of the network on its disk: a Poisson(λπR²) count, uniform positions
/// in the disk, i.i.d. heights.
///
/// # Errors
/// [`Error::InvalidParameter`] if the network's region is the infinite plane.
pub fn sample_disk<R: Rng + ?Sized>(net: &Network, rng: &mut R) -> Result<Vec<Uav>> {
    let Region::Disk { radius } = net.region() else {
        return Err(Error::InvalidParameter {
            name: "region",
            value: f64::INFINITY,
            valid: "a disk to sample from (the plane is infinite)",
        });
    };
    let n = Poisson::new(net.mean_count()).map_or(0, |p| p.sample(rng) as usize);
    Ok((0..n)
        .map(|_| {
            let r = radius * rng.random::<f64>().sqrt();
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            Uav {
                x: r * phi.cos(),
                y: r * phi.sin(),
                h: net.heights().sample(rng),
            }
        })
        .collect())
}

/// Samples a homogeneous 3D PPP of density `lambda3` (per m³) in the box `[lo, hi]` (m); a
/// height-limited slab is the box `[−L, L]² × [Hmin, Hmax]`.
///
/// # Errors
/// Non-positive density or an empty box.
pub fn sample_ppp3_box<R: Rng + ?Sized>(
    lambda3: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    rng: &mut R,
) -> Result<Vec<[f64; 3]>> {
    crate::error::check(
        "3D density (per m³)",
        lambda3,
        lambda3 > 0.0,
        "> 0 and finite",
    )?;
    let mut vol = 1.0;
    for d in 0..3 {
        crate::error::check(
            "box extent (m)",
            hi[d] - lo[d],
            hi[d] > lo[d],
            "hi > lo in every axis",
        )?;
        vol *= hi[d] - lo[d];
    }
    let n = Poisson::new(lambda3 * vol).map_or(0, |p| p.sample(rng) as usize);
    Ok((0..n)
        .map(|_| std::array::from_fn(|d| lo[d] + (hi[d] - lo[d]) * rng.random::<f64>()))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn disk_sample_count_and_heights() {
        let net = Network::builder().build().unwrap();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let mut total = 0usize;
        let drops = 400;
        for _ in 0..drops {
            let u = sample_disk(&net, &mut rng).unwrap();
            assert!(
                u.iter()
                    .all(|u| u.horizontal_distance() <= 3000.0 && (50.0..=300.0).contains(&u.h))
            );
            total += u.len();
        }
        // Mean count λπR² = 452.4; Poisson SE of the mean over 400 drops ≈ 1.06.
        let mean = total as f64 / f64::from(drops);
        assert!(
            (mean - net.mean_count()).abs() < 4.0 * (net.mean_count() / f64::from(drops)).sqrt()
        );
        let plane = Network::builder().region(Region::Plane).build().unwrap();
        assert!(sample_disk(&plane, &mut rng).is_err());
        let b = sample_ppp3_box(1e-3, [0.0; 3], [10.0, 10.0, 10.0], &mut rng).unwrap();
        assert!(b.iter().all(|p| p.iter().all(|c| (0.0..10.0).contains(c))));
    }

    /// Tabulated draws: a triangle on [50, 150] m (peak at 100) followed by a zero-mass panel
    /// to 300 m: mean 100 m, variance 50²/6 m², no draw beyond 150 m.
    #[test]
    fn tabulated_draws_follow_the_density() {
        let law = HeightLaw::tabulated(vec![50.0, 100.0, 150.0, 300.0], vec![0.0, 2.0, 0.0, 0.0])
            .unwrap();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(11);
        let n = 20_000;
        let draws: Vec<f64> = (0..n).map(|_| law.sample(&mut rng)).collect();
        assert!(draws.iter().all(|h| (50.0..=150.0).contains(h)));
        // Symmetric triangle of half-width a = 50: variance a²/6.
        let sd = (50.0f64 * 50.0 / 6.0).sqrt();
        let mean = draws.iter().sum::<f64>() / f64::from(n);
        assert!(
            (mean - 100.0).abs() < 4.0 * sd / f64::from(n).sqrt(),
            "mean {mean}"
        );
        // P(H <= 75) = 1/8 for the triangle (closed form), binomial 4σ.
        let p = draws.iter().filter(|&&h| h <= 75.0).count() as f64 / f64::from(n);
        let se = (0.125f64 * 0.875 / f64::from(n)).sqrt();
        assert!((p - 0.125).abs() < 4.0 * se, "P(H <= 75) = {p}");
    }
}
