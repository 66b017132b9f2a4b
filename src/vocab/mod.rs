//! The vocabulary every stage above the rule engine shares: the relation signatures, the base facts of an episode, and the schema library.
//!
//! - `relations.rs`: one table of every state, timeline, static and causality relation, each
//!   documented by its signature.
//! - `base.rs`: the facts the rules are given about an episode (timeline, the pieces' static
//!   facts, the emulated states as `holds(t, F)`).
//! - `library.rs`: the schemata and knowledge clauses, indexed by what suggests each schema.
//!
//! Term operations (match, substitute, unify, rename apart) are `lang::term`. The analyzer,
//! the generalizer and the planner read their vocabulary from here, not from each other.

pub mod base;
pub mod goal;
pub mod library;
pub mod relations;

pub use base::{command_kind, gap_facts, static_facts, untimed_term};
pub use goal::GoalRules;
pub use library::Library;
