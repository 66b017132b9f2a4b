//! The crate's front door: [`Robbie`] over one store (seeded when new), with checked loads, the schema library, and explain, learn and plan as the CLI uses them.
//!
//! `Robbie::open` holds the store (sled locks it); a reader takes a [`Robbie::snapshot`] and
//! lets go, and opens the store again only to record what it computed.
//!
//! The store ([`Kb`]) keeps records; this layer computes them: it explains an episode and
//! hands the store the explanation's graph, generalizes it and hands the store the learned
//! schema. It does no IO of its own beyond the store.

use crate::explain::{explain, graph, ExplainConfig, ExplainError, Explanation};
use crate::kb::{episode_of, knowledge_srcs, Kb, LoadError, LoadReport, StoredSchema};
use crate::knowledge::{check_doc, Doc, Episode};
use crate::load_doc::LoadDoc;
use crate::lang::ast::Atom;
use crate::lang::LangError;
use crate::learn::{generalize, LearnError, Learned};
use crate::planner::{Budget, Plan};
use crate::schema::Schema;
use crate::storage::StoreError;
use crate::vocab::Library;
use std::path::Path;

/// Why a request could not be served.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum RobbieError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Facts(#[from] LangError),
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The episode could not be explained at all.
    #[error("cannot explain {episode}: {source}")]
    Explain { episode: String, source: ExplainError },
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// The world or the library has no PDDL form.
    #[error(transparent)]
    Pddl(#[from] crate::pddl::PddlError),
    /// A load (or a read of stored knowledge) was refused; nothing was written.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Load(#[from] LoadError),
}

impl Kb {
    /// Store an explanation's graph under its episode; an explanation that does not reach its
    /// goal is not recorded (and removes an earlier one).
    pub fn put_explanation(&self, x: &Explanation) -> Result<(), StoreError> {
        let r = x.achieved.then(|| crate::kb::ExplanationRecord { digest: x.digest.clone(), graph: graph(x), answers: crate::explain::answers(x) });
        self.put_explanation_record(&x.episode, r.as_ref())
    }

    /// Store a learned schema under its goal (see [`Kb::store_schema`]).
    pub fn store_learned(&self, learned: &Learned) -> Result<StoredSchema, LoadError> {
        self.store_schema(&learned.schema, format!("learned from {}", learned.schema.learned_from.clone().unwrap_or_default()))
    }
}

/// Validate `docs` (facts and solid models) and write them in one batch, or write nothing.
pub fn load_checked(kb: &Kb, docs: &[Doc], replace: bool) -> Result<LoadReport, RobbieError> {
    load_files_checked(kb, &docs.iter().map(LoadDoc::from_doc).collect::<Vec<_>>(), replace)
}

/// [`load_checked`] of files read for a load ([`LoadDoc`]: a large file is never held whole).
pub fn load_files_checked(kb: &Kb, files: &[LoadDoc], replace: bool) -> Result<LoadReport, RobbieError> {
    let prepared = kb.prepare_files(files, replace)?;
    crate::checks::check_rules(&prepared.knowledge, &files.iter().map(|f| &f.doc).collect::<Vec<_>>())?;
    for (ep, doc) in &prepared.episodes {
        crate::checks::check_goal(ep, doc, &prepared.knowledge)?;
        crate::checks::check_solids(ep, doc)?;
    }
    Ok(kb.commit(prepared)?)
}

/// The schema library of `kb` (its knowledge clauses and schemata), plus a file's own.
pub fn library(kb: &Kb, file: Option<&Doc>) -> Result<Library, RobbieError> {
    let k: Doc = kb.knowledge()?;
    let mut docs = vec![&k];
    docs.extend(file);
    Ok(Library::from_docs(&docs)?)
}

/// robbie over one store.
pub struct Robbie {
    kb: Kb,
    seeded: bool,
}

