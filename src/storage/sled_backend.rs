//! The on-disk [`Storage`]: one sled database per store directory, with its manifest inside the same atomic batch.
//!
//! sled may read a damaged log as an empty or shortened database instead of failing, so the
//! store carries a manifest: the record count, an order-independent digest (the wrapping sum of
//! an FNV-1a hash of each key and value) and a generation number. The manifest lives in the
//! database itself, under the reserved key [`MANIFEST_KEY`], and every [`Batch`] updates it in
//! the same sled batch as the data, so no kill can leave the two disagreeing (sled recovers a
//! batch whole or not at all). A second copy of the generation, `robbie-manifest` beside the
//! database, is written (by rename) after each flush; it is a lower bound: a database whose
//! generation is below it has lost acknowledged writes and is `Corrupt`, one above it was
//! killed between its flush and the file's rename and is fine.
//!
//! A directory with a database but no `robbie-manifest` file is refused (`ManifestLost`): it
//! is not a robbie store, or one whose manifest is lost, and `robbie store repair` is the way
//! out; it is never taken for a new store. A new store writes its manifest file before sled
//! creates the database. Leftover `snap.*.generating` files (a snapshot sled was writing when
//! it was killed, sled issue #1527) are removed before opening: sled renames a snapshot into
//! place only once it is complete, so such a file holds nothing the log does not.

use super::{Batch, Storage, StoreError};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The reserved key of the in-database manifest (never seen through [`Storage`]).
pub const MANIFEST_KEY: &[u8] = b"\0robbie-manifest";
const MANIFEST_FILE: &str = "robbie-manifest";
const FORMAT_LINE: &str = "robbie-store 2";

pub struct SledStorage {
    db: sled::Db,
    dir: String,
    path: PathBuf,
    removed: Vec<String>,
}

/// The manifest: what the database must hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Manifest {
    pub generation: u64,
    pub records: u64,
    pub digest: u64,
}

impl Manifest {
    fn text(&self) -> String {
        format!("{FORMAT_LINE}\ngeneration {}\nrecords {}\ndigest {:016x}\n", self.generation, self.records, self.digest)
    }
    fn parse(text: &str) -> Option<Manifest> {
        let mut lines = text.lines();
        if lines.next()? != FORMAT_LINE {
            return None;
        }
        let mut field = |name: &str| lines.next()?.strip_prefix(name)?.strip_prefix(' ').map(str::to_string);
        let generation = field("generation")?.parse().ok()?;
        let records = field("records")?.parse().ok()?;
        let digest = u64::from_str_radix(&field("digest")?, 16).ok()?;
        Some(Manifest { generation, records, digest })
    }
    fn add(&mut self, k: &[u8], v: &[u8]) {
        self.records += 1;
        self.digest = self.digest.wrapping_add(record_hash(k, v));
    }
    fn sub(&mut self, k: &[u8], v: &[u8]) {
        self.records = self.records.saturating_sub(1);
        self.digest = self.digest.wrapping_sub(record_hash(k, v));
    }
}

