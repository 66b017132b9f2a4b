//! Tuple storage of one relation: append-only rows, a dedup set, hash-chain indexes on column sets, and each row's origin.
//!
//! Rows are numbered in insertion order, so "the rows before mark m" and "the rows added since
//! m" are row ranges: semi-naive evaluation reads old, delta and full relations as ranges.
//! An index maps the hash of the values at its columns to the newest row with that hash;
//! `next` chains each row to the previous one, so a probe walks rows newest first.

use std::collections::HashMap;

use super::value::{hash_ids, IdBuild, ValueId};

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

#[derive(Clone, Debug)]
pub(crate) struct Index {
    pub(crate) cols: Box<[usize]>,
    /// Maintained on insert; an index is built on its first probe (`activate`).
    active: bool,
    heads: HashMap<u64, u32, IdBuild>,
    next: Vec<u32>,
}

#[derive(Clone, Debug)]
pub(crate) struct Relation {
    pub(crate) name: String,
    pub(crate) arity: usize,
    rows: usize,
    data: Vec<ValueId>,
    set: HashMap<u64, u32, IdBuild>,
    overflow: HashMap<u64, Vec<u32>, IdBuild>,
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

impl Relation {
    pub(crate) fn new(name: &str, arity: usize) -> Relation {
        Relation {
            name: name.to_string(),
            arity,
            rows: 0,
            data: Vec::new(),
            set: HashMap::default(),
            overflow: HashMap::default(),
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
        let start = row as usize * self.arity;
        self.data.get(start..start + self.arity).unwrap_or(&[])
    }

    pub(crate) fn find(&self, tuple: &[ValueId]) -> Option<u32> {
        self.find_hashed(hash_ids(tuple.iter().copied()), tuple)
    }

    fn find_hashed(&self, h: u64, tuple: &[ValueId]) -> Option<u32> {
        let &row = self.set.get(&h)?;
        if self.row(row) == tuple {
            return Some(row);
        }
        self.overflow.get(&h)?.iter().copied().find(|&r| self.row(r) == tuple)
    }

    /// Appends `tuple` unless present. `premises` are copied when the row is new.
    pub(crate) fn insert(&mut self, tuple: &[ValueId], origin: Origin, premises: &[u32]) -> Inserted {
        use std::collections::hash_map::Entry;
        let h = hash_ids(tuple.iter().copied());
        let row = self.rows as u32;
        let (data, arity) = (&self.data, self.arity);
        let row_of = |r: u32| data.get(r as usize * arity..(r as usize + 1) * arity).unwrap_or(&[]);
        match self.set.entry(h) {
            Entry::Vacant(v) => {
                v.insert(row);
            }
            Entry::Occupied(o) => {
                if row_of(*o.get()) == tuple {
                    return Inserted::Present(*o.get());
                }
                let more = self.overflow.entry(h).or_default();
                if let Some(&r) = more.iter().find(|&&r| row_of(r) == tuple) {
                    return Inserted::Present(r);
                }
                more.push(row);
            }
        }
        self.data.extend_from_slice(tuple);
        self.rows += 1;
        let premises_at = self.premises.len() as u32;
        self.premises.extend_from_slice(premises);
        self.origins.push(Origin { premises: premises_at, ..origin });
        for index in self.indexes.iter_mut().filter(|ix| ix.active) {
            let key = hash_ids(index.cols.iter().map(|&c| tuple.get(c).copied().unwrap_or(ValueId::NONE)));
            let prev = index.heads.insert(key, row).unwrap_or(NO_ROW);
            index.next.push(prev);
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
        self.indexes.push(Index { cols: cols.into(), active: false, heads: HashMap::default(), next: Vec::new() });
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
            let t = data.get(row as usize * arity..(row as usize + 1) * arity).unwrap_or(&[]);
            let key = hash_ids(index.cols.iter().map(|&c| t.get(c).copied().unwrap_or(ValueId::NONE)));
            let prev = index.heads.insert(key, row).unwrap_or(NO_ROW);
            index.next.push(prev);
        }
    }

    /// The newest row whose indexed columns hash to `key` (walk on with `next_in`).
    #[inline]
    pub(crate) fn first_in(&self, index: usize, key: u64) -> u32 {
        self.indexes.get(index).and_then(|ix| ix.heads.get(&key).copied()).unwrap_or(NO_ROW)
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
    pub(crate) by_name: HashMap<String, super::RelId>,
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