impl Robbie {
    /// Open the store in `dir` (created when absent); a new, empty store is seeded with the
    /// built-in domain knowledge and schema library.
    pub fn open(dir: &Path) -> Result<Robbie, RobbieError> {
        Robbie::open_wait(dir, std::time::Duration::ZERO)
    }

    /// [`Robbie::open`], waiting up to `wait` for another process to let go of the store.
    pub fn open_wait(dir: &Path, wait: std::time::Duration) -> Result<Robbie, RobbieError> {
        Robbie::with(Kb::open_wait(dir, wait)?)
    }

    /// A copy of everything stored, in memory (see [`Kb::snapshot`]): a reader takes one and
    /// lets go of the store; what it records goes to the copy only.
    pub fn snapshot(&self) -> Result<Robbie, RobbieError> {
        Ok(Robbie { kb: self.kb.snapshot()?, seeded: self.seeded })
    }

    /// A fresh, seeded store in memory.
    pub fn in_memory() -> Result<Robbie, RobbieError> {
        Robbie::with(Kb::in_memory())
    }

    fn with(kb: Kb) -> Result<Robbie, RobbieError> {
        let empty = kb.holds_nothing()?;
        if empty {
            let mut docs = vec![Doc::parse(crate::embedded_files::DOMAIN.0, crate::embedded_files::DOMAIN.1)?];
            for (file, text) in crate::embedded_files::SCHEMATA {
                docs.push(Doc::parse(file, text)?);
            }
            kb.load(&docs, false)?;
        }
        Ok(Robbie { kb, seeded: empty })
    }

    /// Whether opening seeded a new store.
    pub fn seeded(&self) -> bool {
        self.seeded
    }

    /// The store.
    pub fn kb(&self) -> &Kb {
        &self.kb
    }

    /// Load facts files, checked (facts and solid models), all or nothing.
    pub fn load(&self, docs: &[Doc], replace: bool) -> Result<LoadReport, RobbieError> {
        let report = load_checked(&self.kb, docs, replace)?;
        self.kb.flush()?;
        Ok(report)
    }

    /// [`Robbie::load`] of files read for a load ([`LoadDoc::parse`]).
    pub fn load_files(&self, files: &[LoadDoc], replace: bool) -> Result<LoadReport, RobbieError> {
        let report = load_files_checked(&self.kb, files, replace)?;
        self.kb.flush()?;
        Ok(report)
    }

    /// The stored episode `name`.
    pub fn episode(&self, name: &str) -> Result<Option<Episode>, RobbieError> {
        Ok(self.kb.episode(name)?)
    }

    /// The episode `name` of a document (not stored), read against the stored knowledge and
    /// checked against the solid model.
    pub fn episode_of(&self, doc: &Doc, name: &str) -> Result<Episode, RobbieError> {
        check_doc(doc)?;
        let stored = self.kb.knowledge()?;
        let ep = episode_of(doc, &knowledge_srcs(&[&stored]), name)?;
        crate::checks::check_solids(&ep, doc)?;
        Ok(ep)
    }

    /// The schema library: the store's, plus a file's own schemata and knowledge.
    pub fn library(&self, file: Option<&Doc>) -> Result<Library, RobbieError> {
        library(&self.kb, file)
    }

    /// Explain `ep` with the library (nothing is stored; see [`Robbie::record`]).
    pub fn explain(&self, ep: &Episode, lib: &Library) -> Result<Explanation, RobbieError> {
        explain(ep, lib, ExplainConfig::default()).map_err(|source| RobbieError::Explain { episode: ep.name.clone(), source })
    }

    /// The explanation of `ep` with `lib` as `explain` stored it, when it was computed from
    /// this episode and library (the same digest); `None` otherwise (explain it again).
    pub fn stored_explanation(&self, ep: &Episode, lib: &Library) -> Result<Option<Explanation>, RobbieError> {
        let Some(r) = self.kb.explanation_record(&ep.name)? else { return Ok(None) };
        let digest = crate::explain::digest(ep, lib);
        if r.digest != digest {
            return Ok(None);
        }
        Ok(crate::explain::from_answers(&r.answers, &digest))
    }

