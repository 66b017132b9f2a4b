//! robbie: watch one demonstration of a manipulator, explain it, learn a schema, plan from any start.
//!
//! Data flows one way: facts text ([`lang`]) -> typed knowledge ([`Doc`], [`Episode`]) ->
//! store ([`Kb`]) -> emulator -> rules -> explanation -> generalizer -> library -> planner.
//! `ARCHITECTURE.md` has the map.

pub mod lang;

mod embedded_files;
mod kb;
mod knowledge;
mod storage;
mod world;

pub mod embedded {
    //! The facts files built into the binary.
    pub use crate::embedded_files::{DOMAIN, PAPER};
}

pub use kb::{block_srcs, episode_of, knowledge_srcs, EpisodeRecord, Kb, LoadError, LoadReport, PreparedLoad};
pub use knowledge::{check_doc, read_episode, read_pose, Doc, Episode, Src, MAX_LENGTH};
pub use lang::{LangError, LangErrorKind};
pub use storage::{Batch, MemStorage, SledStorage, Storage, StoreError};
pub use world::{
    Command, CommandIndex, GripperSpec, GripperStart, PieceDef, PieceId, Pose, Primitive, Solid, Table, Tolerances, World,
};

/// TEMPORARY until the solid model lands.
pub fn check_solids(_ep: &Episode, _doc: &Doc) -> Result<(), LangError> {
    Ok(())
}
