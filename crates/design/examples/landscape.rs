//! Prints a coarse landscape (not part of the library): coverage over (height, λ).
use rayon::prelude::*;
use stochgeo::{Analysis, Channel, Environment, HeightLaw, Network, Noise};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let env: Environment = a[1].parse().unwrap();
    let k: usize = a[2].parse().unwrap();
    let p: f64 = a[3].parse().unwrap();
    let hs = [10.0, 30.0, 60.0, 100.0, 150.0, 250.0, 400.0];
    let ls = [1.0, 4.0, 16.0, 64.0];
    let noise = Noise::new(p, 2e9, 10e6, 7.0).unwrap();
    let pts: Vec<(f64, f64)> = ls.iter().flat_map(|&l| hs.iter().map(move |&h| (l, h))).collect();
    let r: Vec<_> = pts.par_iter().map(|&(l, h)| {
        let net = Network::builder().density_per_km2(l).heights(HeightLaw::Fixed(h)).comp_size(k).disk(3000.0)
            .channel(Channel::environment(env).with_noise(noise)).build().unwrap();
        let ev = net.evaluator(Analysis::Exact).unwrap();
        (l, h, ev.coverage(&[1.0]).map(|v| v[0]))
    }).collect();
    for (l, h, c) in r { println!("{env} k={k} P={p} λ={l} h={h}: {c:?}"); }
}
