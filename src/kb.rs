//! The knowledge base over a [`Storage`]: loads facts files all-or-nothing, lists knowledge and episodes.
//!
//! Layout (keys are UTF-8): `format` holds the format marker; `c/<16 hex digits>` a chunk of
//! top-level knowledge (a [`ChunkRecord`]: clause texts, one a line, none stored before; a load
//! writes as few chunks as it can, numbered after the last one); `k/<clause text>` one clause of
//! top-level knowledge (stores written before chunks; still read); `e/<episode name>` an episode's block text and its
//! source file; `s/<schema name>` likewise for a schema; `g/<concept>/<schema name>` the goal
//! index; `x/<episode>` an episode's explanation record. The store knows these records and
//! their keys, not the stages that compute them (explanations and learned schemata are
//! computed above it and handed in as records). A load validates everything it would store, together with what is stored,
//! and writes one atomic batch; a failed load writes nothing.

use crate::knowledge::{check_doc, check_shapes, read_episode, Doc, Episode, Src, FROM_MARK};
use crate::load_doc::{Forms, LoadDoc};
use crate::lang::ast::{Item, Module};
use crate::lang::LangError;
use crate::schema::{read_schemata, Schema};
use crate::storage::{Batch, MemStorage, SledStorage, Storage, StoreError};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

const FORMAT_KEY: &[u8] = b"format";
const FORMAT: &[u8] = b"robbie-store 1";
/// A load's new clauses go into chunks of about this many bytes of text.
const CHUNK_BYTES: usize = 1 << 20;

/// A chunk of top-level knowledge as stored under `c/<seq>`: clause texts, each on its line.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct ChunkRecord {
    pub file: String,
    pub text: String,
}

/// Why a load was refused. Nothing was written.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum LoadError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Facts(#[from] LangError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Store(#[from] StoreError),
}

/// An episode as stored: its block text and where it came from.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct EpisodeRecord {
    pub name: String,
    pub file: String,
    pub text: String,
}

/// A node of the stored explanation graph.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum GraphNode {
    Goal(String),
    Instance { schema: String, text: String, commands: Vec<u32> },
    Command { index: u32, text: String, needed: bool },
    Given(String),
}

/// An edge of the stored explanation graph.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum GraphEdge {
    /// The source instance is a part of the target.
    PartOf,
    /// The source made this fluent true for the target.
    Achieves(String),
    /// The command is covered by the instance.
    Covers,
    /// The instance is what the goal's definition rests on.
    Defines,
    /// A given fact used by the target.
    Uses,
}

/// An explanation as the store keeps it: a graph (`petgraph::StableGraph`, serde) that
/// `explain::graph` builds.
pub type ExplanationGraph = petgraph::stable_graph::StableGraph<GraphNode, GraphEdge>;

/// An explanation record as stored under `x/<episode>`: its graph, the digest of the episode
/// and library it was computed from, and the answers `why` reads (needed commands,
/// redundancy, crucial motions, timeline, failure, network), as the analyzer wrote them; the
/// store keeps them without reading them.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ExplanationRecord {
    pub digest: String,
    pub graph: ExplanationGraph,
    pub answers: serde_json::Value,
}

impl ExplanationRecord {
    /// A record as stored: this form, or the bare graph earlier stores wrote (no digest, no
    /// answers: `why` recomputes).
    pub fn from_bytes(v: &[u8]) -> Result<ExplanationRecord, serde_json::Error> {
        serde_json::from_slice::<ExplanationRecord>(v).or_else(|e| {
            serde_json::from_slice::<ExplanationGraph>(v)
                .map(|graph| ExplanationRecord { digest: String::new(), graph, answers: serde_json::Value::Null })
                .map_err(|_| e)
        })
    }
}

/// Where a learned schema went.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredSchema {
    pub name: String,
    /// `false`: the same schema was already stored under `name`.
    pub new: bool,
}

/// What a load did (or would do).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadReport {
    pub knowledge_added: usize,
    pub knowledge_unchanged: usize,
    pub episodes_added: Vec<String>,
    pub episodes_replaced: Vec<String>,
    pub episodes_unchanged: Vec<String>,
    pub schemata_added: Vec<String>,
    pub schemata_replaced: Vec<String>,
    pub schemata_unchanged: Vec<String>,
}

