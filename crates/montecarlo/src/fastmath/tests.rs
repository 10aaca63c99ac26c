//! Tests of the batched elementary functions, the generator, the table logarithm and the
//! interferer kernel (bit equality across instruction sets, error bounds against f64).

use super::kernel::*;
use super::philox::*;
use super::table_ln::*;
use super::*;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Distance in units in the last place (same-sign finite numbers: adjacent bit patterns).
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
    a.to_bits().abs_diff(b.to_bits()) as f64
}

#[test]
fn ln_matches_std_to_two_ulp() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut xs: Vec<f64> = (0..200_000)
        .map(|_| {
            let e: f64 = rng.random_range(-700.0..700.0);
            rng.random_range(1.0..2.0) * e.exp2()
        })
        .collect();
    // Near 1, where relative error is hardest, and the reduction's √2 boundary.
    xs.extend((0..20_000).map(|i| 1.0 + (f64::from(i) - 10_000.0) * 1e-9));
    xs.extend((0..2_000).map(|i| std::f64::consts::SQRT_2 * (1.0 + (f64::from(i) - 1e3) * 1e-15)));
    xs.extend([
        1.0,
        f64::MIN_POSITIVE,
        f64::MAX,
        0.5,
        2.0,
        1e-300,
        2.5e3,
        9.1e6,
    ]);
    let mut ys = xs.clone();
    ln_in_place(pulp::Arch::new(), &mut ys);
    let mut worst = 0.0_f64;
    for (x, y) in xs.iter().zip(&ys) {
        let r = x.ln();
        // Near x = 1 the result is tiny: measure against an absolute ulp of ln near 1.
        let e = if r.abs() < 1e-3 {
            (y - r).abs() / (x.abs() * f64::EPSILON)
        } else {
            ulps(*y, r)
        };
        worst = worst.max(e);
    }
    assert!(worst <= 2.0, "worst {worst} ulp");
    assert_eq!(ys[xs.len() - 8], 0.0, "ln 1 = 0 exactly");
}

#[test]
fn exp_matches_std_to_two_ulp() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut xs: Vec<f64> = (0..200_000)
        .map(|_| rng.random_range(-708.0..709.78))
        .collect();
    xs.extend((0..20_000).map(|_| rng.random_range(-1.0..1.0)));
    xs.extend((0..20_000).map(|_| rng.random_range(-708.0..-700.0)));
    xs.extend([0.0, -708.0, 709.0, 709.5, 709.78, 1e-20, -1e-20]);
    let mut ys = xs.clone();
    exp_scaled_in_place(pulp::Arch::new(), &mut ys, 1.0);
    let (worst, at) = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (ulps(*y, x.exp()), *x))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(worst <= 2.0, "worst {worst} ulp at x = {at}");
    let mut edge = vec![-709.0, -1e4, 709.8, 1e4, f64::INFINITY];
    exp_scaled_in_place(pulp::Arch::new(), &mut edge, 1.0);
    assert_eq!(
        edge,
        vec![0.0, 0.0, f64::INFINITY, f64::INFINITY, f64::INFINITY]
    );
}

