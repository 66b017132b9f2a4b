//! Checking and repairing a store: every record re-read as the commands read it (`robbie store check`), and a store rebuilt from the records that read back (`robbie store repair`).
//!
//! A record is checked on its own (its key's kind, its JSON, its facts text) and then with the
//! rest (the knowledge parses and stratifies as one program, each episode reads against it,
//! each goal-index entry names a stored schema). Repair keeps the records that pass, moves the
//! old database files into `damaged-N/` inside the store (nothing is deleted), and writes the
//! kept records into a fresh database with a fresh manifest.

use crate::kb::{EpisodeRecord, Kb};
use crate::knowledge::Doc;
use crate::storage::{Batch, MemStorage, SledStorage, Storage, StoreError};
use std::path::Path;
use std::time::Duration;

/// A record that does not read back, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub key: String,
    pub reason: String,
}

/// What `store check` found.
#[derive(Clone, Debug, Default)]
pub struct CheckReport {
    pub records: usize,
    pub problems: Vec<Problem>,
    /// Unfinished sled snapshot files removed on opening.
    pub removed_snapshots: Vec<String>,
}

/// What `store repair` did.
#[derive(Clone, Debug, Default)]
pub struct RepairReport {
    pub kept: usize,
    pub dropped: Vec<Problem>,
    /// Entries sled could not read at all.
    pub unreadable: usize,
    /// Where the old database files went.
    pub moved_to: Option<String>,
}

/// Open the store in `dir` (its manifest verified) and re-read every record.
pub fn check_store(dir: &Path, wait: Duration) -> Result<CheckReport, StoreError> {
    crate::storage::no_store_is_an_error(dir)?;
    let st = SledStorage::open_wait(dir, wait)?;
    let removed_snapshots = st.removed_snapshots().to_vec();
    let records = st.scan_prefix(b"")?;
    let problems = check_records(&records);
    Ok(CheckReport { records: records.len(), problems, removed_snapshots })
}

/// Keep every record of the store in `dir` that reads back, rebuild the database and its
/// manifest, and say what was dropped.
pub fn repair_store(dir: &Path, wait: Duration) -> Result<RepairReport, StoreError> {
    crate::storage::no_store_is_an_error(dir)?;
    // Hold sled's lock while the files move: a store in use is not repaired under its user.
    let lock = crate::storage::lock_db_file(dir, wait)?;
    // The old files go aside untouched; sled reads a copy of them (opening rewrites files).
    let moved_to = crate::storage::move_aside(dir)?;
    let (records, unreadable) = SledStorage::salvage_copy(Path::new(&moved_to), &dir.join(".repair-work"))?;
    drop(lock);
    // Drop what does not read back, until what is left reads back together.
    let mut kept = records;
    let mut dropped = Vec::new();
    loop {
        let problems = check_records(&kept);
        if problems.is_empty() {
            break;
        }
        let bad: std::collections::BTreeSet<&str> = problems.iter().map(|p| p.key.as_str()).collect();
        kept.retain(|(k, _)| !bad.contains(String::from_utf8_lossy(k).as_ref()));
        dropped.extend(problems);
    }
    let fresh = SledStorage::open_wait(dir, wait)?;
    let mut b = Batch::default();
    for (k, v) in &kept {
        b.put(k.clone(), v.clone());
    }
    fresh.apply(b)?;
    fresh.flush()?;
    Ok(RepairReport { kept: kept.len(), dropped, unreadable, moved_to: Some(moved_to) })
}

/// Every problem of these records, one record at a time and then together.
pub fn check_records(records: &[(Vec<u8>, Vec<u8>)]) -> Vec<Problem> {
    let mut problems = Vec::new();
    let mut good = Vec::new();
    for (k, v) in records {
        let key = String::from_utf8_lossy(k).into_owned();
        match check_one(&key, v) {
            Ok(()) => good.push((k.clone(), v.clone())),
            Err(reason) => problems.push(Problem { key, reason }),
        }
    }
    if !problems.is_empty() {
        return problems;
    }
    // Together: the knowledge, each episode against it, the goal index.
    let mem = MemStorage::new();
    let mut b = Batch::default();
    for (k, v) in good {
        b.put(k, v);
    }
    if mem.apply(b).is_err() {
        return problems;
    }
    let kb = Kb { storage: Box::new(mem) };
    if let Err(e) = kb.knowledge().and_then(|k| crate::schema::read_schemata(&[&k]).map(|_| ()).map_err(Into::into)) {
        // blame the knowledge records one by one: the ones that do not read with the others
        for key in knowledge_culprits(records) {
            problems.push(Problem { key, reason: format!("the stored knowledge does not read: {e}") });
        }
        return problems;
    }
    for name in kb.episode_names().unwrap_or_default() {
        if let Err(e) = kb.episode(&name) {
            problems.push(Problem { key: format!("e/{name}"), reason: e.to_string() });
        }
    }
    for (k, v) in records {
        let key = String::from_utf8_lossy(k);
        if key.starts_with("g/") {
            let name = String::from_utf8_lossy(v);
            if kb.storage.get(format!("s/{name}").as_bytes()).ok().flatten().is_none() {
                problems.push(Problem { key: key.into_owned(), reason: format!("the goal index names schema `{name}`, which is not stored") });
            }
        }
    }
    problems
}