/// FNV-1a of `k \0 v \0`.
fn record_hash(k: &[u8], v: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in [k, b"\0", v, b"\0"] {
        for &b in part {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

impl SledStorage {
    /// Open (or create) the store in `dir`, failing at once when another process holds it.
    pub fn open(dir: &Path) -> Result<SledStorage, StoreError> {
        SledStorage::open_wait(dir, Duration::ZERO)
    }

    /// Open (or create) the store in `dir`, retrying for up to `wait` while another process
    /// holds it (then `InUse`). A damaged store is `Corrupt`, a database without its manifest
    /// file `ManifestLost`; neither panics.
    pub fn open_wait(dir: &Path, wait: Duration) -> Result<SledStorage, StoreError> {
        let st = open_retrying(dir, wait, false)?;
        st.verify()?;
        Ok(st)
    }

    /// Open without checking the manifest (for `store repair`), creating the manifest file
    /// when it is missing.
    pub fn open_unchecked(dir: &Path, wait: Duration) -> Result<SledStorage, StoreError> {
        open_retrying(dir, wait, true)
    }

    /// The manifest stored in the database; a store that has none yet (new, or written
    /// before manifests moved into the database) is summarised afresh.
    pub fn manifest(&self) -> Result<Manifest, StoreError> {
        match self.db.get(MANIFEST_KEY).map_err(|e| self.err(e))? {
            None => self.summary(),
            Some(v) => Manifest::parse(&String::from_utf8_lossy(&v))
                .ok_or_else(|| self.corrupt("its manifest record is unreadable".into())),
        }
    }

    /// Count and digest of every record (the manifest key excluded), reading each one.
    pub fn summary(&self) -> Result<Manifest, StoreError> {
        let mut m = Manifest::default();
        for r in self.db.iter() {
            let (k, v) = r.map_err(|e| self.err(e))?;
            if &k[..] != MANIFEST_KEY {
                m.add(&k, &v);
            }
        }
        Ok(m)
    }

    /// Every record that reads back from a copy of the database files in `from` (made in
    /// `work`, removed after), and how many entries could not be read; the files in `from`
    /// are not changed (opening sled rewrites its files).
    pub fn salvage_copy(from: &Path, work: &Path) -> Result<(Vec<(Vec<u8>, Vec<u8>)>, usize), StoreError> {
        let io = |e: std::io::Error| StoreError::Io { dir: from.display().to_string(), detail: format!("cannot copy the old database: {e}") };
        let _ = std::fs::remove_dir_all(work);
        copy_dir(from, work).map_err(io)?;
        let found = match SledStorage::open_unchecked(work, Duration::ZERO) {
            Ok(st) => st.salvage(),
            Err(_) => (Vec::new(), 1),
        };
        let _ = std::fs::remove_dir_all(work);
        Ok(found)
    }

    /// The unfinished snapshot files removed when opening.
    pub fn removed_snapshots(&self) -> &[String] {
        &self.removed
    }

    /// Every record that reads back, and how many could not be read (for `store repair`).
    pub fn salvage(&self) -> (Vec<(Vec<u8>, Vec<u8>)>, usize) {
        let mut kept = Vec::new();
        let mut lost = 0;
        for r in self.db.iter() {
            match r {
                Ok((k, v)) if &k[..] != MANIFEST_KEY => kept.push((k.to_vec(), v.to_vec())),
                Ok(_) => {}
                Err(_) => lost += 1,
            }
        }
        (kept, lost)
    }

    /// Rewrite the manifest from what the database holds now (a new generation), flush, and
    /// write the manifest file.
    pub fn reseal(&self) -> Result<Manifest, StoreError> {
        let old = self.manifest().unwrap_or_default();
        let file = read_file_generation(&self.path).unwrap_or(0);
        let mut m = self.summary()?;
        m.generation = old.generation.max(file) + 1;
        self.db.insert(MANIFEST_KEY, m.text().into_bytes()).map_err(|e| self.err(e))?;
        self.flush()?;
        Ok(m)
    }

    fn verify(&self) -> Result<(), StoreError> {
        if self.db.get(MANIFEST_KEY).map_err(|e| self.err(e))?.is_none() {
            return self.verify_v1();
        }
        let want = self.manifest()?;
        let found = self.summary()?;
        if (want.records, want.digest) != (found.records, found.digest) {
            return Err(self.corrupt(format!(
                "its contents do not match its manifest (manifest: records {}; found: records {})",
                want.records, found.records
            )));
        }
        let file = read_file_generation(&self.path).map_err(|detail| self.corrupt(detail))?;
        if want.generation < file {
            return Err(self.corrupt(format!(
                "it has lost committed writes (database at generation {}, its manifest file at generation {file})",
                want.generation
            )));
        }
        Ok(())
    }

    /// A store without a manifest record: new (empty), or of the first format, whose manifest
    /// file held the record count and an ordered digest.
    fn verify_v1(&self) -> Result<(), StoreError> {
        let text = std::fs::read_to_string(self.path.join(MANIFEST_FILE)).unwrap_or_default();
        if !text.starts_with("robbie-store 1\n") {
            let generation = read_file_generation(&self.path).map_err(|d| self.corrupt(d))?;
            return if !self.db.is_empty() {
                Err(self.corrupt("its manifest record is missing".into()))
            } else if generation > 0 {
                Err(self.corrupt(format!("it has lost committed writes (an empty database, its manifest file at generation {generation})")))
            } else {
                Ok(())
            };
        }
        let mut n = 0;
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for r in self.db.iter() {
            let (k, v) = r.map_err(|e| self.err(e))?;
            n += 1;
            for part in [&k[..], b"\0", &v[..], b"\0"] {
                for &b in part {
                    h ^= b as u64;
                    h = h.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
        }
        if text != format!("robbie-store 1\nrecords {n}\ndigest {h:016x}\n") {
            let expected = text.lines().nth(1).unwrap_or("an unreadable manifest").to_string();
            return Err(self.corrupt(format!("its contents do not match its manifest (manifest: {expected}; found: records {n})")));
        }
        Ok(())
    }

    fn write_manifest_file(&self, generation: u64) -> Result<(), StoreError> {
        write_manifest_file(&self.path, generation).map_err(|e| StoreError::Io { dir: self.dir.clone(), detail: format!("cannot write the manifest: {e}") })
    }

    fn corrupt(&self, detail: String) -> StoreError {
        StoreError::Corrupt { dir: self.dir.clone(), detail }
    }

    fn err(&self, e: sled::Error) -> StoreError {
        classify(e, &self.dir)
    }
}

/// Open sled in `dir`, retrying while the directory is locked by another process.
fn open_retrying(dir: &Path, wait: Duration, repairing: bool) -> Result<SledStorage, StoreError> {
    let shown = dir.display().to_string();
    let io = |e: std::io::Error| StoreError::Io { dir: shown.clone(), detail: e.to_string() };
    if dir.exists() && !dir.is_dir() {
        return Err(StoreError::Io { dir: shown, detail: "it is a file, not a directory".into() });
    }
    let has_manifest = dir.join(MANIFEST_FILE).exists();
    let has_db = dir.join("db").exists() || dir.join("conf").exists();
    if !has_manifest {
        if has_db && !repairing {
            return Err(StoreError::ManifestLost { dir: shown });
        }
        // A new store (or one being repaired): the manifest file comes before the database.
        std::fs::create_dir_all(dir).map_err(io)?;
        write_manifest_file(dir, 0).map_err(io)?;
    }
    let deadline = Instant::now() + wait;
    let mut pause = Duration::from_millis(5);
    let mut removed = Vec::new();
    loop {
        // only with sled's lock held: another process may be writing a snapshot right now
        match lock_db_file(dir, Duration::ZERO) {
            Ok(lock) => {
                removed.extend(remove_unfinished_snapshots(dir));
                drop(lock);
            }
            Err(_) if Instant::now() < deadline => {
                std::thread::sleep(pause);
                pause = (pause * 2).min(Duration::from_millis(50));
                continue;
            }
            Err(e) => return Err(e),
        }
        match open_sled(dir, &shown) {
            Ok(db) => return Ok(SledStorage { db, dir: shown, path: dir.to_path_buf(), removed }),
            Err(StoreError::InUse { .. }) if Instant::now() < deadline => {
                std::thread::sleep(pause.min(deadline.saturating_duration_since(Instant::now())));
                pause = (pause * 2).min(Duration::from_millis(50));
            }
            Err(e) => return Err(e),
        }
    }
}

fn open_sled(dir: &Path, shown: &str) -> Result<sled::Db, StoreError> {
    // sled's default page cache is 1 GB; robbie's records are read once per command
    let config = sled::Config::new().path(dir).cache_capacity(64 << 20);
    // sled is beta: some damaged files make it panic rather than return an error.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let opened = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| config.open()));
    std::panic::set_hook(hook);
    match opened {
        Ok(Ok(db)) => Ok(db),
        Ok(Err(e)) => Err(classify(e, shown)),
        Err(_) => Err(StoreError::Corrupt { dir: shown.to_string(), detail: "the database files could not be read".into() }),
    }
}

/// Remove `snap.*.generating` files: snapshots sled did not finish writing (sled #1527).
pub fn remove_unfinished_snapshots(dir: &Path) -> Vec<String> {
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return removed };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("snap.") && name.ends_with(".generating") && std::fs::remove_file(e.path()).is_ok() {
            removed.push(name);
        }
    }
    removed
}

/// The generation in `dir/robbie-manifest` (0 for the format before generations).
fn read_file_generation(dir: &Path) -> Result<u64, String> {
    let text = std::fs::read_to_string(dir.join(MANIFEST_FILE)).map_err(|e| format!("its manifest file cannot be read: {e}"))?;
    if text.starts_with("robbie-store 1\n") {
        return Ok(0);
    }
    let mut lines = text.lines();
    if lines.next() != Some(FORMAT_LINE) {
        return Err("its manifest file is unreadable".into());
    }
    lines
        .next()
        .and_then(|l| l.strip_prefix("generation "))
        .and_then(|g| g.parse().ok())
        .ok_or_else(|| "its manifest file is unreadable".into())
}

fn write_manifest_file(dir: &Path, generation: u64) -> std::io::Result<()> {
    use std::io::Write;
    let path = dir.join(MANIFEST_FILE);
    let tmp = dir.join(format!("{MANIFEST_FILE}.{}.tmp", std::process::id()));
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(format!("{FORMAT_LINE}\ngeneration {generation}\n").as_bytes())?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, &path)?;
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

fn classify(e: sled::Error, dir: &str) -> StoreError {
    match e {
        sled::Error::Io(io) => {
            let text = io.to_string();
            if io.kind() == std::io::ErrorKind::WouldBlock || text.contains("lock") {
                StoreError::InUse { dir: dir.to_string() }
            } else {
                StoreError::Io { dir: dir.to_string(), detail: text }
            }
        }
        sled::Error::Corruption { .. } => {
            let text = e.to_string();
            let detail = text.split(" backtrace").next().unwrap_or(&text).to_string();
            StoreError::Corrupt { dir: dir.to_string(), detail }
        }
        other => StoreError::Corrupt { dir: dir.to_string(), detail: other.to_string() },
    }
}

impl Storage for SledStorage {
    fn get(&self, key: &[u8]) -> Result<Option<Vec<u8>>, StoreError> {
        if key == MANIFEST_KEY {
            return Ok(None);
        }
        Ok(self.db.get(key).map_err(|e| self.err(e))?.map(|v| v.to_vec()))
    }
    fn scan_prefix(&self, prefix: &[u8]) -> Result<Vec<(Vec<u8>, Vec<u8>)>, StoreError> {
        self.db
            .scan_prefix(prefix)
            .filter(|r| !matches!(r, Ok((k, _)) if &k[..] == MANIFEST_KEY))
            .map(|r| r.map(|(k, v)| (k.to_vec(), v.to_vec())).map_err(|e| self.err(e)))
            .collect()
    }
    /// The batch and the updated manifest go into one sled batch.
    fn apply(&self, batch: Batch) -> Result<(), StoreError> {
        let mut m = self.manifest()?;
        // the final value of each key, in order (a key may be written twice in one batch)
        let mut last: std::collections::BTreeMap<Vec<u8>, Option<Vec<u8>>> = std::collections::BTreeMap::new();
        for (k, v) in batch.ops {
            if k != MANIFEST_KEY {
                last.insert(k, v);
            }
        }
        let mut b = sled::Batch::default();
        for (k, v) in last {
            if let Some(old) = self.db.get(&k).map_err(|e| self.err(e))? {
                m.sub(&k, &old);
            }
            match v {
                Some(v) => {
                    m.add(&k, &v);
                    b.insert(k, v);
                }
                None => b.remove(k),
            }
        }
        m.generation += 1;
        b.insert(MANIFEST_KEY, m.text().into_bytes());
        self.db.apply_batch(b).map_err(|e| self.err(e))
    }
    fn flush(&self) -> Result<(), StoreError> {
        self.db.flush().map_err(|e| self.err(e))?;
        let m = self.manifest()?;
        if read_file_generation(&self.path).map_or(true, |g| g < m.generation) {
            self.write_manifest_file(m.generation)?;
        }
        Ok(())
    }
}

/// Take the lock sled takes (an exclusive `flock` of `db`), retrying for up to `wait`.
pub fn lock_db_file(dir: &Path, wait: Duration) -> Result<Option<std::fs::File>, StoreError> {
    use std::os::unix::io::AsRawFd;
    let Ok(f) = std::fs::File::open(dir.join("db")) else { return Ok(None) };
    let deadline = std::time::Instant::now() + wait;
    loop {
        // SAFETY: flock on a file descriptor this function owns.
        if unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
            return Ok(Some(f));
        }
        if std::time::Instant::now() >= deadline {
            return Err(StoreError::InUse { dir: dir.display().to_string() });
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}


/// Checking or repairing a directory that does not exist would create a store there.
pub fn no_store_is_an_error(dir: &Path) -> Result<(), StoreError> {
    if dir.exists() {
        Ok(())
    } else {
        Err(StoreError::Io { dir: dir.display().to_string(), detail: "there is no store there".into() })
    }
}

/// Move the database files of `dir` into a new `dir/damaged-N/`.
pub fn move_aside(dir: &Path) -> Result<String, StoreError> {
    let io = |e: std::io::Error| StoreError::Io { dir: dir.display().to_string(), detail: format!("cannot move the old database aside: {e}") };
    let mut n = 1;
    while dir.join(format!("damaged-{n}")).exists() {
        n += 1;
    }
    let aside = dir.join(format!("damaged-{n}"));
    std::fs::create_dir_all(&aside).map_err(io)?;
    for e in std::fs::read_dir(dir).map_err(io)?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("damaged-") || name.starts_with('.') {
            continue;
        }
        std::fs::rename(e.path(), aside.join(&name)).map_err(io)?;
    }
    Ok(aside.display().to_string())
}


/// Copy a directory tree (the store's files, for repair to read without changing them).
pub fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)?.flatten() {
        let target = to.join(e.file_name());
        if e.file_type()?.is_dir() {
            copy_dir(&e.path(), &target)?;
        } else {
            std::fs::copy(e.path(), target)?;
        }
    }
    Ok(())
}