/// A validated load, not yet written. `episodes` are the episodes it adds or replaces, read
/// against the combined knowledge, so the caller can check them further (the solid model)
/// before [`Kb::commit`].
pub struct PreparedLoad {
    batch: Batch,
    pub report: LoadReport,
    pub episodes: Vec<(Episode, Doc)>,
    /// The stored knowledge as it will read back after the commit (read back whole, then kept
    /// without its facts but one of each predicate and arity: its rules and blocks, all a
    /// check of the program needs).
    pub knowledge: Doc,
}

/// The knowledge base of one store.
pub struct Kb {
    pub(crate) storage: Box<dyn Storage>,
}

impl Kb {
    /// Open the on-disk store in `dir` (created when absent), failing at once when another
    /// process holds it.
    pub fn open(dir: &Path) -> Result<Kb, StoreError> {
        Kb::open_wait(dir, std::time::Duration::ZERO)
    }

    /// Open the on-disk store in `dir`, waiting up to `wait` for another process to let go.
    pub fn open_wait(dir: &Path, wait: std::time::Duration) -> Result<Kb, StoreError> {
        let kb = Kb { storage: Box::new(SledStorage::open_wait(dir, wait)?) };
        kb.check_format(&dir.display().to_string())?;
        Ok(kb)
    }

    /// A copy of everything stored, in memory: readers take one and let go of the store at
    /// once, so other processes can use it while they work.
    pub fn snapshot(&self) -> Result<Kb, StoreError> {
        let mem = MemStorage::new();
        let mut b = Batch::default();
        for (k, v) in self.storage.scan_prefix(b"")? {
            b.put(k, v);
        }
        mem.apply(b)?;
        Ok(Kb { storage: Box::new(mem) })
    }

    /// A fresh store in memory.
    pub fn in_memory() -> Kb {
        Kb { storage: Box::new(MemStorage::new()) }
    }

    fn check_format(&self, dir: &str) -> Result<(), StoreError> {
        match self.storage.get(FORMAT_KEY)? {
            Some(v) if v == FORMAT => Ok(()),
            Some(v) => Err(StoreError::Corrupt {
                dir: dir.to_string(),
                detail: format!("unknown format marker {:?}", String::from_utf8_lossy(&v)),
            }),
            None => {
                if self.storage.scan_prefix(b"")?.is_empty() {
                    Ok(())
                } else {
                    Err(StoreError::Corrupt { dir: dir.to_string(), detail: "it holds data but no robbie format marker".into() })
                }
            }
        }
    }

    pub fn flush(&self) -> Result<(), StoreError> {
        self.storage.flush()
    }

    /// The stored top-level knowledge and schemata, as one document named `store:knowledge`.
    pub fn knowledge(&self) -> Result<Doc, LoadError> {
        let text = knowledge_text(&self.storage.scan_prefix(b"k/")?, &self.storage.scan_prefix(b"c/")?, &self.storage.scan_prefix(b"s/")?)?;
        Ok(Doc::parse("store:knowledge", &text)?)
    }

