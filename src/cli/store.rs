//! `robbie store check` and `robbie store repair`, and how every command opens the store: writers wait for it, readers copy what they need and let go.
//!
//! sled locks its directory for as long as a database is open, so two processes cannot have
//! one store open at once. Readers (`facts`, `schemas`, `simulate`, `render`, `query`, `plan`,
//! and `explain`/`why` until they record the explanation) therefore open the store, copy its
//! records into memory ([`robbie::Kb::snapshot`]), and close it again within milliseconds;
//! every open, reader or writer, retries while the directory is locked, for up to `--wait`
//! seconds (default 5), and only then says "store in use".

use super::CliError;
use robbie::Kb;
use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

static WAIT: OnceLock<Duration> = OnceLock::new();

/// Set how long opening the store waits for another process (once, from `--wait`).
pub fn set_wait(secs: f64) {
    let _ = WAIT.set(Duration::from_secs_f64(secs.clamp(0.0, 86_400.0)));
}

/// How long opening the store waits for another process.
pub fn wait() -> Duration {
    WAIT.get().copied().unwrap_or(Duration::from_secs(5))
}

/// Open the store for reading: seed it when new, copy it into memory, let go of it.
pub fn open_reader(dir: &Path) -> Result<Kb, CliError> {
    let kb = super::commands::open_kb(dir)?;
    let copy = kb.snapshot()?;
    drop(kb);
    Ok(copy)
}

#[derive(clap::Subcommand, Debug)]
pub enum StoreCmd {
    /// Verify the store against its manifest and re-read every record (exit 0 when sound, 4 when not).
    Check,
    /// Keep every record that reads back, rebuild the database and its manifest, and report
    /// what was dropped (the old files are kept in the store's damaged-N/ directory).
    Repair,
}

pub fn run(dir: &Path, action: &StoreCmd) -> Result<(), CliError> {
    match action {
        StoreCmd::Check => {
            let report = robbie::check_store(dir, wait())?;
            for s in &report.removed_snapshots {
                println!("removed an unfinished sled snapshot: {s}");
            }
            for p in &report.problems {
                println!("unreadable: {}: {}", p.key, p.reason);
            }
            if report.problems.is_empty() {
                println!("store {} is sound: {} record(s), each read back, manifest matches", dir.display(), report.records);
                Ok(())
            } else {
                Err(robbie::StoreError::Corrupt {
                    dir: dir.display().to_string(),
                    detail: format!("{} of {} record(s) do not read back", report.problems.len(), report.records),
                }
                .into())
            }
        }
        StoreCmd::Repair => {
            let report = robbie::repair_store(dir, wait())?;
            for p in &report.dropped {
                println!("dropped {}: {}", p.key, p.reason);
            }
            if report.unreadable > 0 {
                println!("{} entr(ies) could not be read from the database at all", report.unreadable);
            }
            println!(
                "repaired {}: kept {} record(s), dropped {}; the old database files are in {}",
                dir.display(),
                report.kept,
                report.dropped.len() + report.unreadable,
                report.moved_to.as_deref().unwrap_or("-")
            );
            Ok(())
        }
    }
}
