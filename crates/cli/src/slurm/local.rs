//! A one-node Slurm cluster on this machine (Debian's `slurm-wlm` and `munge`, run as root, no
//! systemd), for the integration test, CI and `cargo xtask slurm up|down`. Every wait is bounded
//! and every failure names its reason (with the daemon's log); daemons are stopped by pid.

use crate::{Error, Result, write_atomic};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How long package installation may take.
pub const INSTALL_TIMEOUT: Duration = Duration::from_mins(10);
/// How long the node may take to become idle.
pub const START_TIMEOUT: Duration = Duration::from_mins(1);
const MUNGE_PID: &str = "/run/munge/munged.pid";

/// Runs `cmd` with no stdin, killing it after `timeout`; returns (success, stdout + stderr).
///
/// # Errors
/// The command cannot start, or runs past `timeout`.
pub fn run_bounded(cmd: &mut Command, timeout: Duration) -> Result<(bool, String)> {
    let what = format!("{cmd:?}");
    let dir = std::env::temp_dir().join(format!("uavcomp-cmd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let log = dir.join("out.txt");
    let f = std::fs::File::create(&log).map_err(|e| Error::io(&log, e))?;
    let f2 = f.try_clone().map_err(|e| Error::io(&log, e))?;
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(f)
        .stderr(f2)
        .spawn()
        .map_err(|e| Error::Slurm(format!("cannot run {what}: {e}")))?;
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child
            .try_wait()
            .map_err(|e| Error::Slurm(format!("{what}: {e}")))?
        {
            break s;
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return Err(Error::Slurm(format!(
                "{what} still running after {timeout:?}: killed"
            )));
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&dir);
    Ok((status.success(), text))
}

fn have(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Installs `slurm-wlm` and `munge` with apt-get if `slurmctld`, `slurmd` or `munged` is absent.
///
/// # Errors
/// apt-get failing (its output in the message).
pub fn ensure_installed() -> Result<()> {
    if ["slurmctld", "slurmd", "munged", "sbatch"]
        .iter()
        .all(|p| have(p))
    {
        return Ok(());
    }
    for args in [&["update"][..], &["install", "-y", "slurm-wlm", "munge"]] {
        let (ok, out) = run_bounded(
            Command::new("apt-get")
                .args(args)
                .env("DEBIAN_FRONTEND", "noninteractive"),
            INSTALL_TIMEOUT,
        )?;
        if !ok {
            let tail: String = out
                .lines()
                .rev()
                .take(15)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join("\n");
            return Err(Error::Slurm(format!(
                "apt-get {} failed (root needed):\n{tail}",
                args.join(" ")
            )));
        }
    }
    Ok(())
}

fn hostname() -> Result<String> {
    let p = Path::new("/proc/sys/kernel/hostname");
    Ok(std::fs::read_to_string(p)
        .map_err(|e| Error::io(p, e))?
        .trim()
        .to_string())
}

fn memory_mib() -> Result<u64> {
    let p = Path::new("/proc/meminfo");
    let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
    let kib: u64 = text
        .lines()
        .find_map(|l| l.strip_prefix("MemTotal:"))
        .and_then(|r| r.trim().trim_end_matches("kB").trim().parse().ok())
        .ok_or_else(|| Error::Slurm("no MemTotal in /proc/meminfo".into()))?;
    Ok(kib / 1024 * 9 / 10)
}

/// The slurm.conf of a one-node cluster with its state under `dir`.
///
/// # Errors
/// Hostname or memory unreadable.
pub fn config(dir: &Path) -> Result<String> {
    let host = hostname()?;
    let cpus = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let mem = memory_mib()?;
    let d = dir.display();
    Ok(format!(
        "ClusterName=local\nSlurmctldHost={host}\nAuthType=auth/munge\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSwitchType=switch/none\nMpiDefault=none\nSlurmUser=root\nSlurmdUser=root\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\nSlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\nSlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\nReturnToService=2\nSchedulerType=sched/backfill\nSelectType=select/cons_tres\nSelectTypeParameters=CR_Core\nJobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\nNodeName={host} CPUs={cpus} RealMemory={mem} State=UNKNOWN\nPartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n"
    ))
}

/// A running one-node cluster; dropping it stops the daemons it started.
#[derive(Debug)]
pub struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    keep: bool,
}

fn tail(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    format!(
        "{}:\n{}",
        path.display(),
        lines[lines.len().saturating_sub(10)..].join("\n")
    )
}

fn read_pid(path: &Path) -> Option<u32> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// Sends SIGTERM to `pid`, waits up to 10 s for it to exit, then SIGKILL.
fn stop_pid(pid: u32) {
    let _ = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status();
    let t0 = Instant::now();
    while alive(pid) && t0.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(100));
    }
    if alive(pid) {
        let _ = Command::new("kill")
            .args(["-KILL", &pid.to_string()])
            .status();
    }
}

