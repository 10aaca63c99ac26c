//! The Runge–Kutta kernels: one classical RK4 step, one Dormand–Prince 5(4) attempt with its
//! error estimate and Shampine's continuous extension.

use crate::System;

/// Dormand–Prince nodes c.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Dormand–Prince coupling coefficients a (the last row is the 5th-order weights b: FSAL).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Differences of the 5th- and 4th-order weights (the error estimate).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Shampine's (1986) dense-output weights d of the quartic term r₅ = h·Σ d_j k_j (Hairer's
/// `dopri5`, `CONTD5`).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

pub(crate) struct Stepper<'a, S: System> {
    pub(crate) sys: &'a S,
    pub(crate) segment: (f64, f64),
    pub(crate) k: Vec<Vec<f64>>,
    tmp: Vec<f64>,
    pub(crate) evals: u64,
}

impl<'a, S: System> Stepper<'a, S> {
    pub(crate) fn new(sys: &'a S, n: usize) -> Self {
        Self {
            sys,
            segment: (0.0, 0.0),
            k: vec![vec![0.0; n]; 7],
            tmp: vec![0.0; n],
            evals: 0,
        }
    }

    /// Evaluates F(t, x) on the current segment into stage `i`.
    pub(crate) fn f(&mut self, t: f64, x: &[f64], i: usize) {
        self.sys.rhs_on_segment(t, self.segment, x, &mut self.k[i]);
        self.evals += 1;
    }

    /// Evaluates F(t, x) on the current segment into `out`.
    pub(crate) fn f_into(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        self.sys.rhs_on_segment(t, self.segment, x, out);
        self.evals += 1;
    }

    /// One classical RK4 step; stage 0 is left holding F(t, x) at the step's start.
    pub(crate) fn rk4(&mut self, t: f64, x: &mut [f64], h: f64) {
        let n = x.len();
        self.f(t, x, 0);
        for (j, stage) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
            for i in 0..n {
                self.tmp[i] = x[i] + stage * h * self.k[j - 1][i];
            }
            let tmp = std::mem::take(&mut self.tmp);
            self.f(t + stage * h, &tmp, j);
            self.tmp = tmp;
        }
        for i in 0..n {
            x[i] +=
                h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
        }
    }

    /// One Dormand–Prince attempt from (t, x) with step h: writes the 5th-order solution into
    /// `out` and returns the scaled error norm. Stage 0 then holds F at (t, x) and stage 6 F at
    /// (t + h, out) (first same as last).
    pub(crate) fn dopri(
        &mut self,
        t: f64,
        x: &[f64],
        h: f64,
        rtol: f64,
        atol: f64,
        out: &mut [f64],
    ) -> f64 {
        let n = x.len();
        self.f(t, x, 0);
        for s in 1..7 {
            for i in 0..n {
                let mut acc = 0.0;
                for j in 0..s {
                    acc += A[s][j] * self.k[j][i];
                }
                self.tmp[i] = x[i] + h * acc;
            }
            let tmp = std::mem::take(&mut self.tmp);
            self.f(t + C[s] * h, &tmp, s);
            if s == 6 {
                out.copy_from_slice(&tmp);
            }
            self.tmp = tmp;
        }
        let mut err: f64 = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for j in 0..7 {
                e += E[j] * self.k[j][i];
            }
            let sc = atol + rtol * x[i].abs().max(out[i].abs());
            err = err.max((h * e / sc).abs());
        }
        err
    }

    /// The quartic term r₅ = h·Σ d_j k_j of Shampine's continuous extension of the last
    /// Dormand–Prince step (state units), into `out`.
    pub(crate) fn dopri_quartic(&self, h: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = h * (0..7).map(|j| D[j] * self.k[j][i]).sum::<f64>();
        }
    }
}