    /// Whether the store holds no knowledge, schema or episode (a new store, to be seeded);
    /// asked without reading the knowledge.
    pub fn holds_nothing(&self) -> Result<bool, StoreError> {
        for prefix in [b"k/", b"c/", b"s/", b"e/"] {
            if !self.storage.scan_prefix(prefix)?.is_empty() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Names of the stored schemata, sorted, with the file each came from.
    pub fn schema_records(&self) -> Result<Vec<EpisodeRecord>, StoreError> {
        self.storage
            .scan_prefix(b"s/")?
            .into_iter()
            .map(|(_, v)| {
                serde_json::from_slice(&v)
                    .map_err(|e| StoreError::Corrupt { dir: "the store".into(), detail: format!("a schema record is unreadable: {e}") })
            })
            .collect()
    }

    /// Names of the stored episodes, sorted.
    pub fn episode_names(&self) -> Result<Vec<String>, StoreError> {
        Ok(self.storage.scan_prefix(b"e/")?.into_iter().map(|(k, _)| String::from_utf8_lossy(&k[2..]).into_owned()).collect())
    }

    pub fn episode_record(&self, name: &str) -> Result<Option<EpisodeRecord>, StoreError> {
        match self.storage.get(format!("e/{name}").as_bytes())? {
            None => Ok(None),
            Some(v) => serde_json::from_slice(&v).map(Some).map_err(|e| StoreError::Corrupt {
                dir: "the store".into(),
                detail: format!("episode record `{name}` is unreadable: {e}"),
            }),
        }
    }

    /// The stored episode `name`, read against the stored knowledge.
    pub fn episode(&self, name: &str) -> Result<Option<Episode>, LoadError> {
        let Some(rec) = self.episode_record(name)? else { return Ok(None) };
        let knowledge = self.knowledge()?;
        let doc = Doc::parse(&format!("store:episode {name} (from {})", rec.file), &rec.text)?;
        Ok(Some(episode_of(&doc, &knowledge_srcs(&[&knowledge]), name)?))
    }

    /// Validate `docs` together with what is stored; nothing is written yet.
    pub fn prepare_load(&self, docs: &[Doc], replace: bool) -> Result<PreparedLoad, LoadError> {
        self.prepare_files(&docs.iter().map(LoadDoc::from_doc).collect::<Vec<_>>(), replace)
    }

    /// [`Kb::prepare_load`] of files read for a load: what is stored is read lean too, so a
    /// large file of facts, or a store holding one, is never held as a whole tree.
    pub fn prepare_files(&self, files: &[LoadDoc], replace: bool) -> Result<PreparedLoad, LoadError> {
        let docs: Vec<&Doc> = files.iter().map(|f| &f.doc).collect();
        for d in &docs {
            check_doc(d)?;
        }
        let stored = self.knowledge_lean()?;
        let mut all_docs: Vec<&Doc> = vec![&stored.doc];
        all_docs.extend(docs.iter().copied());
        let globals = knowledge_srcs(&all_docs);
        for d in &docs {
            check_shapes(&globals, d)?;
        }
        for f in files {
            f.check_forms()?;
        }

        let mut report = LoadReport::default();
        let mut batch = Batch::default();
        // the clauses' stored forms, borrowed: stored ones, then each new one once
        let mut seen: std::collections::HashSet<&str> = stored.forms().collect();
        let mut next_chunk = self.storage.scan_prefix(b"c/")?.last().map_or(0, |(k, _)| chunk_seq(k).map_or(0, |n| n + 1));
        for f in files {
            let mut chunk = String::new();
            for form in f.forms() {
                if !seen.insert(form) {
                    report.knowledge_unchanged += 1;
                    continue;
                }
                report.knowledge_added += 1;
                chunk.push_str(form);
                if chunk.len() >= CHUNK_BYTES {
                    batch.put(chunk_key(next_chunk), record_bytes(&ChunkRecord { file: f.doc.file.clone(), text: std::mem::take(&mut chunk) })?);
                    next_chunk += 1;
                }
            }
            if !chunk.is_empty() {
                batch.put(chunk_key(next_chunk), record_bytes(&ChunkRecord { file: f.doc.file.clone(), text: chunk })?);
                next_chunk += 1;
            }
        }
        drop(seen);

        // Schemata: read (validated) against each other and the stored ones.
        let stored_schemata = read_schemata(&[&stored.doc])?;
        read_schemata(&docs)?;
        for d in &docs {
            for b in d.schema_blocks() {
                let text = crate::lang::print(&Module { items: vec![Item::Block(b.clone())] });
                match stored_schemata.iter().find(|s| s.id.0 == b.name) {
                    Some(old) if old.block == *b => {
                        report.schemata_unchanged.push(b.name.clone());
                        continue;
                    }
                    Some(_) if !replace => {
                        return Err(d
                            .error(b.span, format!("schema {} is already stored with another definition; load with --replace to replace it", b.name))
                            .into())
                    }
                    Some(_) => report.schemata_replaced.push(b.name.clone()),
                    None => {
                        if report.schemata_added.contains(&b.name) {
                            continue;
                        }
                        report.schemata_added.push(b.name.clone())
                    }
                }
                reread_block(d, b, &text)?;
                let rec = EpisodeRecord { name: b.name.clone(), file: d.file.clone(), text };
                batch.put(format!("s/{}", b.name), record_bytes(&rec)?);
                if let Some(concept) = Schema::read(d, b)?.goal_concept() {
                    batch.put(format!("g/{concept}/{}", b.name), b.name.clone());
                }
            }
        }

        // Episodes: new ones by name, then every stored one that is not replaced.
        let mut incoming: BTreeMap<String, (&Doc, &crate::lang::ast::Block)> = BTreeMap::new();
        for d in docs.iter().copied() {
            for b in d.episodes() {
                if let Some((first, fb)) = incoming.get(&b.name) {
                    if *fb == b {
                        continue; // the same episode again (the same file given twice)
                    }
                    let (l, c) = crate::lang::line_col(&first.text, fb.span.start);
                    return Err(d
                        .error(b.span, format!("episode `{}` is defined twice in this load (first in {} at line {l}, column {c})", b.name, first.file))
                        .into());
                }
                incoming.insert(b.name.clone(), (d, b));
            }
        }
        let mut episodes = Vec::new();
        for (name, (d, b)) in &incoming {
            let block_text = crate::lang::print(&Module { items: vec![Item::Block((*b).clone())] });
            let text = crate::lang::print(&episode_module(d, b));
            let old = self.episode_record(name)?;
            let own: Vec<Src<'_>> = block_srcs(d, b);
            let ep = read_episode(name, &globals, &own)?;
            match old {
                Some(rec) if rec.text == text => {
                    report.episodes_unchanged.push(name.clone());
                    continue;
                }
                // the same episode, stored by an earlier robbie without its shapes: kept
                // unchanged, rewritten with them
                Some(rec) if rec.text == block_text => {
                    report.episodes_unchanged.push(name.clone());
                    reread_episode(d, b, &text)?;
                    batch.put(format!("e/{name}"), record_bytes(&EpisodeRecord { name: name.clone(), file: d.file.clone(), text })?);
                    continue;
                }
                Some(rec) if !replace => {
                    return Err(d
                        .error(
                            b.span,
                            format!("episode `{name}` is already stored with other facts (from {}); load with --replace to replace it", rec.file),
                        )
                        .into())
                }
                Some(_) => report.episodes_replaced.push(name.clone()),
                None => report.episodes_added.push(name.clone()),
            }
            reread_episode(d, b, &text)?;
            let rec = EpisodeRecord { name: name.clone(), file: d.file.clone(), text };
            batch.put(format!("e/{name}"), record_bytes(&rec)?);
            // the episode's own document: its block only (the file's text is shared, not copied)
            let own_doc = Doc { file: d.file.clone(), text: d.text.clone(), module: Module { items: vec![Item::Block((*b).clone())] } };
            episodes.push((ep, own_doc));
        }
        // Stored episodes must still read under the new knowledge.
        for name in self.episode_names()? {
            if incoming.contains_key(&name) {
                continue;
            }
            if let Some(rec) = self.episode_record(&name)? {
                let doc = Doc::parse(&format!("store:episode {name} (from {})", rec.file), &rec.text)?;
                episode_of(&doc, &globals, &name)?;
            }
        }
        if !batch.is_empty() {
            batch.put(FORMAT_KEY.to_vec(), FORMAT.to_vec());
        }
        // what the re-read below needs is the batch; the stored knowledge need not stay alive
        drop(globals);
        drop(stored_schemata);
        drop(stored);
        // The knowledge as it will be read back after the commit, read now with the same reader.
        let knowledge = self.knowledge_after(&batch).map_err(|e| match e {
            LoadError::Facts(f) => LoadError::Facts(LangError::meaning(Default::default(), format!("the stored knowledge would not read back: {f}")).in_file(&docs[0].file, &docs[0].text)),
            other => other,
        })?;
        read_schemata(&[&knowledge])?;
        Ok(PreparedLoad { batch, report, episodes, knowledge })
    }

    /// The stored knowledge read lean (see [`LoadDoc`]), with every clause's stored form.
    fn knowledge_lean(&self) -> Result<LoadDoc, LoadError> {
        let text = knowledge_text(&self.storage.scan_prefix(b"k/")?, &self.storage.scan_prefix(b"c/")?, &self.storage.scan_prefix(b"s/")?)?;
        Ok(LoadDoc::read("store:knowledge", Arc::from(text), Forms::Unchecked)?)
    }

    /// The knowledge document [`Kb::knowledge`] would read once `batch` is written, read as it
    /// reads it (the same parse of the same text) but lean: its rules and blocks, and one fact
    /// of each predicate and arity, all a check of the program needs (see [`LoadDoc`]).
    fn knowledge_after(&self, batch: &Batch) -> Result<Doc, LoadError> {
        // stored records and the batch's, borrowed (a large load's chunks are not copied)
        fn after<'a>(prefix: &[u8], stored: &'a [(Vec<u8>, Vec<u8>)], batch: &'a Batch) -> Vec<(&'a [u8], &'a [u8])> {
            let mut m: BTreeMap<&[u8], &[u8]> = stored.iter().map(|(k, v)| (k.as_slice(), v.as_slice())).collect();
            for (key, v) in &batch.ops {
                if key.starts_with(prefix) {
                    match v {
                        Some(v) => m.insert(key.as_slice(), v.as_slice()),
                        None => m.remove(key.as_slice()),
                    };
                }
            }
            m.into_iter().collect()
        }
        let (k, c, s) = (self.storage.scan_prefix(b"k/")?, self.storage.scan_prefix(b"c/")?, self.storage.scan_prefix(b"s/")?);
        let text = knowledge_text(&after(b"k/", &k, batch), &after(b"c/", &c, batch), &after(b"s/", &s, batch))?;
        Ok(LoadDoc::read("store:knowledge", Arc::from(text), Forms::Skipped)?.doc)
    }

    /// Write a prepared load in one atomic batch and flush.
    pub fn commit(&self, p: PreparedLoad) -> Result<LoadReport, StoreError> {
        if !p.batch.is_empty() {
            self.storage.apply(p.batch)?;
        }
        self.storage.flush()?;
        Ok(p.report)
    }

    /// Store an explanation record (its graph, serialized) under `x/<episode>`, replacing an
    /// earlier one; `None` (an explanation that does not reach its goal) removes it.
    pub fn put_explanation_record(&self, episode: &str, record: Option<&ExplanationRecord>) -> Result<(), StoreError> {
        let mut b = Batch::default();
        match record {
            Some(g) => {
                b.put(format!("x/{episode}"), record_bytes(g)?);
                b.put(FORMAT_KEY.to_vec(), FORMAT.to_vec());
            }
            None => b.remove(format!("x/{episode}")),
        }
        self.storage.apply(b)
    }

    /// The stored explanation graph of an episode.
    pub fn explanation_graph(&self, episode: &str) -> Result<Option<ExplanationGraph>, StoreError> {
        Ok(self.explanation_record(episode)?.map(|r| r.graph))
    }

    /// The stored explanation record of an episode.
    pub fn explanation_record(&self, episode: &str) -> Result<Option<ExplanationRecord>, StoreError> {
        match self.storage.get(format!("x/{episode}").as_bytes())? {
            None => Ok(None),
            Some(v) => ExplanationRecord::from_bytes(&v)
                .map(Some)
                .map_err(|e| StoreError::Corrupt { dir: "the store".into(), detail: format!("explanation `{episode}` is unreadable: {e}") }),
        }
    }

    /// Names of the schemata that achieve goal concept `concept`, by the goal index (a prefix
    /// scan of `g/<concept>/`, not a scan of the library).
    pub fn schemata_for_goal(&self, concept: &str) -> Result<Vec<String>, StoreError> {
        Ok(self.storage.scan_prefix(format!("g/{concept}/").as_bytes())?.into_iter().map(|(_, v)| String::from_utf8_lossy(&v).into_owned()).collect())
    }

    /// The schema stored for `schema`'s goal that is `schema` but for its provenance (`doc`,
    /// `learned_from`, `replaced`) and its object concepts (which the user may have renamed),
    /// if any: storing `schema` would store nothing new.
    pub fn stored_alike(&self, schema: &Schema) -> Result<Option<String>, LoadError> {
        let concept = schema.goal_concept().unwrap_or_default();
        let essence = |b: &crate::lang::ast::Block| -> Vec<Item> {
            b.items
                .iter()
                // the object concepts too: the user may have renamed them (`concepts rename`)
                .filter(|i| !matches!(i, Item::Clause(c) if c.head.pred == "doc" || c.head.pred == "learned_from" || c.head.pred == "replaced" || c.head.pred == "concept" || c.kind == crate::lang::ast::ClauseKind::Definition))
                .cloned()
                .collect()
        };
        let mine = essence(&schema.block);
        let stored = self.knowledge()?;
        let existing = read_schemata(&[&stored])?;
        for name in self.schemata_for_goal(&concept)? {
            if let Some(old) = existing.iter().find(|s| s.id.0 == name) {
                if essence(&old.block) == mine {
                    return Ok(Some(name));
                }
            }
        }
        Ok(None)
    }

    /// Store a schema under its goal, from `file` (`learned from ...`). The same schema stored
    /// again (the same block but for its provenance and object concepts, see
    /// [`Kb::stored_alike`]) is not stored twice; a
    /// different one for the same goal gets the next free name (`MakeGoal_2`, ...).
    pub fn store_schema(&self, schema: &Schema, file: String) -> Result<StoredSchema, LoadError> {
        let concept = schema.goal_concept().unwrap_or_default();
        if let Some(name) = self.stored_alike(schema)? {
            return Ok(StoredSchema { name, new: false });
        }
        let stored = self.knowledge()?;
        let existing = read_schemata(&[&stored])?;
        let base = schema.id.0.clone();
        let mut name = base.clone();
        let mut k = 1;
        while existing.iter().any(|s| s.id.0 == name) {
            k += 1;
            name = format!("{base}_{k}");
        }
        let mut block = schema.block.clone();
        block.name = name.clone();
        let text = crate::lang::print(&Module { items: vec![Item::Block(block)] });
        let rec = EpisodeRecord { name: name.clone(), file, text };
        let mut b = Batch::default();
        b.put(format!("s/{name}"), record_bytes(&rec)?);
        b.put(format!("g/{concept}/{name}"), name.clone());
        b.put(FORMAT_KEY.to_vec(), FORMAT.to_vec());
        self.storage.apply(b)?;
        self.storage.flush()?;
        Ok(StoredSchema { name, new: true })
    }

    /// Validate and write (no further checks).
    pub fn load(&self, docs: &[Doc], replace: bool) -> Result<LoadReport, LoadError> {
        let p = self.prepare_load(docs, replace)?;
        Ok(self.commit(p)?)
    }
}

/// The key of knowledge chunk `seq`.
fn chunk_key(seq: u64) -> String {
    format!("c/{seq:016x}")
}

/// The number of a knowledge chunk's key.
pub(crate) fn chunk_seq(key: &[u8]) -> Option<u64> {
    let hex = std::str::from_utf8(key.strip_prefix(b"c/")?).ok()?;
    if hex.len() != 16 {
        return None;
    }
    u64::from_str_radix(hex, 16).ok()
}

/// The knowledge text: each `k/` key's clause on its line, each chunk's clauses (each after
/// its [`FROM_MARK`] line), then each schema record's text.
fn knowledge_text<K: AsRef<[u8]>, V: AsRef<[u8]>>(k: &[(K, V)], c: &[(K, V)], s: &[(K, V)]) -> Result<String, StoreError> {
    let mut text = String::new();
    for (key, _) in k {
        let key = key.as_ref();
        text.push_str(&String::from_utf8_lossy(&key[2..]));
        text.push('\n');
    }
    for (_, v) in c {
        let rec: ChunkRecord = serde_json::from_slice(v.as_ref())
            .map_err(|e| StoreError::Corrupt { dir: "the store".into(), detail: format!("a knowledge chunk is unreadable: {e}") })?;
        text.push_str(FROM_MARK);
        text.push_str(&rec.file.replace(['\n', '\r'], " "));
        text.push('\n');
        text.push_str(&rec.text);
    }
    for (_, v) in s {
        let rec: EpisodeRecord = serde_json::from_slice(v.as_ref())
            .map_err(|e| StoreError::Corrupt { dir: "the store".into(), detail: format!("a schema record is unreadable: {e}") })?;
        text.push_str(&rec.text);
    }
    Ok(text)
}

/// `text`, the stored form of block `b` of `d`, must parse back to `b`.
fn reread_block(d: &Doc, b: &crate::lang::ast::Block, text: &str) -> Result<(), LangError> {
    match crate::lang::parse(text, &d.file) {
        Ok(m) if m.items.len() == 1 && matches!(&m.items[0], Item::Block(back) if back == b) => Ok(()),
        Ok(_) => Err(d.error(b.span, format!("{} {} would be stored in a form that reads back as something else", b.kind, b.name))),
        Err(e) => Err(d.error(b.span, format!("{} {} would be stored in a form that does not read back: {}", b.kind, b.name, e.message))),
    }
}

/// `text`, the stored form of episode `b` of `d` (with its shapes), must parse back to them.
fn reread_episode(d: &Doc, b: &crate::lang::ast::Block, text: &str) -> Result<(), LangError> {
    let m = episode_module(d, b);
    match crate::lang::parse(text, &d.file) {
        Ok(back) if back == m => Ok(()),
        Ok(_) => Err(d.error(b.span, format!("episode {} would be stored in a form that reads back as something else", b.name))),
        Err(e) => Err(d.error(b.span, format!("episode {} would be stored in a form that does not read back: {}", b.name, e.message))),
    }
}

/// Episode `b` of `d` as the store keeps it: the `shape(..)` facts of `d` its pieces use
/// (directly or through other shapes of `d`), in the file's order, then the block. Shapes
/// belong to the file that defines them, so a stored episode keeps its own; a shape it
/// names that `d` does not define comes from the stored knowledge when read.
fn episode_module(d: &Doc, b: &crate::lang::ast::Block) -> Module {
    use crate::lang::ast::Term;
    fn names<'t>(t: &'t Term, out: &mut Vec<&'t str>) {
        match t {
            Term::Sym(n, _) => out.push(n),
            Term::Compound(_, args, _) | Term::List(args, _) => args.iter().for_each(|a| names(a, out)),
            _ => {}
        }
    }
    let shapes: Vec<&crate::lang::ast::Clause> = d.clauses().filter(|c| c.head.pred == "shape" && c.head.args.len() == 2).collect();
    let mut wanted: Vec<&str> = Vec::new();
    for c in block_srcs(d, b).iter().map(|s| s.clause).filter(|c| c.head.pred == "piece" && c.head.args.len() == 2) {
        names(&c.head.args[1], &mut wanted);
    }
    let mut used: std::collections::BTreeSet<&str> = std::collections::BTreeSet::new();
    while let Some(n) = wanted.pop() {
        if used.contains(n) {
            continue;
        }
        for c in shapes.iter().filter(|c| matches!(&c.head.args[0], Term::Sym(s, _) if s == n)) {
            used.insert(n);
            names(&c.head.args[1], &mut wanted);
        }
    }
    let mut items: Vec<Item> = shapes
        .iter()
        .filter(|c| matches!(&c.head.args[0], Term::Sym(s, _) if used.contains(s.as_str())))
        .map(|c| Item::Clause((*c).clone()))
        .collect();
    items.push(Item::Block(b.clone()));
    Module { items }
}

