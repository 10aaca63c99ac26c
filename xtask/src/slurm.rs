//! `cargo xtask slurm up|down`: a one-node Slurm cluster on this machine (installs Debian's
//! `slurm-wlm` and `munge` if absent; root needed), for trying `uavcomp study --slurm --submit`.

use std::path::PathBuf;
use uavcomp_cli::slurm::local::Cluster;

#[derive(clap::Args)]
pub struct SlurmArgs {
    /// up: install if needed, write slurm.conf under --dir, start munged, slurmctld, slurmd;
    /// down: stop the daemons started under --dir (by pid).
    #[arg(value_parser = ["up", "down"])]
    action: String,
    /// Folder of slurm.conf, state, logs and pid files [default: <temp>/uavcomp-slurm].
    #[arg(long)]
    dir: Option<PathBuf>,
}

pub fn slurm(a: &SlurmArgs) {
    let dir = a
        .dir
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join("uavcomp-slurm"));
    if a.action == "down" {
        Cluster::stop_dir(&dir);
        eprintln!("stopped the daemons started under {}", dir.display());
        return;
    }
    match Cluster::start(&dir) {
        Ok(c) => {
            println!("export SLURM_CONF={}", c.conf().display());
            c.keep_running();
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(e.exit_code());
        }
    }
}
