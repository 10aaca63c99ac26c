//! The floor of the proposed-scheme engine: the bare per-interferer work, nothing else.
//!
//! Per interferer the engine needs two random 64-bit words (position and height from one, the
//! Gamma(2) gain as −ln(U₁U₂) from the other), d² = v/(λπ) + h², two logarithms, one
//! exponential d^{−α} = exp(−α/2 · ln d²) and a multiply–add into the interference sum. This
//! bench does exactly that over blocks of 512 interferers, with the same branch-free fdlibm
//! `ln`/`exp` as `src/fastmath.rs` (copied: that module is private; ≤ 1 ulp), vectorised under
//! pulp's runtime dispatch — with the workspace's pulp features the widest dispatched set is
//! x86-v3 (AVX2 + FMA, 4 lanes of f64), also on machines that have AVX-512.
//!
//! Two generators: a counter-based SplitMix64 hash (vectorises, seekable) and `ChaCha8Rng`
//! words (the engine's former generator) filling the same buffer: the f64 floors.
//!
//! `kernel_f32_philox_*`: the engine's own interferer kernel
//! (`uavcomp_montecarlo::bench_support`, the very function `proposed_fast` calls): Philox4x32-7
//! words, f32 arithmetic over 16 logical lanes, f64 sums — on AVX-512 (x86-v4), AVX2 (x86-v3)
//! and scalar, in calls of 448 interferers (one drop's worth, as the engine calls it). This is
//! the floor the engine is compared with: the same work, with nothing of the drop around it.
//! Throughput is in interferers; the engine's ns per interferer is 1e9 / (drops/s × 448.4) at
//! the defaults.
//! See docs/performance.md, "The floor of the proposed-scheme engine".
// `inline(always)` is what compiles the helpers inside pulp's target-feature function.
#![allow(missing_docs, clippy::inline_always)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng, rngs::ChaCha8Rng};
use std::hint::black_box;
use uavcomp_montecarlo::bench_support::{Isa, floor_interference_sum};

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-01;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
const TWO52: f64 = 4_503_599_627_370_496.0;
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
const BLOCK: usize = 512;

#[inline(always)]
fn ln1(x: f64) -> f64 {
    const LG1: f64 = 6.666_666_666_666_735_130e-01;
    const LG2: f64 = 3.999_999_999_940_941_908e-01;
    const LG3: f64 = 2.857_142_874_366_239_149e-01;
    const LG4: f64 = 2.222_219_843_214_978_396e-01;
    const LG5: f64 = 1.818_357_216_161_805_012e-01;
    const LG6: f64 = 1.531_383_769_920_937_332e-01;
    const LG7: f64 = 1.479_819_860_511_658_591e-01;
    let bits = x.to_bits();
    let hx = (bits >> 32) + (0x3ff0_0000 - 0x3fe6_a09e);
    let k_biased = hx >> 20;
    let dk = f64::from_bits(TWO52.to_bits() | k_biased) - (TWO52 + 1023.0);
    let hm = (hx & 0x000f_ffff) + 0x3fe6_a09e;
    let m = f64::from_bits((hm << 32) | (bits & 0xffff_ffff));
    let f = m - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    s * (hfsq + t2 + t1) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

#[inline(always)]
fn exp1(x: f64) -> f64 {
    const P1: f64 = 1.666_666_666_666_660_190_37e-01;
    const P2: f64 = -2.777_777_777_701_559_338_42e-03;
    const P3: f64 = 6.613_756_321_437_934_361_17e-05;
    const P4: f64 = -1.653_390_220_546_525_153_90e-06;
    const P5: f64 = 4.138_136_797_057_238_460_39e-08;
    // The argument is −α/2 · ln d² ∈ (−708, 0) here: no range selects needed.
    let t = x * std::f64::consts::LOG2_E + ROUND_MAGIC;
    let kf = t - ROUND_MAGIC;
    let k = t.to_bits().wrapping_sub(ROUND_MAGIC.to_bits());
    let hi = x - kf * LN2_HI;
    let lo = kf * LN2_LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    (2.0 * y) * f64::from_bits(k.wrapping_add(1022) << 52)
}

/// SplitMix64's output function of a counter: one independent word per counter value.
#[inline(always)]
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// (j + ½)·2⁻³² from 32 bits, never 0 or 1 (as the engine's `unit_from_u32`).
#[inline(always)]
fn unit(x: u64) -> f64 {
    (f64::from_bits(TWO52.to_bits() | (x & 0xffff_ffff)) - TWO52 + 0.5) * (1.0 / 4_294_967_296.0)
}

struct Model {
    u: f64,
    rest: f64,
    inv_lambda_pi: f64,
    hmin: f64,
    hspan: f64,
    neg_half_alpha: f64,
}

/// Σ d^{−α} g over one block whose words are already in `w` (2 per interferer).
#[inline(always)]
fn block_sum(m: &Model, w: &[u64], d2: &mut [f64], p: &mut [f64]) -> f64 {
    for ((d2, p), w) in d2.iter_mut().zip(p.iter_mut()).zip(w.chunks_exact(2)) {
        let v = m.u + m.rest * unit(w[0] >> 32);
        let h = m.hmin + m.hspan * unit(w[0]);
        *d2 = v * m.inv_lambda_pi + h * h;
        *p = unit(w[1] >> 32) * unit(w[1]);
    }
    for (d2, p) in d2.iter_mut().zip(p.iter_mut()) {
        *d2 = exp1(m.neg_half_alpha * ln1(*d2));
        *p = -ln1(*p);
    }
    // Eight partial sums: the reduction vectorises without reassociating one float chain.
    let mut acc = [0.0f64; 8];
    for (a, b) in d2.chunks_exact(8).zip(p.chunks_exact(8)) {
        for ((acc, x), y) in acc.iter_mut().zip(a).zip(b) {
            *acc += x * y;
        }
    }
    acc.iter().sum()
}

/// One block with counter-based words: hash, then the block's arithmetic, all compiled for the
/// dispatched instruction set (`with_simd` is inlined into pulp's target-feature function).
struct CounterBlock<'a> {
    m: &'a Model,
    base: u64,
    w: &'a mut [u64],
    d2: &'a mut [f64],
    p: &'a mut [f64],
}

