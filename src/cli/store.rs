//! `robbie store check` and `robbie store repair` (how every command opens the store, waiting for it or copying it, is `input.rs`).

use super::input::wait;
use super::CliError;
use std::path::Path;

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
