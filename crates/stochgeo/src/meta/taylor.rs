//! Truncated multivariate Taylor arithmetic for the moments of the closed k = 1 form: the sum
//! of the coefficients [τ^n] exp(A(τ)), n ∈ {0, …, m − 1}^b, of the exponential of a power
//! series A in b variables whose coefficients are a_n = W_{|n|}·Π_l c_{n_l}
//! (`crate::meta::moments` derives it).
//!
//! Method: the Euler operator D = Σ_l τ_l ∂/∂τ_l acts on τ^n as |n|·τ^n, and D e^A = e^A·DA,
//! so E = e^A has E_0 = 1 and |n|·E_n = Σ_{0 < i ≤ n} |i|·a_i·E_{n−i} (componentwise ≤):
//! every term is non-negative when the a_i are, so the recursion has no cancellation
//! (relative rounding ~ |n|·ε). E is symmetric in its b variables (so is A), so only the
//! sorted representatives n_1 ≥ … ≥ n_b are computed, each E_{n−i} read at its sorted
//! permutation; the box sum counts each representative with its number of permutations.
//! Work: Σ over representatives of Π_l (n_l + 1) products.

/// The most products of one [`box_sum`] call (a bound on its work): at m = 8, b = 4 the
/// recursion takes ≈ 7·10⁴, at m = 16, b = 4 ≈ 1.1·10⁶.
pub(crate) const MAX_TAYLOR_WORK: u64 = 4_000_000;

/// The work of [`box_sum`] for degree < `m` in each of `b` variables (Σ over sorted
/// representatives of Π(n_l + 1)), saturating.
pub(crate) fn box_work(m: usize, b: usize) -> u64 {
    let mut total: u64 = 0;
    for_each_sorted(m, b, |n| {
        let p: u64 = n.iter().map(|&x| x as u64 + 1).product();
        total = total.saturating_add(p);
    });
    total
}

/// Calls `f` on every non-increasing tuple n_1 ≥ … ≥ n_b with entries < m, in
/// non-decreasing order of the total degree |n| (so a recursion over |n| finds every
/// smaller-degree value computed).
fn for_each_sorted(m: usize, b: usize, mut f: impl FnMut(&[usize])) {
    let mut all: Vec<Vec<usize>> = Vec::new();
    let mut cur = vec![0usize; b];
    fn rec(pos: usize, max: usize, cur: &mut Vec<usize>, all: &mut Vec<Vec<usize>>) {
        if pos == cur.len() {
            all.push(cur.clone());
            return;
        }
        for v in 0..=max {
            cur[pos] = v;
            rec(pos + 1, v, cur, all);
        }
    }
    if b == 0 || m == 0 {
        return;
    }
    rec(0, m - 1, &mut cur, &mut all);
    all.sort_by_key(|n| n.iter().sum::<usize>());
    for n in &all {
        f(n);
    }
}

/// The linear index of the sorted (non-increasing) permutation of `n` in base `m`.
fn sorted_index(n: &mut [usize], m: usize) -> usize {
    n.sort_unstable_by(|a, b| b.cmp(a));
    n.iter().fold(0, |acc, &x| acc * m + x)
}

/// The number of distinct permutations of `n` (b!/Π multiplicities!).
fn permutations(n: &[usize]) -> f64 {
    let b = n.len();
    let mut out: f64 = (1..=b).map(|i| i as f64).product();
    let mut i = 0;
    while i < b {
        let mut j = i;
        while j < b && n[j] == n[i] {
            j += 1;
        }
        out /= (1..=(j - i)).map(|x| x as f64).product::<f64>();
        i = j;
    }
    out
}

