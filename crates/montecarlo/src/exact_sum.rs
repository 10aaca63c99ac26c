//! An exact sum of `f64` values over the whole exponent range (a small superaccumulator), so
//! that estimates merge associatively *and* commutatively: any grouping and order of the same
//! terms gives the same bits.
//!
//! Representation: a signed integer N with the sum = N · 2⁻¹⁰⁷⁴ (2⁻¹⁰⁷⁴ is the smallest
//! subnormal, so every finite double is an integer multiple of it), held as [`LIMBS`] signed
//! 64-bit limbs of 32-bit digits, limb i weighing 2^(32 i). Adding a double touches three limbs
//! (its 53-bit mantissa shifted by up to 31 bits spans at most 85 bits); carries are deferred and
//! propagated every [`CARRY_EVERY`] additions, before a merge and before reading. A non-finite
//! term (never produced by the engine for valid input, but possible for a square that overflows)
//! sets a flag instead: the sum then has no value, and the estimate accessor reports it.
//!
//! Reading is correctly rounded (round to nearest, ties to even): the top 96 bits of |N| with a
//! sticky bit for the rest are converted by Rust's correctly rounded `u128 → f64`, then scaled by
//! an exact power of two.

use std::fmt::Write as _;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Number of limbs: the largest double 2¹⁰²⁴ is 2²⁰⁹⁸ units of 2⁻¹⁰⁷⁴ (limb 65), and 2 more
/// limbs absorb the carries of 2⁶⁴ additions.
const LIMBS: usize = 68;
/// Additions between carry propagations: each adds < 2³² to a limb, so 2³⁰ of them keep every
/// limb far below i64's range.
const CARRY_EVERY: u32 = 1 << 30;
const DIGIT: i64 = 1 << 32;

/// An exact sum of doubles (see the module documentation).
#[derive(Clone, Debug)]
pub(crate) struct ExactSum {
    limbs: [i64; LIMBS],
    pending: u32,
    non_finite: bool,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self {
            limbs: [0; LIMBS],
            pending: 0,
            non_finite: false,
        }
    }
}

impl ExactSum {
    /// Adds `x` exactly (a non-finite `x` marks the sum as having no value).
    #[inline]
    pub(crate) fn add(&mut self, x: f64) {
        if !x.is_finite() {
            self.non_finite = true;
            return;
        }
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as usize;
        let frac = bits & ((1 << 52) - 1);
        // x = ±mant · 2^(p − 1074).
        let (mant, p) = if exp == 0 {
            (frac, 0)
        } else {
            (frac | (1 << 52), exp - 1)
        };
        if mant == 0 {
            return; // ±0 adds nothing (and so the sum is never −0).
        }
        let (i, s) = (p / 32, p % 32);
        let v = u128::from(mant) << s;
        let d = [
            (v as u64 & 0xffff_ffff) as i64,
            ((v >> 32) as u64 & 0xffff_ffff) as i64,
            (v >> 64) as i64,
        ];
        if bits >> 63 == 0 {
            self.limbs[i] += d[0];
            self.limbs[i + 1] += d[1];
            self.limbs[i + 2] += d[2];
        } else {
            self.limbs[i] -= d[0];
            self.limbs[i + 1] -= d[1];
            self.limbs[i + 2] -= d[2];
        }
        self.pending += 1;
        if self.pending >= CARRY_EVERY {
            self.carry();
        }
    }

    /// Propagates carries: limbs 0..LIMBS−1 in [0, 2³²), the top limb signed. This form is
    /// unique for each N.
    fn carry(&mut self) {
        let mut c = 0i64;
        for l in &mut self.limbs[..LIMBS - 1] {
            let v = *l + c;
            *l = v.rem_euclid(DIGIT);
            c = v.div_euclid(DIGIT);
        }
        self.limbs[LIMBS - 1] += c;
        self.pending = 0;
    }

    fn canonical(&self) -> Self {
        let mut c = self.clone();
        c.carry();
        c
    }

    /// Adds another exact sum (exact, associative and commutative).
    pub(crate) fn merge(&mut self, o: &Self) {
        self.carry();
        let o = o.canonical();
        for (a, b) in self.limbs.iter_mut().zip(&o.limbs) {
            *a += b;
        }
        self.non_finite |= o.non_finite;
        self.carry();
    }

