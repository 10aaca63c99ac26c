#![allow(missing_docs)]
use uavcomp::stochgeo::{HeightLaw, Network};
fn main() {
    let cases: Vec<(f64, f64, usize, f64, HeightLaw)> = vec![
        (16.0, 2.8, 4, 100.0, HeightLaw::default()),
        (16.0, 2.8, 4, 50.0, HeightLaw::default()),
        (4.0, 4.0, 2, 100.0, HeightLaw::default()),
        (4.0, 4.0, 1, 80.0, HeightLaw::Fixed(100.0)),
        (50.0, 2.3, 8, 100.0, HeightLaw::Uniform { min: 0.0, max: 200.0 }),
        (10.0, 6.0, 16, 99.5, HeightLaw::Uniform { min: 5.0, max: 150.0 }),
    ];
    for (l, a, k, m, h) in cases {
        let net = Network::builder().density_per_km2(l).alpha(a).k(k).nakagami(m, 1.0).heights(h).build().unwrap();
        let t = std::time::Instant::now();
        match uavcomp_tests::compare(&net, &[-10.0, -5.0, 0.0, 5.0, 10.0, 20.0], 2_000_000, 7) {
            Ok(c) => println!("λ={l} α={a} k={k} m={m}: {} worst {:.2}σ {:.5} abs ({:.1} s) {:?}", c.analysis, c.worst_sigma(), c.worst_abs(), t.elapsed().as_secs_f64(), c.points.iter().map(|p| (p.1, p.2)).collect::<Vec<_>>()),
            Err(e) => println!("λ={l} α={a} k={k} m={m}: ERROR {e}"),
        }
    }
}