/// Σ_{n ∈ {0..m−1}^b} [τ^n] exp(A(τ)) with A's coefficients a_0 = 0 and
/// a_n = `w[|n| − 1]`·Π_l `c[n_l]` (n ≠ 0); `c` has m entries (c_0 = 1), `w` at least
/// b(m − 1). All inputs non-negative. The caller bounds the work by [`box_work`].
pub(crate) fn box_sum(m: usize, b: usize, c: &[f64], w: &[f64]) -> f64 {
    debug_assert!(c.len() >= m && w.len() + 1 >= b * (m - 1).max(1));
    let size = m.pow(b as u32);
    let mut e = vec![0.0f64; size];
    let mut total = 0.0;
    let mut i = vec![0usize; b];
    let mut scratch = vec![0usize; b];
    for_each_sorted(m, b, |n| {
        let deg: usize = n.iter().sum();
        let idx = n.iter().fold(0, |acc, &x| acc * m + x);
        let value = if deg == 0 {
            1.0
        } else {
            // Σ over 0 < i ≤ n (componentwise) of |i|·a_i·E_{n−i}.
            i.fill(0);
            let mut acc = 0.0;
            loop {
                // Next i in the box Π [0, n_l] (odometer), skipping i = 0.
                let mut l = 0;
                while l < b {
                    if i[l] < n[l] {
                        i[l] += 1;
                        break;
                    }
                    i[l] = 0;
                    l += 1;
                }
                if l == b {
                    break;
                }
                let di: usize = i.iter().sum();
                let a = w[di - 1] * i.iter().map(|&x| c[x]).product::<f64>();
                for (s, (&nn, &ii)) in scratch.iter_mut().zip(n.iter().zip(i.iter())) {
                    *s = nn - ii;
                }
                acc += di as f64 * a * e[sorted_index(&mut scratch, m)];
            }
            acc / deg as f64
        };
        e[idx] = value;
        total += permutations(n) * value;
    });
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The box sum against the full (unsymmetrised) tensor recursion over every multi-index,
    /// and, for b = 1, against the closed exponential of a univariate series.
    #[test]
    fn box_sum_matches_the_full_recursion() {
        for &(m, b) in &[(1usize, 3usize), (2, 1), (2, 4), (3, 3), (5, 2), (4, 4)] {
            let c: Vec<f64> = (0..m).map(|i| 1.0 + 0.3 * i as f64).collect();
            let w: Vec<f64> = (0..b * m).map(|j| 0.7 / (1.0 + j as f64)).collect();
            let fast = box_sum(m, b, &c, &w);
            // Full tensor in lexicographic order of |n| via repeated passes.
            let size = m.pow(b as u32);
            let digits = |mut idx: usize| -> Vec<usize> {
                let mut d = vec![0; b];
                for l in (0..b).rev() {
                    d[l] = idx % m;
                    idx /= m;
                }
                d
            };
            let mut order: Vec<usize> = (0..size).collect();
            order.sort_by_key(|&x| digits(x).iter().sum::<usize>());
            let mut e = vec![0.0; size];
            for &x in &order {
                let n = digits(x);
                let deg: usize = n.iter().sum();
                if deg == 0 {
                    e[x] = 1.0;
                    continue;
                }
                let mut acc = 0.0;
                for y in 0..size {
                    let i = digits(y);
                    if i.iter().zip(&n).any(|(a, b)| a > b) || i.iter().all(|&v| v == 0) {
                        continue;
                    }
                    let di: usize = i.iter().sum();
                    let a = w[di - 1] * i.iter().map(|&v| c[v]).product::<f64>();
                    let rest = n.iter().zip(&i).fold(0, |acc, (a, b)| acc * m + (a - b));
                    acc += di as f64 * a * e[rest];
                }
                e[x] = acc / deg as f64;
            }
            let full: f64 = e.iter().sum();
            assert!(
                ((fast - full) / full).abs() < 1e-13,
                "m = {m}, b = {b}: {fast} vs {full}"
            );
        }
        // b = 1: E = exp(Σ_j a_j τ^j) truncated; with a_1 = x, others 0: Σ_{n<m} x^n/n!.
        let x: f64 = 1.7;
        let got = box_sum(4, 1, &[1.0, 1.0, 0.0, 0.0], &[x, 0.0, 0.0]);
        let want = 1.0 + x + x * x / 2.0 + x.powi(3) / 6.0;
        assert!((got - want).abs() < 1e-14);
        assert!(box_work(8, 4) < MAX_TAYLOR_WORK && box_work(2, 4) < 100);
    }
}
