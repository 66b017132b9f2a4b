//! `robbie store check` and `robbie store repair` (how every command opens the store, waiting for it or copying it, is `input.rs`).

use super::input::wait;
use super::CliError;
use std::path::Path;

#[derive(clap::Subcommand, Debug)]
pub enum StoreCmd {
    /// Make a new store, seeded with the built-in domain knowledge and schema library (an
    /// existing one is left as it is).
    Init,
    /// Verify the store against its manifest and re-read every record (exit 0 when sound, 4 when not).
    Check,
    /// Keep every record that reads back, rebuild the database and its manifest, and report
    /// what was dropped (the old files are kept in the store's damaged-N/ directory).
    Repair,
}

pub fn run(dir: &Path, action: &StoreCmd, json: bool) -> Result<(), CliError> {
    if matches!(action, StoreCmd::Init) {
        let robbie = super::input::open(dir)?;
        let new = robbie.seeded();
        let episodes = robbie.kb().episode_names()?.len();
        robbie.kb().flush()?;
        if json {
            super::json::print(serde_json::json!({ "store": dir.display().to_string(), "new": new, "episodes": episodes }));
        } else if !new {
            println!("store {} exists already ({episodes} episode(s)); left as it is", dir.display());
        }
        return Ok(());
    }
    if !super::input::store_exists(dir) {
        return Err(CliError::NoStore(dir.display().to_string()));
    }
    let problem = |p: &robbie::Problem| serde_json::json!({ "key": p.key, "reason": p.reason });
    match action {
        StoreCmd::Init => Ok(()),
        StoreCmd::Check => {
            let report = robbie::check_store(dir, wait())?;
            if json {
                super::json::print(serde_json::json!({
                    "store": dir.display().to_string(),
                    "sound": report.problems.is_empty(),
                    "records": report.records,
                    "problems": report.problems.iter().map(problem).collect::<Vec<_>>(),
                    "removed_snapshots": report.removed_snapshots,
                }));
            }
            for s in report.removed_snapshots.iter().filter(|_| !json) {
                println!("removed an unfinished sled snapshot: {s}");
            }
            for p in report.problems.iter().filter(|_| !json) {
                println!("unreadable: {}: {}", p.key, p.reason);
            }
            if report.problems.is_empty() {
                if !json {
                    println!("store {} is sound: {} record(s), each read back, manifest matches", dir.display(), report.records);
                }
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
            if json {
                super::json::print(serde_json::json!({
                    "store": dir.display().to_string(),
                    "kept": report.kept,
                    "dropped": report.dropped.iter().map(problem).collect::<Vec<_>>(),
                    "unreadable": report.unreadable,
                    "moved_to": report.moved_to,
                }));
                return Ok(());
            }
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