    /// The sum rounded to the nearest double; `None` if a term was non-finite or the sum
    /// overflows the double range.
    pub(crate) fn value(&self) -> Option<f64> {
        if self.non_finite {
            return None;
        }
        let c = self.canonical();
        let neg = c.limbs[LIMBS - 1] < 0;
        let mag = magnitude_digits(&c.limbs, neg);
        let Some(t) = mag.iter().rposition(|&d| d != 0) else {
            return Some(0.0);
        };
        let base = t.saturating_sub(2);
        let mut window = 0u128;
        for j in (base..=t).rev() {
            window = (window << 32) | u128::from(mag[j]);
        }
        if mag[..base].iter().any(|&d| d != 0) {
            window |= 1; // sticky: ≥ 2⁶⁴ here, so bit 0 lies far below the rounding position
        }
        let x = if base == 0 && window < 1 << 52 {
            // A subnormal (or tiny normal) value: exactly N units of 2⁻¹⁰⁷⁴.
            f64::from_bits(window as u64)
        } else {
            // window ≥ 2⁵²: the product is a normal double, so scaling by 2^e is exact and
            // the cast is the only rounding.
            let e = 32 * base as i64 - 1074;
            if e > 1023 {
                return None;
            }
            (window as f64) * pow2(e)
        };
        if !x.is_finite() {
            return None;
        }
        Some(if neg { -x } else { x })
    }

    /// The canonical text form: `"overflow"` for a sum with a non-finite term, otherwise N in
    /// hexadecimal with an optional `-` (sum = N · 2⁻¹⁰⁷⁴), e.g. `"10000000000000"` for 2⁻¹⁰²².
    fn to_text(&self) -> String {
        if self.non_finite {
            return "overflow".into();
        }
        let c = self.canonical();
        let neg = c.limbs[LIMBS - 1] < 0;
        let mag = magnitude_digits(&c.limbs, neg);
        let Some(t) = mag.iter().rposition(|&d| d != 0) else {
            return "0".into();
        };
        let mut s = String::with_capacity(8 * (t + 1) + 1);
        if neg {
            s.push('-');
        }
        let _ = write!(s, "{:x}", mag[t]);
        for d in mag[..t].iter().rev() {
            let _ = write!(s, "{d:08x}");
        }
        s
    }

    fn from_text(text: &str) -> Result<Self, String> {
        if text == "overflow" {
            return Ok(Self {
                non_finite: true,
                ..Self::default()
            });
        }
        let (neg, hex) = match text.strip_prefix('-') {
            Some(h) => (true, h),
            None => (false, text),
        };
        // At most 2¹²⁸·2¹⁰²⁴ in magnitude (2⁶⁴ sums of the largest doubles, with margin).
        const MAX_HEX: usize = (2098 + 128) / 4;
        if hex.is_empty()
            || hex.len() > MAX_HEX
            || !hex
                .bytes()
                .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
            || (hex.len() > 1 && hex.starts_with('0'))
            || (neg && hex == "0")
        {
            return Err(format!(
                "exact sum {text:?}: must be \"overflow\" or a canonical lower-case hexadecimal \
                 integer of at most {MAX_HEX} digits with an optional '-'"
            ));
        }
        let mut s = Self::default();
        let bytes = hex.as_bytes();
        for (i, chunk) in bytes.rchunks(8).enumerate() {
            let digit = i64::from_str_radix(std::str::from_utf8(chunk).expect("ascii"), 16)
                .expect("validated hex");
            s.limbs[i] = if neg { -digit } else { digit };
        }
        s.carry();
        Ok(s)
    }
}

/// |N| as 32-bit digits (LIMBS + 1 of them: the top limb may exceed 32 bits).
fn magnitude_digits(limbs: &[i64; LIMBS], neg: bool) -> [u32; LIMBS + 1] {
    let mut m = *limbs;
    if neg {
        for l in &mut m {
            *l = -*l;
        }
        let mut c = 0i64;
        for l in &mut m[..LIMBS - 1] {
            let v = *l + c;
            *l = v.rem_euclid(DIGIT);
            c = v.div_euclid(DIGIT);
        }
        m[LIMBS - 1] += c;
    }
    let mut d = [0u32; LIMBS + 1];
    for (o, l) in d.iter_mut().zip(&m[..LIMBS - 1]) {
        *o = *l as u32;
    }
    let top = m[LIMBS - 1] as u64; // ≥ 0 here
    d[LIMBS - 1] = top as u32;
    d[LIMBS] = (top >> 32) as u32;
    d
}

/// 2^e exactly, for e in [−1074, 1023].
fn pow2(e: i64) -> f64 {
    debug_assert!((-1074..=1023).contains(&e));
    if e >= -1022 {
        f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (e + 1074))
    }
}

impl PartialEq for ExactSum {
    fn eq(&self, o: &Self) -> bool {
        let (a, b) = (self.canonical(), o.canonical());
        a.non_finite == b.non_finite && (a.non_finite || a.limbs == b.limbs)
    }
}

impl Serialize for ExactSum {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_text())
    }
}

