//! The on-disk [`Storage`]: one sled database per store directory, lock and corruption errors made plain.
//!
//! sled may read a damaged log as an empty or shortened database instead of failing, so every
//! flush also writes a manifest (`robbie-manifest`: record count and an FNV-1a digest of all
//! keys and values, replaced atomically by rename). Opening a store whose contents do not match
//! its manifest is `Corrupt`, and nothing is written to it.

use super::{Batch, Storage, StoreError};
use std::path::Path;

pub struct SledStorage {
    db: sled::Db,
    dir: String,
}

impl SledStorage {
    /// Open (or create) the store in `dir`. A store open in another process is `InUse`;
    /// a damaged one is `Corrupt`; neither panics.
    pub fn open(dir: &Path) -> Result<SledStorage, StoreError> {
        let shown = dir.display().to_string();
        if dir.exists() && !dir.is_dir() {
            return Err(StoreError::Io { dir: shown, detail: "it is a file, not a directory".into() });
        }
        let config = sled::Config::new().path(dir);
        // sled is beta: some damaged files make it panic rather than return an error.
        let opened = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| config.open()));
        let db = match opened {
            Ok(Ok(db)) => db,
            Ok(Err(e)) => return Err(classify(e, &shown)),
            Err(_) => return Err(StoreError::Corrupt { dir: shown, detail: "the database files could not be read".into() }),
        };
        let st = SledStorage { db, dir: shown };
        st.verify_manifest(dir)?;
        Ok(st)
    }

    fn manifest_path(&self) -> std::path::PathBuf {
        Path::new(&self.dir).join("robbie-manifest")
    }

    /// Record count and digest of everything stored.
    fn summary(&self) -> Result<(usize, u64), StoreError> {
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
        Ok((n, h))
    }

    fn verify_manifest(&self, dir: &Path) -> Result<(), StoreError> {
        let path = dir.join("robbie-manifest");
        let Ok(text) = std::fs::read_to_string(&path) else {
            // No manifest: a store never flushed by robbie, which must then be empty.
            return if self.db.is_empty() {
                Ok(())
            } else {
                Err(StoreError::Corrupt { dir: self.dir.clone(), detail: "its manifest (robbie-manifest) is missing".into() })
            };
        };
        let (n, h) = self.summary()?;
        let want = format!("robbie-store 1\nrecords {n}\ndigest {h:016x}\n");
        if text != want {
            let expected = text.lines().nth(1).unwrap_or("an unreadable manifest").to_string();
            return Err(StoreError::Corrupt {
                dir: self.dir.clone(),
                detail: format!("its contents do not match its manifest (manifest: {expected}; found: records {n})"),
            });
        }
        Ok(())
    }

    fn write_manifest(&self) -> Result<(), StoreError> {
        let (n, h) = self.summary()?;
        let path = self.manifest_path();
        let tmp = path.with_extension("tmp");
        let io = |e: std::io::Error| StoreError::Io { dir: self.dir.clone(), detail: format!("cannot write the manifest: {e}") };
        std::fs::write(&tmp, format!("robbie-store 1\nrecords {n}\ndigest {h:016x}\n")).map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(io)
    }

    fn err(&self, e: sled::Error) -> StoreError {
        classify(e, &self.dir)
    }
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
        Ok(self.db.get(key).map_err(|e| self.err(e))?.map(|v| v.to_vec()))
    }
    fn scan_prefix(&self, prefix: &[u8]) -> Result<Vec<(Vec<u8>, Vec<u8>)>, StoreError> {
        self.db
            .scan_prefix(prefix)
            .map(|r| r.map(|(k, v)| (k.to_vec(), v.to_vec())).map_err(|e| self.err(e)))
            .collect()
    }
    fn apply(&self, batch: Batch) -> Result<(), StoreError> {
        let mut b = sled::Batch::default();
        for (k, v) in batch.ops {
            match v {
                Some(v) => b.insert(k, v),
                None => b.remove(k),
            }
        }
        self.db.apply_batch(b).map_err(|e| self.err(e))
    }
    fn flush(&self) -> Result<(), StoreError> {
        self.db.flush().map_err(|e| self.err(e))?;
        self.write_manifest()
    }
}