impl Cluster {
    /// Installs Slurm if needed, writes `dir/slurm.conf`, starts munged (unless running),
    /// slurmctld and slurmd, and waits (≤ [`START_TIMEOUT`]) for the node to be idle.
    ///
    /// # Errors
    /// Any step failing, with the reason and the daemons' logs.
    pub fn start(dir: &Path) -> Result<Self> {
        ensure_installed()?;
        for sub in ["state", "spool"] {
            let d = dir.join(sub);
            std::fs::create_dir_all(&d).map_err(|e| Error::io(&d, e))?;
        }
        let conf = dir.join("slurm.conf");
        write_atomic(&conf, config(dir)?.as_bytes())?;
        let cluster = Self {
            dir: dir.into(),
            conf,
            keep: false,
        };
        cluster.start_munge()?;
        for daemon in ["slurmctld", "slurmd"] {
            let (ok, out) = run_bounded(
                Command::new(daemon).arg("-f").arg(&cluster.conf),
                Duration::from_secs(30),
            )?;
            if !ok {
                return Err(Error::Slurm(format!(
                    "{daemon} did not start: {out}\n{}",
                    tail(&dir.join(format!("{daemon}.log")))
                )));
            }
        }
        cluster.wait_idle()?;
        Ok(cluster)
    }

    fn start_munge(&self) -> Result<()> {
        if read_pid(Path::new(MUNGE_PID)).is_some_and(alive) {
            return Ok(());
        }
        let (ok, out) = run_bounded(
            Command::new("mkdir").args(["-p", "/run/munge"]),
            Duration::from_secs(10),
        )?;
        let (ok2, out2) = run_bounded(
            Command::new("chown").args(["munge:munge", "/run/munge"]),
            Duration::from_secs(10),
        )?;
        if !ok || !ok2 {
            return Err(Error::Slurm(format!(
                "cannot prepare /run/munge: {out}{out2}"
            )));
        }
        let (ok, out) = run_bounded(
            Command::new("su").args(["-s", "/bin/bash", "munge", "-c", "munged --num-threads=4"]),
            Duration::from_secs(30),
        )?;
        if !ok {
            return Err(Error::Slurm(format!("munged did not start: {out}")));
        }
        // Remember that we started it, so that stop() stops it.
        let pid = read_pid(Path::new(MUNGE_PID))
            .ok_or_else(|| Error::Slurm(format!("munged wrote no {MUNGE_PID}")))?;
        write_atomic(&self.dir.join("munged.pid"), pid.to_string().as_bytes())
    }

    fn wait_idle(&self) -> Result<()> {
        let t0 = Instant::now();
        let mut last = String::new();
        while t0.elapsed() < START_TIMEOUT {
            let (ok, out) = run_bounded(
                self.command("sinfo").args(["-h", "-o", "%T"]),
                Duration::from_secs(20),
            )?;
            if ok && out.lines().any(|l| l.trim() == "idle") {
                return Ok(());
            }
            last = out;
            std::thread::sleep(Duration::from_millis(500));
        }
        Err(Error::Slurm(format!(
            "the node is not idle after {START_TIMEOUT:?} (sinfo: '{}')\n{}\n{}",
            last.trim(),
            tail(&self.dir.join("slurmctld.log")),
            tail(&self.dir.join("slurmd.log"))
        )))
    }

    /// The path of slurm.conf (set `SLURM_CONF` to it for sbatch, squeue, sinfo).
    pub fn conf(&self) -> &Path {
        &self.conf
    }

    /// A command with `SLURM_CONF` set to this cluster's configuration.
    pub fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// Waits until none of `jobs` is pending or running (≤ `timeout`).
    ///
    /// # Errors
    /// Still queued after `timeout` (with squeue's reasons and the logs).
    pub fn wait_jobs(&self, jobs: &[String], timeout: Duration) -> Result<()> {
        let t0 = Instant::now();
        let list = jobs.join(",");
        loop {
            let (ok, out) = run_bounded(
                self.command("squeue")
                    .args(["-h", "-j", &list, "-o", "%i %T %r"]),
                Duration::from_secs(20),
            )?;
            if ok && out.trim().is_empty() {
                return Ok(());
            }
            if t0.elapsed() > timeout {
                return Err(Error::Slurm(format!(
                    "jobs {list} still queued after {timeout:?}:\n{out}\n{}",
                    tail(&self.dir.join("slurmctld.log"))
                )));
            }
            std::thread::sleep(Duration::from_millis(500));
        }
    }

    /// Leaves the daemons running when dropped (`cargo xtask slurm up`).
    pub fn keep_running(mut self) {
        self.keep = true;
    }

    /// Stops the daemons started under `dir` (slurmd, slurmctld, and munged if started there).
    pub fn stop_dir(dir: &Path) {
        for f in ["slurmd.pid", "slurmctld.pid", "munged.pid"] {
            let p = dir.join(f);
            if let Some(pid) = read_pid(&p) {
                stop_pid(pid);
            }
            let _ = std::fs::remove_file(&p);
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.keep {
            Self::stop_dir(&self.dir);
        }
    }
}
