//! Tuple storage of one relation: append-only rows, a dedup set, hash-chain indexes on column sets, and each row's origin.
//!
//! Rows are numbered in insertion order, so "the rows before mark m" and "the rows added since
//! m" are row ranges: semi-naive evaluation reads old, delta and full relations as ranges.
//! An index maps each key (the values at its columns) to the newest row with that key; `next`
//! chains each row to the previous one with the same key, so a probe walks rows newest first.
//!
//! The set and the index heads hold row numbers only (4 bytes a slot, hashed and compared
//! through the rows themselves), not a copy of each key or its hash: a long episode's
//! relations grow by the same rows every command, and tables three times smaller keep the
//! random probes of each insertion in cache for longer.
//!
//! Each of these tables is split by the first value of its key (a `Parts` table): values
//! are numbered in order of first appearance, so in a time-indexed program a step's new rows
//! (whose first value is the time step just reached) and the lookups of the step before go
//! to small recent tables, and the cost of a step does not grow with the rows of earlier
//! steps for want of cache.

use hashbrown::hash_table::{Entry, HashTable};

use super::value::{hash_ids, ValueId};

/// No row.
pub(crate) const NO_ROW: u32 = u32::MAX;
/// `Origin::rule` of a base fact.
pub(crate) const BASE: u32 = u32::MAX;

/// How a row got into its relation: the rule of its best recorded derivation, its proof height
/// and where its premises start in `Relation::premises`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Origin {
    pub(crate) rule: u32,
    pub(crate) height: u32,
    pub(crate) premises: u32,
}

impl Origin {
    pub(crate) const FACT: Origin = Origin { rule: BASE, height: 0, premises: 0 };
}

/// A partition of a [`Parts`] table holds the keys whose first value's id agrees above its
/// low `PART_SHIFT` bits (64 consecutive ids).
const PART_SHIFT: u32 = 6;

/// A table of row numbers split by the id of each key's first value: `ValueId`s are numbered
/// in order of first appearance, so the rows whose first value is recent (a time step just
/// reached, in a time-indexed program) live in small recent tables, and the random probes of
/// a step's insertions and lookups stay in cache however many rows the older tables hold.
/// Keys whose first values are few (a constant) share one table, as an unsplit table would.
#[derive(Clone, Debug, Default)]
struct Parts {
    tables: Vec<HashTable<u32>>,
}

impl Parts {
    #[inline]
    fn part(lead: ValueId) -> usize {
        if lead == ValueId::NONE { 0 } else { (lead.0 >> PART_SHIFT) as usize }
    }

    #[inline]
    fn get(&self, lead: ValueId) -> Option<&HashTable<u32>> {
        self.tables.get(Parts::part(lead))
    }

    #[inline]
    fn get_mut(&mut self, lead: ValueId) -> &mut HashTable<u32> {
        let p = Parts::part(lead);
        if p >= self.tables.len() {
            self.tables.resize_with(p + 1, HashTable::new);
        }
        &mut self.tables[p]
    }
}

#[derive(Clone, Debug)]
pub(crate) struct Index {
    pub(crate) cols: Box<[usize]>,
    /// Maintained on insert; an index is built on its first probe (`activate`).
    active: bool,
    /// The newest row of each key.
    heads: Parts,
    next: Vec<u32>,
}

#[derive(Clone, Debug)]
pub(crate) struct Relation {
    pub(crate) name: String,
    pub(crate) arity: usize,
    rows: usize,
    data: Vec<ValueId>,
    /// Every row, by the hash of its values.
    set: Parts,
    pub(crate) origins: Vec<Origin>,
    /// Premise rows of derived rows, `rule.slots` of them from `Origin::premises`.
    pub(crate) premises: Vec<u32>,
    pub(crate) indexes: Vec<Index>,
}

/// The outcome of an insertion.
pub(crate) enum Inserted {
    New,
    Present(u32),
}

/// Row `r` of `data` with `arity` values a row.
#[inline]
fn row_of(data: &[ValueId], arity: usize, r: u32) -> &[ValueId] {
    let start = r as usize * arity;
    data.get(start..start + arity).unwrap_or(&[])
}

/// The hash of the values of `t` at `cols`.
#[inline]
fn key_hash(cols: &[usize], t: &[ValueId]) -> u64 {
    hash_ids(cols.iter().map(|&c| t.get(c).copied().unwrap_or(ValueId::NONE)))
}

