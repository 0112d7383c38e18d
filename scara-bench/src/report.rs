//! Measurements that are not criterion timings (errors, memory, counts) go to plain
//! tab-separated files in `$SCARA_BENCH_OUT`, which `cargo xtask bench` sets and reads back
//! with criterion's `estimates.json` to write the report.

use std::io::Write;
use std::path::PathBuf;

/// `$SCARA_BENCH_OUT`, if set (created if missing).
pub fn out_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os("SCARA_BENCH_OUT")?);
    std::fs::create_dir_all(&dir).ok()?;
    Some(dir)
}

/// Appends `key<TAB>value` to `$SCARA_BENCH_OUT/<file>`; does nothing when it is not set.
pub fn record(file: &str, key: &str, value: impl std::fmt::Display) {
    let Some(dir) = out_dir() else { return };
    let path = dir.join(file);
    let written = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .and_then(|mut f| writeln!(f, "{key}\t{value}"));
    if let Err(e) = written {
        eprintln!("cannot write {}: {e}", path.display());
    }
}

/// True when the benchmark binary runs as a benchmark (`cargo bench`), false in cargo's test
/// mode (`cargo test --all-targets` runs each benchmark once): the expensive extras run only
/// in the former.
pub fn bench_mode() -> bool {
    std::env::args().any(|a| a == "--bench")
}
