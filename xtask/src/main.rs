//! `cargo xtask` — automation for uavcomp in plain Rust.

const FIGURES: &[(&str, &str)] = &[
    (
        "fig2",
        "Poisson–Delaunay triangulation of UAV projections with UEs and CoMP sets",
    ),
    ("fig3", "case-study communication graph"),
    ("fig4", "formation control: errors vs time, 3D trajectories"),
    (
        "fig5",
        "admissible sets Q0, Q with a tracking-error trajectory",
    ),
    ("fig6", "swarm tracking: errors vs time, 3D trajectories"),
    ("fig7", "densities of S, I, SIR: analysis vs simulation"),
    ("fig8", "coverage vs threshold; ergodic rate vs alpha"),
    ("fig9", "proposed vs without CoMP and vs conventional CoMP"),
];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("repro") => {
            println!("figures of the paper (jobs not implemented yet):");
            for (name, what) in FIGURES {
                println!("  {name}: {what}");
            }
        }
        _ => {
            eprintln!("usage: cargo xtask repro");
            std::process::exit(2);
        }
    }
}