    /// Store an explanation's graph under its episode (one that does not reach its goal
    /// removes an earlier record).
    pub fn record(&self, x: &Explanation) -> Result<(), RobbieError> {
        self.kb.put_explanation(x)?;
        self.kb.flush()?;
        Ok(())
    }

    /// Learn the goal of `ep` afresh (without what was learned of that goal before): explain
    /// it, store the explanation, generalize it and store the schema under its goal.
    pub fn learn(&self, ep: &Episode, lib: &Library) -> Result<(Explanation, Learned, StoredSchema), RobbieError> {
        let concept = ep.goal.as_ref().map(|g| g.pred.clone()).unwrap_or_default();
        let fresh = lib.without_learned_for(&concept);
        let x = self.explain(ep, &fresh)?;
        self.kb.put_explanation(&x)?;
        let general = generalize(&x, ep, &fresh)?;
        let mut learned = crate::concepts::with_concepts(general.clone(), &x, ep, &fresh)?;
        if self.kb.stored_alike(&learned.schema)?.is_none() {
            // stored beside the schemata learned for the goal before, its concepts take names
            // none of theirs has (named against the whole library, not the fresh one)
            learned = crate::concepts::with_concepts(general, &x, ep, lib)?;
        }
        let stored = self.kb.store_learned(&learned)?;
        if stored.name != learned.schema.id.0 {
            // the name it is stored under (`MakeGoal_2`, ..), as `schemas show` prints it
            learned.schema.block.name = stored.name.clone();
            learned.schema.id.0 = stored.name.clone();
            learned.text = crate::lang::print(&crate::lang::ast::Module { items: vec![crate::lang::ast::Item::Block(learned.schema.block.clone())] });
        }
        self.kb.flush()?;
        Ok((x, learned, stored))
    }

    /// Plan `goal` in `ep`'s world with the schemata the store's goal index has for it, or,
    /// when it has none, for a concept defined the same way (the name is unimportant: a
    /// joint `RevoluteJoint(X, Y)` finds the schema learned for `Concept(?a, ?c) :=
    /// RevoluteJoint(?a, ?c)`).
    pub fn plan(&self, ep: &Episode, goal: &Atom, lib: &Library, budget: Budget) -> Result<Plan, RobbieError> {
        if lib.is_static_concept(&goal.pred) {
            return self.plan_all(ep, std::slice::from_ref(goal), lib, budget);
        }
        let (as_goal, names) = self.retrieve(goal, lib)?;
        if names.is_empty() && conjuncts_of(goal, lib).is_some() {
            return self.plan_all(ep, std::slice::from_ref(goal), lib, budget);
        }
        let schemata: Vec<&Schema> = names.iter().filter_map(|n| lib.schema(n)).collect();
        self.kb.flush()?;
        let mut p = crate::planner::plan(&ep.world, &as_goal, lib, &schemata, budget);
        p.goal = goal.to_string();
        Ok(p)
    }

    /// The library's task schemata and `ep`'s start and `goal` as a PDDL domain and problem,
    /// the goal retrieved as [`Robbie::plan`] retrieves it.
    pub fn export_pddl(&self, ep: &Episode, goal: &Atom, lib: &Library) -> Result<crate::pddl::Pddl, RobbieError> {
        let (as_goal, names) = self.retrieve(goal, lib)?;
        let schemata: Vec<&Schema> = names.iter().filter_map(|n| lib.schema(n)).collect();
        self.kb.flush()?;
        Ok(crate::pddl::export(&ep.world, &ep.name, &as_goal, lib, &schemata)?)
    }

