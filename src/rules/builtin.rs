//! Host-registered built-in predicates: a name, a mode per argument, and a function from the bound arguments to the matching tuples.
//!
//! The engine calls a built-in only once every `ArgMode::In` argument is bound (the planner
//! orders body literals so; a rule where that is impossible is rejected). The function gets
//! every argument bound at call time (`Some`) or free (`None`) and returns full tuples; the
//! engine keeps those that agree with the bound arguments and binds the free ones from them.

use std::collections::HashMap;
use std::sync::Arc;

use super::value::Value;

/// Whether an argument of a built-in must be bound when it is called.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ArgMode {
    /// Must be bound on call.
    In,
    /// May be free; the built-in produces it.
    Out,
}

/// The function of a built-in: bound arguments in, matching full tuples out.
pub type BuiltinFn = dyn Fn(&[Option<Value>]) -> Vec<Vec<Value>> + Send + Sync;

/// A typed handle to a registered built-in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BuiltinId(pub(crate) u32);

#[derive(Clone)]
pub(crate) struct Builtin {
    pub(crate) name: String,
    pub(crate) modes: Vec<ArgMode>,
    pub(crate) f: Arc<BuiltinFn>,
}

#[derive(Clone, Default)]
pub(crate) struct Builtins {
    pub(crate) list: Vec<Builtin>,
    pub(crate) by_name: HashMap<String, BuiltinId>,
}

impl Builtins {
    pub(crate) fn get(&self, id: BuiltinId) -> Option<&Builtin> {
        self.list.get(id.0 as usize)
    }

    pub(crate) fn lookup(&self, name: &str) -> Option<(BuiltinId, &Builtin)> {
        let id = *self.by_name.get(name)?;
        Some((id, self.get(id)?))
    }

    pub(crate) fn add(&mut self, name: &str, modes: Vec<ArgMode>, f: Arc<BuiltinFn>) -> BuiltinId {
        let id = BuiltinId(self.list.len() as u32);
        self.list.push(Builtin { name: name.to_string(), modes, f });
        self.by_name.insert(name.to_string(), id);
        id
    }
}

impl std::fmt::Debug for Builtins {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.list.iter().map(|b| (&b.name, &b.modes))).finish()
    }
}
