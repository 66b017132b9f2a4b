//! Interned values: hash-consed terms so joins compare `ValueId`s, their total order and facts-language printing.
//!
//! A `ValueId` names one ground term; equal terms always get the same id, so tuple equality is
//! id equality. `Value` is the owned form handed to hosts (built-ins, answers, proofs).

use std::cmp::Ordering;
use std::fmt;
use std::hash::{BuildHasherDefault, Hasher};

use crate::lang::ast::{ArithOp, Term};

/// An owned ground value of the facts language.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Value {
    /// A finite number.
    Num(f64),
    /// A bare word: `A`, `snug`.
    Sym(String),
    /// `"text"`
    Str(String),
    /// `f(t1, ..., tn)`, n >= 1.
    Compound(String, Vec<Value>),
    /// `[t1, ..., tn]`
    List(Vec<Value>),
}

impl Value {
    /// The value as a syntax-tree term (empty spans), e.g. to build facts for `Engine::add_facts`.
    pub fn to_term(&self) -> Term {
        match self {
            Value::Num(x) => Term::num(*x),
            Value::Sym(s) => Term::sym(s.clone()),
            Value::Str(s) => Term::Str(s.clone(), Default::default()),
            Value::Compound(f, args) => Term::app(f.clone(), args.iter().map(Value::to_term).collect()),
            Value::List(items) => Term::list(items.iter().map(Value::to_term).collect()),
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(x) if *x == 0.0 => f.write_str("0"),
            Value::Num(x) => write!(f, "{x}"),
            Value::Sym(s) => f.write_str(s),
            Value::Str(s) => write_quoted(f, s),
            Value::Compound(name, args) => {
                write!(f, "{name}(")?;
                write_seq(f, args)?;
                f.write_str(")")
            }
            Value::List(items) => {
                f.write_str("[")?;
                write_seq(f, items)?;
                f.write_str("]")
            }
        }
    }
}

fn write_seq(f: &mut fmt::Formatter<'_>, items: &[Value]) -> fmt::Result {
    for (i, v) in items.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{v}")?;
    }
    Ok(())
}

pub(crate) use crate::lang::write_quoted;

/// A hash-consed ground term inside one engine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct ValueId(pub(crate) u32);