/// Whether `t` has the values `key` at `cols`.
#[inline]
fn has_key(cols: &[usize], t: &[ValueId], key: impl Iterator<Item = ValueId>) -> bool {
    cols.iter().zip(key).all(|(&c, k)| t.get(c).copied().unwrap_or(ValueId::NONE) == k)
}

impl Index {
    /// Makes `row` (with values `t`) the newest of its key; the previous newest, or `NO_ROW`.
    fn push(&mut self, data: &[ValueId], arity: usize, row: u32, t: &[ValueId]) {
        let cols = &self.cols;
        let h = key_hash(cols, t);
        let key = || cols.iter().map(|&c| t.get(c).copied().unwrap_or(ValueId::NONE));
        let same = |&r: &u32| has_key(cols, row_of(data, arity, r), key());
        let rehash = |&r: &u32| key_hash(cols, row_of(data, arity, r));
        let lead = cols.first().and_then(|&c| t.get(c)).copied().unwrap_or(ValueId::NONE);
        let prev = match self.heads.get_mut(lead).entry(h, same, rehash) {
            Entry::Occupied(mut e) => std::mem::replace(e.get_mut(), row),
            Entry::Vacant(v) => {
                v.insert(row);
                NO_ROW
            }
        };
        self.next.push(prev);
    }
}

impl Relation {
    pub(crate) fn new(name: &str, arity: usize) -> Relation {
        Relation {
            name: name.to_string(),
            arity,
            rows: 0,
            data: Vec::new(),
            set: Parts::default(),
            origins: Vec::new(),
            premises: Vec::new(),
            indexes: Vec::new(),
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.rows
    }

    #[inline]
    pub(crate) fn row(&self, row: u32) -> &[ValueId] {
        row_of(&self.data, self.arity, row)
    }

    pub(crate) fn find(&self, tuple: &[ValueId]) -> Option<u32> {
        let (data, arity) = (&self.data, self.arity);
        let lead = tuple.first().copied().unwrap_or(ValueId::NONE);
        self.set.get(lead)?.find(hash_ids(tuple.iter().copied()), |&r| row_of(data, arity, r) == tuple).copied()
    }

    /// Appends `tuple` unless present. `premises` are copied when the row is new.
    pub(crate) fn insert(&mut self, tuple: &[ValueId], origin: Origin, premises: &[u32]) -> Inserted {
        let h = hash_ids(tuple.iter().copied());
        let row = self.rows as u32;
        let (data, arity) = (&self.data, self.arity);
        let same = |&r: &u32| row_of(data, arity, r) == tuple;
        let rehash = |&r: &u32| hash_ids(row_of(data, arity, r).iter().copied());
        let lead = tuple.first().copied().unwrap_or(ValueId::NONE);
        match self.set.get_mut(lead).entry(h, same, rehash) {
            Entry::Occupied(e) => return Inserted::Present(*e.get()),
            Entry::Vacant(v) => {
                v.insert(row);
            }
        }
        self.data.extend_from_slice(tuple);
        self.rows += 1;
        let premises_at = self.premises.len() as u32;
        self.premises.extend_from_slice(premises);
        self.origins.push(Origin { premises: premises_at, ..origin });
        let (data, arity) = (&self.data, self.arity);
        for index in self.indexes.iter_mut().filter(|ix| ix.active) {
            index.push(data, arity, row, tuple);
        }
        Inserted::New
    }

    /// Replaces the origin of `row` (a lower-height derivation was found).
    pub(crate) fn set_origin(&mut self, row: u32, origin: Origin, premises: &[u32]) {
        let premises_at = self.premises.len() as u32;
        self.premises.extend_from_slice(premises);
        if let Some(o) = self.origins.get_mut(row as usize) {
            *o = Origin { premises: premises_at, ..origin };
        }
    }

    /// The slot of the index on `cols` (registered inactive: built on first use).
    pub(crate) fn ensure_index(&mut self, cols: &[usize]) -> usize {
        if let Some(i) = self.indexes.iter().position(|ix| &*ix.cols == cols) {
            return i;
        }
        self.indexes.push(Index { cols: cols.into(), active: false, heads: Parts::default(), next: Vec::new() });
        self.indexes.len() - 1
    }

    /// Builds index `slot` over the existing rows if it is not maintained yet.
    pub(crate) fn activate(&mut self, slot: usize) {
        let (data, arity, rows) = (&self.data, self.arity, self.rows);
        let Some(index) = self.indexes.get_mut(slot) else { return };
        if index.active {
            return;
        }
        index.active = true;
        index.next = Vec::with_capacity(rows);
        for row in 0..rows as u32 {
            index.push(data, arity, row, row_of(data, arity, row));
        }
    }

    /// The newest row whose columns of index `index` hold `key` (walk on with `next_in`).
    #[inline]
    pub(crate) fn first_in(&self, index: usize, key: &[ValueId]) -> u32 {
        let Some(ix) = self.indexes.get(index) else { return NO_ROW };
        let (data, arity, cols) = (&self.data, self.arity, &ix.cols);
        let same = |&r: &u32| has_key(cols, row_of(data, arity, r), key.iter().copied());
        let lead = key.first().copied().unwrap_or(ValueId::NONE);
        let Some(heads) = ix.heads.get(lead) else { return NO_ROW };
        heads.find(hash_ids(key.iter().copied()), same).copied().unwrap_or(NO_ROW)
    }

    #[inline]
    pub(crate) fn next_in(&self, index: usize, row: u32) -> u32 {
        self.indexes.get(index).and_then(|ix| ix.next.get(row as usize).copied()).unwrap_or(NO_ROW)
    }

    /// Drops every derived row, keeping base facts (in their order) and the index column sets.
    pub(crate) fn keep_base_only(&mut self) {
        let cols: Vec<Box<[usize]>> = self.indexes.iter().map(|ix| ix.cols.clone()).collect();
        let mut fresh = Relation::new(&self.name, self.arity);
        for row in 0..self.rows as u32 {
            if self.origins.get(row as usize).is_some_and(|o| o.rule == BASE) {
                fresh.insert(self.row(row), Origin::FACT, &[]);
            }
        }
        for c in &cols {
            fresh.ensure_index(c);
        }
        *self = fresh;
    }

    /// Base rows, in order.
    pub(crate) fn base_rows(&self) -> impl Iterator<Item = &[ValueId]> + '_ {
        (0..self.rows as u32).filter(|&r| self.origins[r as usize].rule == BASE).map(|r| self.row(r))
    }
}