    /// Plan a conjunction of goals (`X, Y`), each conjunct retrieved as [`Robbie::plan`] does;
    /// a conjunct that is a condition on pieces (an object concept, `Peg(Pin, ?s)`: see
    /// [`Library::is_static_concept`]) ties the roles of a goal's schema instead
    /// ([`crate::planner::plan_constrained`]).
    pub fn plan_all(&self, ep: &Episode, goals: &[Atom], lib: &Library, budget: Budget) -> Result<Plan, RobbieError> {
        let mut conj: Vec<(Atom, Vec<&Schema>)> = Vec::new();
        let mut constraints: Vec<Atom> = Vec::new();
        let mut todo: Vec<Atom> = goals.iter().rev().cloned().collect();
        let mut expanded = 0;
        while let Some(g) = todo.pop() {
            if lib.is_static_concept(&g.pred) {
                constraints.push(g);
                continue;
            }
            let (as_goal, names) = self.retrieve(&g, lib)?;
            // a goal concept no schema achieves, defined over one that some does and
            // conditions on pieces: its conjuncts
            if let (true, Some(parts)) = (names.is_empty() && expanded < 16, conjuncts_of(&g, lib)) {
                expanded += 1;
                todo.extend(parts.into_iter().rev());
                continue;
            }
            conj.push((as_goal, names.iter().filter_map(|n| lib.schema(n)).collect()));
        }
        self.kb.flush()?;
        let mut p = crate::planner::plan_constrained(&ep.world, &conj, &constraints, lib, budget);
        p.goal = goals.iter().map(|g| g.to_string()).collect::<Vec<_>>().join(", ");
        Ok(p)
    }

    /// The goal as the schemata found for it achieve it, and their names: by the goal index,
    /// else through a concept whose definition unfolds to the same joints.
    fn retrieve(&self, goal: &Atom, lib: &Library) -> Result<(Atom, Vec<String>), RobbieError> {
        let names = self.kb.schemata_for_goal(&goal.pred)?;
        if !names.is_empty() {
            return Ok((goal.clone(), names));
        }
        let unfolded = crate::planner::unfold(goal, lib.clauses());
        for d in lib.clauses().iter().filter(|c| c.kind == crate::lang::ast::ClauseKind::Definition && c.head.pred != goal.pred) {
            if d.head.args.len() != goal.args.len() {
                continue;
            }
            let other = Atom::new(d.head.pred.clone(), goal.args.clone());
            if crate::planner::unfold(&other, lib.clauses()) == unfolded {
                let names = self.kb.schemata_for_goal(&d.head.pred)?;
                if !names.is_empty() {
                    return Ok((other, names));
                }
            }
        }
        Ok((goal.clone(), Vec::new()))
    }
}

/// The conjuncts of `goal`'s one definition, when it has exactly one, whose body is atoms only
/// and holds at least one condition on pieces (an object concept): `PinnedWheel(A, C, P) :=
/// PulleyOnPin(A, C), Pin(P, ?s)` gives its two atoms, the head's variables replaced
/// by the goal's arguments (the others kept, as the definition's own).
fn conjuncts_of(goal: &Atom, lib: &Library) -> Option<Vec<Atom>> {
    use crate::lang::ast::{ClauseKind, Literal, Term};
    let mut defs = lib.clauses().iter().filter(|c| c.kind == ClauseKind::Definition && c.head.pred == goal.pred && c.head.args.len() == goal.args.len());
    let d = defs.next()?;
    if defs.next().is_some() {
        return None;
    }
    let env: std::collections::HashMap<String, Term> = d.head.args.iter().zip(&goal.args).filter_map(|(h, t)| if let Term::Var(v, _) = h { Some((v.clone(), t.clone())) } else { None }).collect();
    let parts: Vec<Atom> = d.body.iter().map(|l| if let Literal::Pos(a) = l { Some(crate::lang::term::substitute_atom(a, &env)) } else { None }).collect::<Option<_>>()?;
    parts.iter().any(|a| lib.is_static_concept(&a.pred)).then_some(parts)
}