#[test]
fn every_instruction_set_gives_the_same_bits() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let xs: Vec<f64> = (0..10_001).map(|_| rng.random_range(1e-3..1e7)).collect();
    let run = |arch| {
        let mut a = xs.clone();
        ln_in_place(arch, &mut a);
        exp_scaled_in_place(arch, &mut a, -1.4);
        a
    };
    let best = run(pulp::Arch::new());
    let scalar = run(pulp::Arch::Scalar);
    assert!(
        best.iter()
            .zip(&scalar)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

#[test]
fn scaled_exp_is_exp_of_product() {
    let mut xs = vec![0.3, 7.0, 15.9];
    exp_scaled_in_place(pulp::Arch::new(), &mut xs, -1.4);
    for (y, x) in xs.iter().zip([0.3_f64, 7.0, 15.9]) {
        assert!(ulps(*y, (-1.4 * x).exp()) <= 2.0);
    }
}

#[test]
fn philox_matches_the_random123_known_answers() {
    // Random123's tests/kat_vectors, the three `philox4x32 7` lines (counter, key, out):
    // the kernel's generator.
    let cases7: [([u32; 4], [u32; 2], [u32; 4]); 3] = [
        (
            [0; 4],
            [0; 2],
            [0x5f6f_b709, 0x0d89_3f64, 0x4f12_1f81, 0x4f73_0a48],
        ),
        (
            [u32::MAX; 4],
            [u32::MAX; 2],
            [0x5207_ddc2, 0x4516_5e59, 0x4d8e_e751, 0x8c52_f662],
        ),
        (
            [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
            [0xa409_3822, 0x299f_31d0],
            [0x4dfc_caba, 0x190a_87f0, 0xc473_62ba, 0xb6b5_242a],
        ),
    ];
    for (ctr, [k0, k1], out) in cases7 {
        let key = PhiloxKey::from_seed(u64::from(k0) | (u64::from(k1) << 32));
        assert_eq!(key.block(ctr), out);
        assert_eq!(key.block_rounds::<7>(ctr), out);
    }
    // The three `philox4x32 10` lines: the same code with Random123's default rounds.
    let cases: [([u32; 4], [u32; 2], [u32; 4]); 3] = [
        (
            [0; 4],
            [0; 2],
            [0x6627_e8d5, 0xe169_c58d, 0xbc57_ac4c, 0x9b00_dbd8],
        ),
        (
            [u32::MAX; 4],
            [u32::MAX; 2],
            [0x408f_276d, 0x41c8_3b0e, 0xa20b_c7c6, 0x6d54_51fd],
        ),
        (
            [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
            [0xa409_3822, 0x299f_31d0],
            [0xd16c_fe09, 0x94fd_cceb, 0x5001_e420, 0x2412_6ea1],
        ),
    ];
    for (ctr, [k0, k1], out) in cases {
        let key = PhiloxKey::from_seed(u64::from(k0) | (u64::from(k1) << 32));
        assert_eq!(key.block_rounds::<10>(ctr), out);
    }
}

/// The three log tables against their definition, recomputed here in f64 from the cell
/// bounds; and every cell's |r| = |z·invc − 1| < 0.04 (the polynomial's range).
#[test]
fn log_tables_are_what_their_definition_says() {
    for i in 0..16u32 {
        let lo = f64::from(f32::from_bits(LN_OFF + i * (1 << 19)));
        let hi = f64::from(f32::from_bits(LN_OFF + (i + 1) * (1 << 19)));
        let invc = if lo <= 1.0 && 1.0 < hi {
            1.0f32
        } else {
            (2.0 / (lo + hi)) as f32
        };
        let inv = f64::from(invc);
        assert_eq!(
            LN_TABLES.invc[i as usize].to_bits(),
            invc.to_bits(),
            "invc {i}"
        );
        let logc = (-inv.ln() + 0.0) as f32;
        let log2c = (-inv.log2() + 0.0) as f32;
        assert_eq!(
            LN_TABLES.logc[i as usize].to_bits(),
            logc.to_bits(),
            "logc {i}"
        );
        assert_eq!(
            LN_TABLES.log2c[i as usize].to_bits(),
            log2c.to_bits(),
            "log2c {i}"
        );
        for z in [lo, hi] {
            assert!(
                (z * inv - 1.0).abs() < 0.04,
                "cell {i}: r = {}",
                z * inv - 1.0
            );
        }
    }
}

/// The table logarithm against std's f64 `ln`/`log2`, within the bounds derived in
/// the module docs of `table_ln`: |ln̂ x − ln x| ≤ 0.87u + u·|ln x| and, for the path's
/// (k, l) split, |l̂ − (log₂ x − k)| ≤ 0.69u with |l| ≤ ½ (u = 2⁻²⁴); on random normal
/// floats of every exponent, near 1, at every cell boundary, and on products of two
/// kernel uniforms (the gains' arguments).
#[test]
fn table_ln_is_within_its_bound() {
    let u = 1.0 / 16_777_216.0;
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let mut xs: Vec<f32> = (0..200_000)
        .map(|_| f32::from_bits(rng.random_range(0x0080_0000..0x7f80_0000u32)))
        .collect();
    xs.extend((0..20_000).map(|i| 1.0 + (i as f32 - 10_000.0) * 1e-6));
    for i in 0..=16u32 {
        for d in -3..=3i32 {
            let b = (LN_OFF + i * (1 << 19)).wrapping_add_signed(d);
            xs.extend([
                f32::from_bits(b),
                f32::from_bits(b) * 1024.0,
                f32::from_bits(b) / 1e20,
            ]);
        }
    }
    xs.extend((0..50_000).map(|_| unit_f32(rng.random()) * unit_f32(rng.random())));
    xs.extend([1.0, 2.0, 0.5, f32::MIN_POSITIVE, f32::MAX, 1e-20]);
    xs.resize(xs.len().div_ceil(LANES) * LANES, 1.0);
    let (mut worst_ln, mut worst_l) = (0.0f64, 0.0f64);
    for c in xs.chunks_exact(LANES) {
        let x: [f32; LANES] = std::array::from_fn(|i| c[i]);
        let ln = ln_lanes(ScalarTable, &x);
        let (kf, l) = log2_parts_lanes(ScalarTable, &x);
        for i in 0..LANES {
            let xf = f64::from(x[i]);
            let e = (f64::from(ln[i]) - xf.ln()).abs();
            let bound = 0.87 * u + u * xf.ln().abs();
            assert!(e <= bound, "ln {:e}: error {e:e} > {bound:e}", x[i]);
            worst_ln = worst_ln.max(e / bound);
            let l_ref = xf.log2() - f64::from(kf[i]);
            assert!(l_ref.abs() <= 0.5 + 1e-7, "x = {:e}: l = {l_ref}", x[i]);
            let e = (f64::from(l[i]) - l_ref).abs();
            assert!(e <= 0.69 * u, "log2 {:e}: error {e:e}", x[i]);
            worst_l = worst_l.max(e / u);
        }
    }
    eprintln!("worst ln error / bound {worst_ln:.3}, worst l error {worst_l:.3} u");
}

/// Random drop geometries, exponents, height bands and m for the kernel tests.
fn laws(rng: &mut ChaCha8Rng) -> Vec<(f64, f64, f64, f64, f64, f64, bool)> {
    let mut v = Vec::new();
    for &alpha in &[2.0, 2.8, 4.0, 6.0, 10.0] {
        for _ in 0..6 {
            let lambda_pi = 10f64.powf(rng.random_range(-11.0..-2.5)) * std::f64::consts::PI;
            let u_k = rng.random_range(1e-3..20.0);
            let rest = rng.random_range(1.0..2000.0);
            let h_min = [0.0, 1.0, 50.0, 300.0][rng.random_range(0..4usize)];
            let h_span = [0.0, 250.0, 5000.0][rng.random_range(0..3usize)];
            v.push((
                u_k,
                rest,
                lambda_pi,
                h_min,
                h_span,
                alpha,
                rng.random::<bool>(),
            ));
        }
    }
    v
}

/// The kernel against an independent f64 computation (std `powf`/`ln` on the exact 32-bit
/// midpoints of the same Philox words), within the error bound derived in
/// the module docs of `kernel`: |Î − I| ≤ ε₁(α)·I + ε₂·P, ε₁ = (15·α/2 + 8)·2⁻²⁴, ε₂ = 4·2⁻²⁴,
/// P = Σ q^{−α/2} (the sum with unit gains).
#[test]
fn kernel_is_within_its_error_bound_of_an_f64_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let unit = |x: u32| (f64::from(x) + 0.5) / 4_294_967_296.0;
    let mut worst_term = 0.0f64;
    for (u_k, rest, lambda_pi, h_min, h_span, alpha, m2) in laws(&mut rng) {
        let (law, d0sq) = AnnulusLaw::new(u_k, rest, lambda_pi, h_min, h_span, alpha, m2);
        let key = PhiloxKey::from_seed(rng.random());
        let stream = [rng.random(), rng.random(), rng.random()];
        let n = rng.random_range(1..3000u32);
        let got = interference_sum(pulp::Arch::new(), &law, &key, stream, n);
        let (mut i_ref, mut p_ref) = (0.0, 0.0);
        for j in 0..n {
            let w = key.block([j, stream[0], stream[1], stream[2]]);
            let h = h_min + h_span * unit(w[1]);
            let d2 = (u_k + rest * unit(w[0])) / lambda_pi + h * h;
            let path = (d2 / d0sq).powf(-alpha / 2.0);
            let g = if m2 {
                -(unit(w[2]) * unit(w[3])).ln()
            } else {
                -unit(w[2]).ln()
            };
            let t = f64::from(law.term(w));
            if t > 1e-30 {
                worst_term = worst_term.max((t - path * g).abs() / (path * (g + 0.25)));
            }
            i_ref += path * g;
            p_ref += path;
        }
        let eps1 = (15.0 * alpha / 2.0 + 8.0) / 16_777_216.0;
        let eps2 = 4.0 / 16_777_216.0;
        let err = (got - i_ref).abs();
        assert!(
            err <= eps1 * i_ref + eps2 * p_ref,
            "α = {alpha}, n = {n}: |Î − I| = {err:e}, I = {i_ref:e}, P = {p_ref:e}"
        );
    }
    eprintln!("worst per-term error / (path·(G + ¼)): {worst_term:e}");
}

/// The all-scheme kernel's buffers against an independent f64 computation from the same
/// Philox words (std `powf`/`ln` on the exact 32-bit midpoints), per UAV within the per-term
/// bound of the fast kernel (ε₁(α)·path·(G + ¼), see the module docs of `kernel`), and its buffers and
/// sum bit-identical on every instruction set; the sum is the sum of the term buffer.
#[test]
fn annulus_fill_matches_an_f64_reference_and_is_isa_independent() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let unit = |x: u32| (f64::from(x) + 0.5) / 4_294_967_296.0;
    let sets: Vec<pulp::Arch> = [Isa::Scalar, Isa::V3, Isa::V4]
        .iter()
        .filter_map(|i| i.arch())
        .collect();
    assert!(sets.len() >= 2, "this test needs SIMD to compare against");
    for (u_k, rest, lambda_pi, h_min, h_span, alpha, m2) in laws(&mut rng) {
        let (law, d0sq) = AnnulusLaw::new(u_k, rest, lambda_pi, h_min, h_span, alpha, m2);
        let key = PhiloxKey::from_seed(rng.random());
        let stream = [rng.random(), rng.random(), rng.random()];
        let n = rng.random_range(0..2000u32);
        let mut out = AnnulusBuffers::default();
        let total = annulus_fill(sets[0], &law, &key, stream, n, &mut out);
        let eps1 = (15.0 * alpha / 2.0 + 8.0) / 16_777_216.0;
        let mut sum = 0.0;
        for j in 0..n as usize {
            let w = key.block([j as u32, stream[0], stream[1], stream[2]]);
            let v = key.block([
                EXTRA_COUNTER + j as u32 / 2,
                stream[0],
                stream[1],
                stream[2],
            ]);
            let h = h_min + h_span * unit(w[1]);
            let d2 = (u_k + rest * unit(w[0])) / lambda_pi + h * h;
            let path = (d2 / d0sq).powf(-alpha / 2.0);
            let (g, a) = if m2 {
                let av = if j % 2 == 0 {
                    [v[0], v[1]]
                } else {
                    [v[2], v[3]]
                };
                (
                    -(unit(w[2]) * unit(w[3])).ln(),
                    -(unit(av[0]) * unit(av[1])).ln(),
                )
            } else {
                (-unit(w[2]).ln(), -unit(w[3]).ln())
            };
            let (t, p, q) = (
                f64::from(out.term[j]),
                f64::from(out.power[j]),
                f64::from(out.q[j]),
            );
            if path > 1e-30 {
                assert!((t - path * g).abs() <= eps1 * path * (g + 0.25), "term {j}");
                assert!(
                    (p - path * a).abs() <= eps1 * path * (a + 0.25),
                    "power {j}"
                );
            }
            assert!((q - d2 / d0sq).abs() <= 11.0 / 16_777_216.0 * q, "q {j}");
            sum += t;
        }
        assert!((total - sum).abs() <= 1e-12 * sum, "{total} vs {sum}");
        for &arch in &sets[1..] {
            let mut other = AnnulusBuffers::default();
            let t2 = annulus_fill(arch, &law, &key, stream, n, &mut other);
            assert_eq!(t2.to_bits(), total.to_bits());
            let bits = |b: &[f32]| b.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&other.term), bits(&out.term));
            assert_eq!(bits(&other.power), bits(&out.power));
            assert_eq!(bits(&other.q), bits(&out.q));
        }
    }
}