impl pulp::WithSimd for CounterBlock<'_> {
    type Output = f64;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        for (i, w) in self.w.iter_mut().enumerate() {
            *w = mix(self.base.wrapping_add(i as u64));
        }
        block_sum(self.m, self.w, self.d2, self.p)
    }
}

/// One block whose words are already drawn.
struct WordsBlock<'a> {
    m: &'a Model,
    w: &'a [u64],
    d2: &'a mut [f64],
    p: &'a mut [f64],
}

impl pulp::WithSimd for WordsBlock<'_> {
    type Output = f64;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        block_sum(self.m, self.w, self.d2, self.p)
    }
}

fn floor_counter(arch: pulp::Arch, m: &Model, n: usize, key: u64) -> f64 {
    let mut w = vec![0u64; 2 * BLOCK];
    let (mut d2, mut p) = (vec![0.0; BLOCK], vec![0.0; BLOCK]);
    let mut total = 0.0;
    for b in 0..n / BLOCK {
        total += arch.dispatch(CounterBlock {
            m,
            base: key ^ ((b * 2 * BLOCK) as u64),
            w: &mut w,
            d2: &mut d2,
            p: &mut p,
        });
    }
    total
}

fn floor_chacha(arch: pulp::Arch, m: &Model, n: usize, rng: &mut ChaCha8Rng) -> f64 {
    let mut w = vec![0u64; 2 * BLOCK];
    let (mut d2, mut p) = (vec![0.0; BLOCK], vec![0.0; BLOCK]);
    let mut total = 0.0;
    for _ in 0..n / BLOCK {
        for w in &mut w {
            *w = rng.next_u64();
        }
        total += arch.dispatch(WordsBlock {
            m,
            w: &w,
            d2: &mut d2,
            p: &mut p,
        });
    }
    total
}

fn bench(c: &mut Criterion) {
    // The defaults: λ = 16 /km², R = 3 km, U(50, 300) m, α = 2.8; interferers beyond u_4 ≈ 4.
    let lambda_pi = 16e-6 * std::f64::consts::PI;
    let u_max = lambda_pi * 3000.0 * 3000.0;
    let m = Model {
        u: 4.0,
        rest: u_max - 4.0,
        inv_lambda_pi: 1.0 / lambda_pi,
        hmin: 50.0,
        hspan: 250.0,
        neg_half_alpha: -1.4,
    };
    // The copied math against std (a floor with wrong numbers would be no floor).
    for x in [1e-3, 0.3, 1.0, 2.5, 7e4, 9e6, 1e-120] {
        assert!(
            (ln1(x) - x.ln()).abs() <= 4e-16 * x.ln().abs().max(1.0),
            "ln {x}"
        );
    }
    for x in [-700.0, -40.0, -1.0, -1e-9, 0.0] {
        assert!(
            (exp1(x) - f64::exp(x)).abs() <= 4e-16 * f64::exp(x),
            "exp {x}"
        );
    }
    let arch = pulp::Arch::new();
    let n = 256 * BLOCK; // 131 072 interferers per iteration
    let mut g = c.benchmark_group("floor");
    g.sample_size(20);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("counter_splitmix_per_interferer", |b| {
        let mut key = 0u64;
        b.iter(|| {
            key += 1;
            black_box(floor_counter(arch, &m, n, key))
        });
    });
    g.bench_function("chacha8_per_interferer", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        b.iter(|| black_box(floor_chacha(arch, &m, n, &mut rng)));
    });
    // The engine's kernel, one drop's interferers per call (448 ≈ λπR² − 4).
    g.throughput(Throughput::Elements((n / 448 * 448) as u64));
    for (name, isa) in [("v4", Isa::V4), ("v3", Isa::V3), ("scalar", Isa::Scalar)] {
        if floor_interference_sum(isa, 1, 0, 1).is_none() {
            eprintln!("floor: this CPU lacks {name}; skipped");
            continue;
        }
        g.bench_function(format!("kernel_f32_philox_{name}"), |b| {
            let mut key = 0u64;
            b.iter(|| {
                key += 1;
                let mut total = 0.0;
                for d in 0..(n / 448) as u32 {
                    total += floor_interference_sum(isa, key, d, 448).unwrap_or(0.0);
                }
                black_box(total)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