/// The database: interned values and every relation, by handle and by name.
#[derive(Clone, Debug, Default)]
pub(crate) struct Db {
    pub(crate) interner: super::value::Interner,
    pub(crate) rels: Vec<Relation>,
    pub(crate) by_name: std::collections::HashMap<String, super::RelId>,
    /// Where each relation was first used (for arity-clash reports).
    pub(crate) first_use: Vec<crate::lang::ast::Span>,
}

impl Db {
    pub(crate) fn rel(&self, id: super::RelId) -> &Relation {
        &self.rels[id.index()]
    }
    pub(crate) fn rel_mut(&mut self, id: super::RelId) -> &mut Relation {
        &mut self.rels[id.index()]
    }

    /// The relation `pred/arity`, created on first use; an arity clash is an error.
    pub(crate) fn resolve(
        &mut self,
        pred: &str,
        arity: usize,
        span: crate::lang::ast::Span,
    ) -> Result<super::RelId, super::RulesError> {
        if let Some(&id) = self.by_name.get(pred) {
            let expected = self.rel(id).arity;
            if expected != arity {
                return Err(super::RulesError::ArityClash {
                    pred: pred.to_string(),
                    expected,
                    found: arity,
                    span: span.into(),
                    first: self.first_use.get(id.index()).map(|s| (*s).into()),
                });
            }
            return Ok(id);
        }
        let id = super::RelId(self.rels.len() as u32);
        self.rels.push(Relation::new(pred, arity));
        self.first_use.push(span);
        self.by_name.insert(pred.to_string(), id);
        Ok(id)
    }

    /// Forgets relations created after `count` (rollback of a rejected clause).
    pub(crate) fn truncate_rels(&mut self, count: usize) {
        while self.rels.len() > count {
            if let Some(r) = self.rels.pop() {
                self.by_name.remove(&r.name);
            }
            self.first_use.pop();
        }
    }
}