impl<'de> Deserialize<'de> for ExactSum {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        Self::from_text(&text).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};

    fn sum(xs: &[f64]) -> ExactSum {
        let mut s = ExactSum::default();
        for &x in xs {
            s.add(x);
        }
        s
    }

    /// Independent reference: terms that are integer multiples of 2⁻⁶⁰ below 2⁶⁰ sum exactly in
    /// i128, and `i128 as f64` times an exact power of two is correctly rounded.
    #[test]
    fn matches_an_exact_i128_fixed_point_sum() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for trial in 0..200 {
            let n = rng.random_range(1..400);
            let mut xs = Vec::with_capacity(n);
            let mut exact: i128 = 0;
            for _ in 0..n {
                let mant: i64 = rng.random_range(-(1i64 << 53)..(1i64 << 53));
                // x = mant · 2^(shift − 60): an exact multiple of 2⁻⁶⁰ below 2²⁷.
                let shift = rng.random_range(0..=33u32);
                let units = i128::from(mant) << shift;
                xs.push(units as f64 * 2f64.powi(-60));
                assert_eq!((units as f64) as i128, units, "representable");
                exact += units;
            }
            let want = exact as f64 * 2f64.powi(-60);
            let got = sum(&xs).value().unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "trial {trial}");
        }
    }

    #[test]
    fn cancellation_and_extremes_are_exact() {
        let tiny = f64::from_bits(1); // 2⁻¹⁰⁷⁴
        assert_eq!(sum(&[1e308, tiny, -1e308]).value(), Some(tiny));
        assert_eq!(sum(&[1.0, 1e-300, -1.0]).value(), Some(1e-300));
        assert_eq!(
            sum(&[f64::MAX, f64::MAX]).value(),
            None,
            "overflow reported"
        );
        assert_eq!(
            sum(&[f64::MAX, f64::MAX, -f64::MAX]).value(),
            Some(f64::MAX)
        );
        assert_eq!(sum(&[f64::INFINITY]).value(), None);
        let z = sum(&[]).value().unwrap();
        assert_eq!(z.to_bits(), 0.0f64.to_bits(), "empty sum is +0, never −0");
        assert_eq!(sum(&[-0.0]).value().unwrap().to_bits(), 0);
        assert_eq!(sum(&[-2.5, 1.0]).value(), Some(-1.5));
        // Ties round to even: 2⁵³ + 1 lies halfway between 2⁵³ and 2⁵³ + 2.
        let t = 2f64.powi(53);
        assert_eq!(sum(&[t, 1.0]).value(), Some(t));
        assert_eq!(sum(&[t, 1.0, tiny]).value(), Some(t + 2.0), "sticky bit");
        assert_eq!(sum(&[t + 2.0, 1.0]).value(), Some(t + 4.0));
    }

    #[test]
    fn order_and_grouping_do_not_change_the_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let xs: Vec<f64> = (0..2000)
            .map(|_| {
                let e = rng.random_range(-1074..1000);
                let s = if rng.random::<bool>() { 1.0 } else { -1.0 };
                s * rng.random::<f64>() * 2f64.powi(e)
            })
            .collect();
        let whole = sum(&xs);
        for _ in 0..20 {
            let mut ys = xs.clone();
            for i in (1..ys.len()).rev() {
                ys.swap(i, rng.random_range(0..=i));
            }
            let mut parts: Vec<ExactSum> = ys.chunks(rng.random_range(1..300)).map(sum).collect();
            while parts.len() > 1 {
                let i = rng.random_range(0..parts.len());
                let p = parts.swap_remove(i);
                let j = rng.random_range(0..parts.len());
                parts[j].merge(&p);
            }
            assert_eq!(parts[0], whole);
            assert_eq!(parts[0].to_text(), whole.to_text());
            assert_eq!(
                parts[0].value().map(f64::to_bits),
                whole.value().map(f64::to_bits)
            );
        }
    }

    #[test]
    fn text_round_trips_and_rejects_junk() {
        for xs in [
            vec![],
            vec![1.0],
            vec![-3.25, 1e-320],
            vec![f64::MAX, 1e300],
            vec![f64::NAN],
        ] {
            let s = sum(&xs);
            let t = s.to_text();
            let back = ExactSum::from_text(&t).unwrap();
            assert_eq!(back, s, "{t}");
            assert_eq!(back.to_text(), t);
        }
        assert_eq!(
            ExactSum::from_text("10000000000000").unwrap().value(),
            Some(2f64.powi(-1022))
        );
        for bad in ["", "-", "-0", "00", "0x1", "1G", "ABC", &"f".repeat(1000)] {
            assert!(ExactSum::from_text(bad).is_err(), "{bad:?}");
        }
    }
}
