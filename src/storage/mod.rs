//! The storage trait (ordered byte keys, atomic batches) and its two backends: sled on disk, a map in memory.
//!
//! Only this module and the CLI do IO. Everything above sees [`Storage`]: `get`, `scan_prefix`,
//! an all-or-nothing [`Batch`], and `flush`.

mod memory;
mod sled_backend;

pub use memory::MemStorage;
pub use sled_backend::{Manifest, SledStorage};
pub(crate) use sled_backend::{lock_db_file, move_aside, no_store_is_an_error};

/// A failure of the store itself (not of the facts in it).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum StoreError {
    #[error("store in use: {dir} is open in another robbie process; wait for it to finish or use --store DIR")]
    #[diagnostic(code(robbie::store_in_use))]
    InUse { dir: String },
    #[error("corrupt store at {dir}: {detail}; `robbie store repair` keeps every record that reads back")]
    #[diagnostic(code(robbie::store_corrupt))]
    Corrupt { dir: String, detail: String },
    #[error("{dir} is not a robbie store, or one whose manifest is lost: robbie store repair")]
    #[diagnostic(code(robbie::store_manifest_lost))]
    ManifestLost { dir: String },
    #[error("cannot open the store at {dir}: {detail}")]
    #[diagnostic(code(robbie::store_io))]
    Io { dir: String, detail: String },
}

/// Writes applied together or not at all: `Some(v)` inserts, `None` removes.
#[derive(Default, Debug, Clone)]
pub struct Batch {
    pub ops: Vec<(Vec<u8>, Option<Vec<u8>>)>,
}

impl Batch {
    pub fn put(&mut self, key: impl Into<Vec<u8>>, value: impl Into<Vec<u8>>) {
        self.ops.push((key.into(), Some(value.into())));
    }
    pub fn remove(&mut self, key: impl Into<Vec<u8>>) {
        self.ops.push((key.into(), None));
    }
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }
}

/// An ordered key-value store with atomic batches.
pub trait Storage {
    fn get(&self, key: &[u8]) -> Result<Option<Vec<u8>>, StoreError>;
    /// All pairs whose key starts with `prefix`, in key order.
    fn scan_prefix(&self, prefix: &[u8]) -> Result<Vec<(Vec<u8>, Vec<u8>)>, StoreError>;
    /// Apply every write of `batch`, atomically.
    fn apply(&self, batch: Batch) -> Result<(), StoreError>;
    /// Make every applied batch durable.
    fn flush(&self) -> Result<(), StoreError>;
}