/// The knowledge and schema records that, added one at a time in key order, break the
/// knowledge (so a repair keeps the longest readable prefix).
fn knowledge_culprits(records: &[(Vec<u8>, Vec<u8>)]) -> Vec<String> {
    let mut text = String::new();
    let mut culprits = Vec::new();
    for (k, v) in records {
        let key = String::from_utf8_lossy(k).into_owned();
        let piece = if let Some(c) = key.strip_prefix("k/") {
            format!("{c}\n")
        } else if key.starts_with("c/") {
            match serde_json::from_slice::<crate::kb::ChunkRecord>(v) {
                Ok(r) => r.text,
                Err(_) => continue,
            }
        } else if key.starts_with("s/") {
            match serde_json::from_slice::<EpisodeRecord>(v) {
                Ok(r) => r.text,
                Err(_) => continue,
            }
        } else {
            continue;
        };
        let mut trial = text.clone();
        trial.push_str(&piece);
        let reads = Doc::parse("store:knowledge", &trial).ok().is_some_and(|d| crate::schema::read_schemata(&[&d]).is_ok());
        if reads {
            text = trial;
        } else {
            culprits.push(key);
        }
    }
    if culprits.is_empty() {
        // nothing alone is to blame: drop the last knowledge record
        if let Some((k, _)) = records.iter().rev().find(|(k, _)| k.starts_with(b"k/") || k.starts_with(b"c/") || k.starts_with(b"s/")) {
            culprits.push(String::from_utf8_lossy(k).into_owned());
        }
    }
    culprits
}

fn check_one(key: &str, v: &[u8]) -> Result<(), String> {
    let record = |what: &str| -> Result<EpisodeRecord, String> {
        let rec: EpisodeRecord = serde_json::from_slice(v).map_err(|e| format!("the {what} record is not JSON of a record: {e}"))?;
        Doc::parse(&format!("store:{key}"), &rec.text).map_err(|e| e.to_string())?;
        Ok(rec)
    };
    if key == "format" {
        return if v == b"robbie-store 1" { Ok(()) } else { Err(format!("unknown format marker {:?}", String::from_utf8_lossy(v))) };
    }
    if let Some(c) = key.strip_prefix("k/") {
        let d = Doc::parse(&format!("store:{key}"), c).map_err(|e| e.to_string())?;
        return if d.module.items.len() == 1 && d.clauses().count() == 1 { Ok(()) } else { Err("a knowledge key must hold one clause".into()) };
    }
    if key.starts_with("c/") {
        if crate::kb::chunk_seq(key.as_bytes()).is_none() {
            return Err("a knowledge chunk key is c/ and 16 hex digits".into());
        }
        let rec: crate::kb::ChunkRecord = serde_json::from_slice(v).map_err(|e| format!("the knowledge chunk is not JSON of a chunk: {e}"))?;
        let d = Doc::parse(&format!("store:{key}"), &rec.text).map_err(|e| e.to_string())?;
        return if d.clauses().count() == d.module.items.len() && !d.module.items.is_empty() {
            Ok(())
        } else {
            Err("a knowledge chunk must hold clauses only".into())
        };
    }
    if let Some(name) = key.strip_prefix("s/") {
        let rec = record("schema")?;
        let d = Doc::parse(key, &rec.text).map_err(|e| e.to_string())?;
        return if d.schema_blocks().any(|b| b.name == name) { Ok(()) } else { Err(format!("the record holds no schema `{name}`")) };
    }
    if let Some(name) = key.strip_prefix("e/") {
        let rec = record("episode")?;
        let d = Doc::parse(key, &rec.text).map_err(|e| e.to_string())?;
        return if d.episodes().any(|b| b.name == name) { Ok(()) } else { Err(format!("the record holds no episode `{name}`")) };
    }
    if key.starts_with("x/") {
        return crate::kb::ExplanationRecord::from_bytes(v).map(|_| ()).map_err(|e| format!("the explanation record is unreadable: {e}"));
    }
    if key.starts_with("g/") {
        return if key.matches('/').count() == 2 { Ok(()) } else { Err("a goal-index key is g/CONCEPT/SCHEMA".into()) };
    }
    Err("not a key robbie writes".into())
}
