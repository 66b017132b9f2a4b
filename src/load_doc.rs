//! A file as a load reads it: the syntax tree of only what a load looks into, and the stored form of every top-level clause, so a large file of facts is never held as a whole tree.
//!
//! A load stores each top-level clause as its printed form and reads, of the file's tree,
//! only its blocks, its rules and definitions, the facts that episodes and shapes are read
//! from ([`read_at_top_level`]) and one fact of each predicate and arity (all a check of the
//! rule program needs). A [`LoadDoc`] keeps just those as a [`Doc`]; the other facts are
//! dropped as they are parsed, after their stored form was printed and checked to read back.
//! A `Doc` read this way is *lean*: `Doc::clauses` does not give every clause of the file.

use crate::knowledge::{read_at_top_level, Doc};
use crate::lang::ast::{Clause, ClauseKind, Item, Module};
use crate::lang::LangError;
use std::collections::HashMap;
use std::sync::Arc;

/// A file read for a load (see the module doc).
#[derive(Clone, Debug)]
pub struct LoadDoc {
    /// The file, without the facts no reader looks into.
    pub doc: Doc,
    /// The stored form of every top-level clause, each followed by a newline, in file order.
    forms: String,
    /// Where each form ends in `forms`.
    ends: Vec<usize>,
    /// How many top-level items the file has (blocks, queries and clauses).
    items: usize,
    /// The first clause whose stored form does not read back, told after the file's other checks.
    unreadable: Option<LangError>,
}

/// What a lean read computes besides the kept tree.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Forms {
    /// Each top-level clause's stored form, checked to read back as the clause.
    Checked,
    /// The stored forms, unchecked (text that is stored already).
    Unchecked,
    /// None (a read that only checks the text and keeps its tree).
    Skipped,
}

impl LoadDoc {
    /// Parse `text` as the file `file` for a load; the errors are `Doc::parse`'s.
    pub fn parse(file: &str, text: &str) -> Result<LoadDoc, LangError> {
        LoadDoc::read(file, Arc::from(text), Forms::Checked)
    }

    /// The load form of a document parsed whole (its whole tree is kept).
    pub fn from_doc(d: &Doc) -> LoadDoc {
        let mut l = LoadDoc { doc: d.clone(), forms: String::new(), ends: Vec::new(), items: d.module.items.len(), unreadable: None };
        for c in d.clauses() {
            l.add_form(c, Forms::Checked);
        }
        l
    }

    /// A lean read of `text` (see the module doc).
    pub(crate) fn read(file: &str, text: Arc<str>, forms: Forms) -> Result<LoadDoc, LangError> {
        let mut l = LoadDoc {
            doc: Doc { file: file.to_string(), text: text.clone(), module: Module { items: Vec::new() } },
            forms: String::new(),
            ends: Vec::new(),
            items: 0,
            unreadable: None,
        };
        let mut arities: HashMap<String, Vec<usize>> = HashMap::new();
        let mut kept = Vec::new();
        crate::lang::parse_each(&text, file, |item| {
            l.items += 1;
            if let Item::Clause(c) = &item {
                if forms != Forms::Skipped {
                    l.add_form(c, forms);
                }
                let read = c.kind != ClauseKind::Fact || read_at_top_level(&c.head.pred);
                let n = c.head.args.len();
                let first = match arities.get_mut(c.head.pred.as_str()) {
                    Some(seen) if seen.contains(&n) => false,
                    Some(seen) => {
                        seen.push(n);
                        true
                    }
                    None => {
                        arities.insert(c.head.pred.clone(), vec![n]);
                        true
                    }
                };
                if !read && !first {
                    return;
                }
            }
            kept.push(item);
        })?;
        l.doc.module.items = kept;
        Ok(l)
    }

    fn add_form(&mut self, c: &Clause, forms: Forms) {
        let form = c.to_string();
        if forms == Forms::Checked && self.unreadable.is_none() {
            self.unreadable = reread_clause(&self.doc, c, &form).err();
        }
        self.forms.push_str(&form);
        self.forms.push('\n');
        self.ends.push(self.forms.len());
    }

    /// The stored form of each top-level clause, with its newline, in file order.
    pub fn forms(&self) -> impl Iterator<Item = &str> {
        self.ends.iter().scan(0, |start, &end| {
            let s = &self.forms[*start..end];
            *start = end;
            Some(s)
        })
    }

    /// Whether the file holds no item at all (nothing to load).
    pub fn is_empty(&self) -> bool {
        self.items == 0
    }

    /// Every clause's stored form reads back as the clause (the first that does not, located).
    pub fn check_forms(&self) -> Result<(), LangError> {
        match &self.unreadable {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }
}

/// `text`, the stored form of clause `c` of `d`, must parse back to `c`.
fn reread_clause(d: &Doc, c: &Clause, text: &str) -> Result<(), LangError> {
    match crate::lang::parse(text, &d.file) {
        Ok(m) if m.items.len() == 1 && matches!(&m.items[0], Item::Clause(back) if back == c) => Ok(()),
        Ok(_) => Err(d.error(c.span, format!("this clause would be stored as `{text}`, which reads back as something else"))),
        Err(e) => Err(d.error(c.span, format!("this clause would be stored in a form that does not read back: {}", e.message))),
    }
}
