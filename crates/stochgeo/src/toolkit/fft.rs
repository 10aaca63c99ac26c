//! The FFT convolver of the analysis routes: linear convolutions of real sequences by
//! zero-padded complex FFTs, with the plans cached per thread (a plan's twiddle factors were
//! recomputed on every call: ≈ 3–5 % of the exact route) and the buffers owned by the convolver
//! (no reallocation per step: the in-place `process` allocated its scratch and copied the
//! result back on every call, ≈ 6 % of the route in memmove).
//!
//! One convolver serves every route: the exact route's repeated trapezoid convolutions of T's
//! density, the channel route's products of cell-mass spectra and the ln t fallback's far
//! pairs. The planner returns the same plan for a length on every call, so values do not
//! depend on which thread computes them.

use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::cell::RefCell;
use std::sync::Arc;

thread_local! {
    static PLANNER: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
}

/// The forward and inverse plans of length `len`, from this thread's cached planner.
pub(crate) fn plans(len: usize) -> (Arc<dyn Fft<f64>>, Arc<dyn Fft<f64>>) {
    PLANNER.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(len), p.plan_fft_inverse(len))
    })
}

/// Linear convolutions of real sequences of length ≤ `n`, zero-padded to the power of two
/// `len` ≥ 2n: transforms out of place with one scratch buffer, two work buffers.
pub(crate) struct Convolver {
    n: usize,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
    a: Vec<Complex64>,
    b: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl Convolver {
    /// A convolver for inputs of length ≤ `n` (padded to (2n).next_power_of_two()).
    pub(crate) fn new(n: usize) -> Self {
        let len = (2 * n).next_power_of_two();
        let (fwd, inv) = plans(len);
        let zero = Complex64::new(0.0, 0.0);
        let scratch = vec![
            zero;
            fwd.get_outofplace_scratch_len()
                .max(inv.get_outofplace_scratch_len())
        ];
        Self {
            n,
            fwd,
            inv,
            a: vec![zero; len],
            b: vec![zero; len],
            scratch,
        }
    }

    /// The padded length L.
    pub(crate) fn len(&self) -> usize {
        self.a.len()
    }

    /// The spectrum of `x` (real, length ≤ n), zero-padded to L.
    pub(crate) fn spectrum(&mut self, x: &[f64]) -> Vec<Complex64> {
        let mut out = vec![Complex64::new(0.0, 0.0); self.len()];
        self.spectrum_into(x, &mut out);
        out
    }

    /// [`Self::spectrum`] into `out` (length L).
    pub(crate) fn spectrum_into(&mut self, x: &[f64], out: &mut [Complex64]) {
        debug_assert!(x.len() <= self.n);
        let zero = Complex64::new(0.0, 0.0);
        for (y, &v) in self.a.iter_mut().zip(x) {
            *y = Complex64::new(v, 0.0);
        }
        self.a[x.len()..].fill(zero);
        self.fwd
            .process_outofplace_with_scratch(&mut self.a, out, &mut self.scratch);
    }

    /// The inverse transform of `spec` (length L), unnormalised (multiply by 1/L): the
    /// circular convolution whose spectrum `spec` is, all L values (the cell masses of a
    /// product of several spectra, `toolkit::amplitude::masses_from_spectrum`). `spec` is
    /// used as work space.
    pub(crate) fn inverse(&mut self, spec: &mut [Complex64]) -> &[Complex64] {
        self.inv
            .process_outofplace_with_scratch(spec, &mut self.b, &mut self.scratch);
        &self.b
    }

    /// The spectrum of `x` multiplied by `other` (length L), inverted: the full linear
    /// convolution of `x` with the sequence of spectrum `other`, unnormalised (multiply by
    /// 1/L), as the complex buffer of length L.
    pub(crate) fn convolve_with_spectrum(
        &mut self,
        x: &[f64],
        other: &[Complex64],
    ) -> &[Complex64] {
        debug_assert!(x.len() <= self.n);
        let zero = Complex64::new(0.0, 0.0);
        for (y, &v) in self.a.iter_mut().zip(x) {
            *y = Complex64::new(v, 0.0);
        }
        self.a[x.len()..].fill(zero);
        self.fwd
            .process_outofplace_with_scratch(&mut self.a, &mut self.b, &mut self.scratch);
        for (y, z) in self.b.iter_mut().zip(other) {
            *y *= z;
        }
        self.inv
            .process_outofplace_with_scratch(&mut self.b, &mut self.a, &mut self.scratch);
        &self.a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The convolver against the direct O(n²) sum.
    #[test]
    fn convolution_matches_the_direct_sum() {
        let f: Vec<f64> = (0..37u32)
            .map(|i| f64::from(i * 7 % 11).sin().abs())
            .collect();
        let g: Vec<f64> = (0..37u32).map(|i| 1.0 / (1.0 + f64::from(i))).collect();
        let mut c = Convolver::new(37);
        let g_hat = c.spectrum(&g);
        let norm = 1.0 / c.len() as f64;
        let got: Vec<f64> = c
            .convolve_with_spectrum(&f, &g_hat)
            .iter()
            .map(|z| z.re * norm)
            .collect();
        for i in 0..73 {
            let direct: f64 = (0..=i)
                .filter(|&j| j < 37 && i - j < 37)
                .map(|j| f[j] * g[i - j])
                .sum();
            assert!(
                (got[i] - direct).abs() < 1e-13,
                "{i}: {} vs {direct}",
                got[i]
            );
        }
    }
}