impl ValueId {
    /// "No value": an unbound variable slot.
    pub(crate) const NONE: ValueId = ValueId(u32::MAX);
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Node {
    /// Bits of a finite f64, with -0 normalized to 0.
    Num(u64),
    Sym(Box<str>),
    Str(Box<str>),
    /// Functor (a `Sym` id) and arguments.
    Compound(ValueId, Box<[ValueId]>),
    List(Box<[ValueId]>),
}

/// A node borrowed (its strings and arguments not copied): what a lookup compares and hashes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum NodeRef<'a> {
    Num(u64),
    Sym(&'a str),
    Str(&'a str),
    Compound(ValueId, &'a [ValueId]),
    List(&'a [ValueId]),
}

impl Node {
    fn as_ref(&self) -> NodeRef<'_> {
        match self {
            Node::Num(x) => NodeRef::Num(*x),
            Node::Sym(s) => NodeRef::Sym(s),
            Node::Str(s) => NodeRef::Str(s),
            Node::Compound(f, xs) => NodeRef::Compound(*f, xs),
            Node::List(xs) => NodeRef::List(xs),
        }
    }
}

impl NodeRef<'_> {
    fn to_node(self) -> Node {
        match self {
            NodeRef::Num(x) => Node::Num(x),
            NodeRef::Sym(s) => Node::Sym(s.into()),
            NodeRef::Str(s) => Node::Str(s.into()),
            NodeRef::Compound(f, xs) => Node::Compound(f, xs.into()),
            NodeRef::List(xs) => Node::List(xs.into()),
        }
    }
}

/// The hash of a node, by the interner's Fx hasher.
pub(crate) fn node_hash(n: NodeRef<'_>) -> u64 {
    use std::hash::BuildHasher;
    FxBuild::default().hash_one(n)
}

/// Arguments a compound or list is interned from: up to 8 on the stack.
const INLINE_ARGS: usize = 8;

/// The table of interned values.
#[derive(Clone, Debug, Default)]
pub(crate) struct Interner {
    nodes: Vec<Node>,
    /// The height of each node's tree (a leaf is 1), saturating.
    depths: Vec<u16>,
    /// Every id, by the hash of its node (hashed and compared through `nodes`): each node is
    /// stored once, and a lookup of a value already interned allocates nothing.
    map: hashbrown::HashTable<ValueId>,
}

impl Interner {
    /// The id of `node`, interned if new (copied only then).
    pub(crate) fn intern_ref(&mut self, node: NodeRef<'_>) -> ValueId {
        let h = node_hash(node);
        let Interner { nodes, depths, map } = self;
        if let Some(&id) = map.find(h, |&id| nodes[id.0 as usize].as_ref() == node) {
            return id;
        }
        let id = ValueId(nodes.len() as u32);
        let depth = match node {
            NodeRef::Compound(_, xs) | NodeRef::List(xs) => xs.iter().map(|x| depths.get(x.0 as usize).copied().unwrap_or(1)).max().unwrap_or(0).saturating_add(1),
            _ => 1,
        };
        nodes.push(node.to_node());
        depths.push(depth);
        map.insert_unique(h, id, |&id| node_hash(nodes[id.0 as usize].as_ref()));
        id
    }

    /// The id of the compound `f(args..)` or (`f` = `None`) the list `[args..]`, its arguments
    /// made by `arg` (`None` from one gives `None`), interned without a copy of them unless new.
    pub(crate) fn intern_with<T>(&mut self, f: Option<ValueId>, items: &[T], mut arg: impl FnMut(&mut Interner, &T) -> Option<ValueId>) -> Option<ValueId> {
        let mut inline = [ValueId::NONE; INLINE_ARGS];
        let heap: Vec<ValueId>;
        let args: &[ValueId] = if items.len() <= INLINE_ARGS {
            for (slot, x) in inline.iter_mut().zip(items) {
                *slot = arg(self, x)?;
            }
            &inline[..items.len()]
        } else {
            heap = items.iter().map(|x| arg(self, x)).collect::<Option<_>>()?;
            &heap
        };
        Some(self.intern_ref(match f {
            Some(f) => NodeRef::Compound(f, args),
            None => NodeRef::List(args),
        }))
    }

    /// The height of the value's tree (a leaf is 1).
    pub(crate) fn depth(&self, id: ValueId) -> usize {
        self.depths.get(id.0 as usize).copied().unwrap_or(1) as usize
    }

    pub(crate) fn num(&mut self, x: f64) -> ValueId {
        let x = if x == 0.0 { 0.0 } else { x };
        self.intern_ref(NodeRef::Num(x.to_bits()))
    }

    pub(crate) fn sym(&mut self, s: &str) -> ValueId {
        self.intern_ref(NodeRef::Sym(s))
    }

    pub(crate) fn node(&self, id: ValueId) -> Option<&Node> {
        self.nodes.get(id.0 as usize)
    }

    pub(crate) fn as_num(&self, id: ValueId) -> Option<f64> {
        match self.node(id)? {
            Node::Num(bits) => Some(f64::from_bits(*bits)),
            _ => None,
        }
    }

    /// Interns an owned value.
    pub(crate) fn value(&mut self, v: &Value) -> Option<ValueId> {
        Some(match v {
            Value::Num(x) if x.is_finite() => self.num(*x),
            Value::Num(_) => return None,
            Value::Sym(s) => self.sym(s),
            Value::Str(s) => self.intern_ref(NodeRef::Str(s)),
            Value::Compound(f, args) if !args.is_empty() => {
                let f = self.sym(f);
                self.intern_with(Some(f), args, |i, a| i.value(a))?
            }
            Value::Compound(f, _) => self.sym(f),
            Value::List(items) => self.intern_with(None, items, |i, a| i.value(a))?,
        })
    }

    /// Interns a ground syntax term, folding constant arithmetic. `None` if it has a variable
    /// or its arithmetic fails.
    pub(crate) fn ground_term(&mut self, t: &Term) -> Option<ValueId> {
        Some(match t {
            Term::Num(x, _) if x.is_finite() => self.num(*x),
            Term::Num(..) | Term::Var(..) => return None,
            Term::Sym(s, _) => self.sym(s),
            Term::Str(s, _) => self.intern_ref(NodeRef::Str(s)),
            Term::Compound(f, args, _) if !args.is_empty() => {
                let f = self.sym(f);
                self.intern_with(Some(f), args, |i, a| i.ground_term(a))?
            }
            Term::Compound(f, _, _) => self.sym(f),
            Term::List(items, _) => self.intern_with(None, items, |i, a| i.ground_term(a))?,
            Term::Arith(op, a, b, _) => {
                let a = self.ground_term(a)?;
                let b = self.ground_term(b)?;
                let x = arith(*op, self.as_num(a)?, self.as_num(b)?)?;
                self.num(x)
            }
        })
    }

    /// The id of a ground term if it was interned (read-only: an unseen term has no id).
    pub(crate) fn find_term(&self, t: &Term) -> Option<ValueId> {
        let args: Vec<ValueId>;
        let node = match t {
            Term::Num(x, _) if x.is_finite() => NodeRef::Num((if *x == 0.0 { 0.0 } else { *x }).to_bits()),
            Term::Num(..) | Term::Var(..) => return None,
            Term::Sym(s, _) => NodeRef::Sym(s),
            Term::Str(s, _) => NodeRef::Str(s),
            Term::Compound(f, xs, _) if !xs.is_empty() => {
                let f = self.find_ref(NodeRef::Sym(f))?;
                args = xs.iter().map(|a| self.find_term(a)).collect::<Option<_>>()?;
                NodeRef::Compound(f, &args)
            }
            Term::Compound(f, _, _) => NodeRef::Sym(f),
            Term::List(items, _) => {
                args = items.iter().map(|a| self.find_term(a)).collect::<Option<_>>()?;
                NodeRef::List(&args)
            }
            Term::Arith(op, a, b, _) => {
                let x = arith(*op, self.as_num(self.find_term(a)?)?, self.as_num(self.find_term(b)?)?)?;
                NodeRef::Num((if x == 0.0 { 0.0 } else { x }).to_bits())
            }
        };
        self.find_ref(node)
    }

    fn find_ref(&self, node: NodeRef<'_>) -> Option<ValueId> {
        self.map.find(node_hash(node), |&id| self.nodes[id.0 as usize].as_ref() == node).copied()
    }

    /// The owned form of an id (an unknown id renders as the symbol `?`).
    pub(crate) fn get(&self, id: ValueId) -> Value {
        match self.node(id) {
            None => Value::Sym("?".into()),
            Some(Node::Num(bits)) => Value::Num(f64::from_bits(*bits)),
            Some(Node::Sym(s)) => Value::Sym(s.to_string()),
            Some(Node::Str(s)) => Value::Str(s.to_string()),
            Some(Node::Compound(f, args)) => {
                let name = match self.get(*f) {
                    Value::Sym(s) => s,
                    other => other.to_string(),
                };
                Value::Compound(name, args.iter().map(|a| self.get(*a)).collect())
            }
            Some(Node::List(items)) => Value::List(items.iter().map(|a| self.get(*a)).collect()),
        }
    }

    /// The fixed total order: numbers numerically, then symbols, strings, compounds, lists;
    /// within a kind lexicographically.
    pub(crate) fn compare(&self, a: ValueId, b: ValueId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (Some(na), Some(nb)) = (self.node(a), self.node(b)) else {
            return a.cmp(&b);
        };
        fn rank(n: &Node) -> u8 {
            match n {
                Node::Num(_) => 0,
                Node::Sym(_) => 1,
                Node::Str(_) => 2,
                Node::Compound(..) => 3,
                Node::List(_) => 4,
            }
        }
        match (na, nb) {
            (Node::Num(x), Node::Num(y)) => f64::from_bits(*x).total_cmp(&f64::from_bits(*y)),
            (Node::Sym(x), Node::Sym(y)) | (Node::Str(x), Node::Str(y)) => x.cmp(y),
            (Node::Compound(f, xs), Node::Compound(g, ys)) => {
                self.compare(*f, *g).then(xs.len().cmp(&ys.len())).then_with(|| self.compare_seq(xs, ys))
            }
            (Node::List(xs), Node::List(ys)) => self.compare_seq(xs, ys),
            _ => rank(na).cmp(&rank(nb)),
        }
    }

    fn compare_seq(&self, xs: &[ValueId], ys: &[ValueId]) -> Ordering {
        for (x, y) in xs.iter().zip(ys) {
            let o = self.compare(*x, *y);
            if o != Ordering::Equal {
                return o;
            }
        }
        xs.len().cmp(&ys.len())
    }
}

/// `a op b` on numbers; `None` on division by zero or a non-finite result.
pub(crate) fn arith(op: ArithOp, a: f64, b: f64) -> Option<f64> {
    let r = match op {
        ArithOp::Add => a + b,
        ArithOp::Sub => a - b,
        ArithOp::Mul => a * b,
        ArithOp::Div if b == 0.0 => return None,
        ArithOp::Div => a / b,
    };
    r.is_finite().then_some(r)
}

/// The hash of a tuple of ids (Fx accumulation, then a murmur finalizer).
#[inline]
pub(crate) fn hash_ids(ids: impl IntoIterator<Item = ValueId>) -> u64 {
    let mut h: u64 = 0;
    for id in ids {
        h = (h.rotate_left(5) ^ id.0 as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fmix64(h)
}

#[inline]
fn fmix64(mut k: u64) -> u64 {
    k ^= k >> 33;
    k = k.wrapping_mul(0xff51afd7ed558ccd);
    k ^= k >> 33;
    k = k.wrapping_mul(0xc4ceb9fe1a85ec53);
    k ^= k >> 33;
    k
}

/// Fx hasher for small keys, finished with a murmur mix.
///
/// The mix matters: an Fx product's low bits depend only on its inputs' low bits, and the
/// table picks a bucket by the low bits, while an integral f64 (a time step, a millimetre)
/// has its low 30 to 50 bits zero. Unmixed, every such number starts probing at the same
/// bucket, so interning the k-th distinct number costs O(k) and an episode's interning grows
/// quadratically with its length.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher(u64);

impl Hasher for FxHasher {
    fn finish(&self) -> u64 {
        fmix64(self.0)
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(*b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64)
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64)
    }
    fn write_u8(&mut self, x: u8) {
        self.write_u64(x as u64)
    }
}

pub(crate) type FxBuild = BuildHasherDefault<FxHasher>;