/// A record as stored (JSON).
fn record_bytes<T: serde::Serialize>(rec: &T) -> Result<Vec<u8>, StoreError> {
    serde_json::to_vec(rec).map_err(|e| StoreError::Io { dir: "the store".into(), detail: format!("a record does not serialize: {e}") })
}

/// Top-level clauses of these documents, as sources.
pub fn knowledge_srcs<'a>(docs: &[&'a Doc]) -> Vec<Src<'a>> {
    docs.iter().flat_map(|d| d.clauses().map(move |c| Src { doc: d, clause: c })).collect()
}

/// The clauses of one episode block.
pub fn block_srcs<'a>(d: &'a Doc, b: &'a crate::lang::ast::Block) -> Vec<Src<'a>> {
    b.items
        .iter()
        .filter_map(|i| match i {
            Item::Clause(c) => Some(Src { doc: d, clause: c }),
            _ => None,
        })
        .collect()
}

/// Read the episode `name` of `doc` against `globals` (plus `doc`'s own top-level clauses).
pub fn episode_of(doc: &Doc, globals: &[Src<'_>], name: &str) -> Result<Episode, LangError> {
    let Some(b) = doc.episodes().find(|b| b.name == name) else {
        return Err(LangError::meaning(Default::default(), format!("{} has no episode `{name}`", doc.file)));
    };
    let mut g: Vec<Src<'_>> = globals.to_vec();
    for c in doc.clauses() {
        // the doc's own shapes always (they take precedence over the same names elsewhere)
        if c.head.pred == "shape" || !g.iter().any(|s| s.clause == c) {
            g.push(Src { doc, clause: c });
        }
    }
    read_episode(name, &g, &block_srcs(doc, b))
}
