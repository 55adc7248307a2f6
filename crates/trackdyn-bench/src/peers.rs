//! The scipy peers: the scripts a user would write instead of trackdyn,
//! timed beside it in the same criterion invocation.
//!
//! A peer is a Python script under `crates/trackdyn-bench/peers/`. It reads
//! its inputs (usually the `.npy` arrays of [`export_matrices`], the same
//! arrays `trackdyn matrices` writes), does its set-up untimed, runs its
//! computation `--iterations N` times under `time.perf_counter`, and prints
//! one JSON line `{"seconds": total, "iterations": N, ...}` last on stdout
//! (further keys, e.g. a result to check, are the script's own). A bench
//! hands [`Peer::time`] to criterion's `iter_custom`, so the interpreter's
//! start-up and imports never count, only the computation, as for our side.
//!
//! The interpreter is `$TRACKDYN_PEER_PYTHON`, else `python3`; it needs
//! numpy and scipy (`python3 -m pip install numpy scipy`). Without them
//! [`Peer::find`] says why and the bench skips its peers, so the benches
//! still build and run on a machine without scipy. BLAS threads are pinned
//! by `OMP_NUM_THREADS`, `OPENBLAS_NUM_THREADS` and `MKL_NUM_THREADS`, so a
//! one-thread comparison is one thread on both sides.

use crate::BenchError;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;
use trackdyn::scenario::Loaded;

/// The directory of the peer scripts.
pub fn peers_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("peers")
}

/// What a peer run printed: its timed total and the whole JSON line.
#[derive(Clone, Debug)]
pub struct PeerTiming {
    /// Wall time of the timed iterations together.
    pub elapsed: Duration,
    /// Iterations timed.
    pub iterations: u64,
    /// The JSON line as printed (the script's own keys included).
    pub line: String,
}

/// A Python interpreter with numpy and scipy, and the BLAS thread count its
/// peers run with.
#[derive(Clone, Debug)]
pub struct Peer {
    python: PathBuf,
    threads: usize,
    /// The scipy version the interpreter imports (stated in the docs' tables).
    pub scipy_version: String,
}

impl Peer {
    /// The interpreter, if it imports numpy and scipy; otherwise why not.
    /// Peers run on `threads` BLAS threads.
    pub fn find(threads: usize) -> Result<Self, String> {
        let python = std::env::var_os("TRACKDYN_PEER_PYTHON")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from("python3"));
        let out = Command::new(&python)
            .args(["-c", "import numpy, scipy; print(scipy.__version__)"])
            .output()
            .map_err(|e| format!("{}: {e}", python.display()))?;
        if !out.status.success() {
            return Err(format!(
                "{} does not import numpy and scipy (python3 -m pip install numpy scipy, or set TRACKDYN_PEER_PYTHON)",
                python.display()
            ));
        }
        Ok(Self {
            python,
            threads: threads.max(1),
            scipy_version: String::from_utf8_lossy(&out.stdout).trim().to_string(),
        })
    }

    /// Run `peers/SCRIPT --iterations N ARGS…` and read its timing line.
    pub fn run(
        &self,
        script: &str,
        args: &[String],
        iterations: u64,
    ) -> Result<PeerTiming, BenchError> {
        let path = peers_dir().join(script);
        let t = self.threads.to_string();
        let out = Command::new(&self.python)
            .arg(&path)
            .arg("--iterations")
            .arg(iterations.max(1).to_string())
            .args(args)
            .env("OMP_NUM_THREADS", &t)
            .env("OPENBLAS_NUM_THREADS", &t)
            .env("MKL_NUM_THREADS", &t)
            .output()
            .map_err(|e| BenchError::Peer(format!("{}: {e}", path.display())))?;
        if !out.status.success() {
            return Err(BenchError::Peer(format!(
                "{} exited with {}: {}",
                path.display(),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        let stdout = String::from_utf8_lossy(&out.stdout);
        let line = stdout
            .lines()
            .rev()
            .find(|l| l.trim_start().starts_with('{'))
            .ok_or_else(|| BenchError::Peer(format!("{} printed no JSON line", path.display())))?
            .trim()
            .to_string();
        let v: serde_json::Value = serde_json::from_str(&line)
            .map_err(|e| BenchError::Peer(format!("{}: {e} in {line}", path.display())))?;
        let seconds = v["seconds"]
            .as_f64()
            .filter(|s| s.is_finite() && *s >= 0.0)
            .ok_or_else(|| {
                BenchError::Peer(format!("{}: no \"seconds\" in {line}", path.display()))
            })?;
        Ok(PeerTiming {
            elapsed: Duration::from_secs_f64(seconds),
            iterations: v["iterations"].as_u64().unwrap_or(iterations),
            line,
        })
    }

    /// For criterion's `iter_custom`: the timed total of `iterations` runs
    /// of the peer. A failing peer is a bench failure (it panics with the
    /// script's message), as a failing run of ours is.
    pub fn time(&self, script: &str, args: &[String], iterations: u64) -> Duration {
        match self.run(script, args, iterations) {
            Ok(t) => t.elapsed,
            Err(e) => panic!("{e}"),
        }
    }
}

/// Write the linear model of `loaded` to `dir` as `trackdyn matrices`
/// does: one `NAME.npy` per array of
/// [`trackdyn::analysis::matrices::Matrices::exported`] (C order) and an
/// `index.json` with each file's shape, the operating point and the
/// channel names.
pub fn export_matrices(loaded: &Loaded, dir: &Path) -> Result<(), BenchError> {
    let m = trackdyn::analysis::matrices::matrices(loaded)
        .map_err(|e| BenchError::Peer(format!("matrices: {e}")))?;
    std::fs::create_dir_all(dir)
        .map_err(|e| BenchError::Peer(format!("{}: {e}", dir.display())))?;
    let io = |e: trackdyn_io::IoError| BenchError::Peer(e.to_string());
    let mut files = serde_json::Map::new();
    for a in m.exported() {
        let file = format!("{}.npy", a.name);
        let shape = if a.vector {
            trackdyn_io::npy::write_vector(&dir.join(&file), a.values.as_slice()).map_err(io)?;
            serde_json::json!([a.values.nrows()])
        } else {
            let (r, c) = a.values.shape();
            trackdyn_io::npy::write_matrix(&dir.join(&file), r, c, &a.row_major()).map_err(io)?;
            serde_json::json!([r, c])
        };
        files.insert(file, serde_json::json!({ "shape": shape }));
    }
    let index = serde_json::json!({
        "operating_point": { "speed_m_per_s": m.linear.op.v_ref, "acceleration_m_per_s2": m.linear.op.a_ref },
        "channels": m.model.channels.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "files": files,
    });
    trackdyn_io::json::write_json_pretty(&dir.join("index.json"), &index).map_err(io)?;
    Ok(())
}

/// A fresh scratch directory for a bench's peer inputs, under the target
/// directory (`target/peers/NAME`), emptied first.
pub fn scratch_dir(name: &str) -> Result<PathBuf, BenchError> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../target/peers")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)
        .map_err(|e| BenchError::Peer(format!("{}: {e}", dir.display())))?;
    Ok(dir)
}