#[test]
fn kernel_gives_the_same_bits_on_every_instruction_set() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let sets: Vec<pulp::Arch> = [Isa::Scalar, Isa::V3, Isa::V4]
        .iter()
        .filter_map(|i| i.arch())
        .collect();
    assert!(sets.len() >= 2, "this test needs SIMD to compare against");
    for (u_k, rest, lambda_pi, h_min, h_span, alpha, m2) in laws(&mut rng) {
        let (law, _) = AnnulusLaw::new(u_k, rest, lambda_pi, h_min, h_span, alpha, m2);
        let key = PhiloxKey::from_seed(rng.random());
        // Every tail length: 0–3 full steps after the blocks, with and without a partial one.
        for n in [
            0, 1, 15, 16, 17, 31, 32, 47, 48, 63, 64, 65, 79, 111, 127, 448, 449, 1000,
        ] {
            let bits: Vec<u64> = sets
                .iter()
                .map(|&a| interference_sum(a, &law, &key, [7, 1, 0], n).to_bits())
                .collect();
            assert!(bits.iter().all(|&b| b == bits[0]), "n = {n}: {bits:x?}");
            // One 16-lane step at a time, no blocks: the kernel's two-stage blocks must
            // give these bits (each lane adds its terms in the order of j).
            let mut acc = [0.0f64; LANES];
            for b in 0..n.div_ceil(LANES as u32) {
                let t = law.terms(ScalarTable, &blocks(&key, b * LANES as u32, [7, 1, 0]));
                for (i, (a, t)) in acc.iter_mut().zip(t).enumerate() {
                    if b * LANES as u32 + (i as u32) < n {
                        *a += f64::from(t);
                    }
                }
            }
            let mut w = LANES;
            while w > 1 {
                w /= 2;
                for i in 0..w {
                    acc[i] += acc[i + w];
                }
            }
            assert_eq!(acc[0].to_bits(), bits[0], "n = {n}: blocks vs steps");
        }
    }
}
