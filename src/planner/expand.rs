//! Hierarchical expansion over the schema library, searched best-first: a fluent retrieves the schemata whose effects unify with it, their conditions become subgoals, at the bottom a schema's declared generator emits gripper commands, and every choice on the way (schema, role binding, generator sample, order of independent units) is a branch of one priority queue ordered by commands.
//!
//! A search node ([`Node`]) is one emulator state, the commands so far and an agenda of tasks
//! still to do (SHOP-style ordered decomposition, progressed left to right):
//! - `Achieve(f)`: skipped when f holds (serendipity); otherwise every schema with an effect
//!   unifying with f (or the one a subgoal's `how` names), with each completion of its roles
//!   (static `when` conditions against the world's features, `pre` conditions with open
//!   variables against the current state), is a child node carrying that schema out; when f
//!   still does not hold afterwards (two pieces were on the one to clear) it is achieved
//!   again (at most [`AGAIN`] times).
//! - `CarryOut(s)`: its conditions in order (a learned schema's subgoals, or `pre` then
//!   `needs`), each achieved as above, so what a generator needs is made true before it runs;
//!   conditions a later one clobbered are re-achieved (`Repair`, [`REPAIR_ROUNDS`] rounds).
//!   Then the schema's generator (`by`) runs (`Finish`), or its steps expand into their
//!   schemata (`Step`, one child per completion of the step's roles).
//! - Samples: a generator with several samples (`plan::samples`: where a piece moved aside
//!   goes) runs its first, and the node keeps a [`Point`] to come back to. When a later
//!   `Achieve` finds its fluent false and the sample is to blame (it undid the fluent, or the
//!   fluent names the moved piece and did not hold after it), the node from before the
//!   generator is queued again with each other sample after which the fluent holds, once per
//!   sample (conflict-directed backtracking). A later sample is not queued merely because the
//!   path's cost rose, so sampling costs nothing until a step needs it; a path that fails for
//!   a reason no `Achieve` names (a generator blocked by where the first sample put a piece)
//!   does not come back to it.
//! - Interleaving: a conjunction of goals, or a schema whose steps are two or more task
//!   schemata (a learned two-assembly schema), is carried out as one *thread* per unit; a
//!   unit yields after each of its subgoals and before its generator or steps, and there the
//!   search may continue any unfinished thread (each choice a child). Every one-after-the-other
//!   order is among the interleavings, so the shortest plan found is never longer than the
//!   units done in sequence. Nodes of several threads that reach the same agendas with the
//!   same fluents are merged, the one with fewer commands kept (the pieces' exact poses may
//!   differ). This merge and the samples taken only on a conflict are where the search is not
//!   exhaustive over its choices; the oracle (`exhaustive.rs`) branches on every sample.
//!
//! The queue orders nodes by commands so far plus an admissible estimate of the commands still
//! to come: [`crate::plan::command_floor`] of each generator the agenda will certainly run (a
//! schema being carried out or expanded always runs its generators), so the first complete
//! node taken from the queue whose goal holds is a shortest plan over these choices. A budget
//! of expansions and time ends the search with [`Fail::Budget`], never an error.
//!
//! No fluent, schema or generator is named here: all of them come from the library.

use super::{Budget, PlannedCommand};
use crate::emulator::Emulator;
use crate::lang::ast::Term;
use crate::lang::term::{has_var, match_term, substitute};
use crate::plan::{command_floor, command_text, generate_run, generate_samples, samples, Fluents, Operators};
use crate::schema::Schema;
use crate::vocab::Library;
use crate::world::{Command, World};
use std::cell::{Cell, RefCell};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::rc::Rc;

/// Variable name -> value.
pub type Env = HashMap<String, Term>;

/// Rounds of re-achieving conditions that a later condition's plan undid.
const REPAIR_ROUNDS: usize = 2;
/// Completions of a schema's open roles tried per candidate.
const COMPLETIONS: usize = 64;
/// Times a fluent is achieved once more when one application of a schema did not make it
/// true (another piece rests there too).
const AGAIN: u8 = 3;
/// Failure reasons kept per root of the search (for the refusal).
const REASONS: usize = 4;

/// How an expansion failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Fail {
    /// The node budget ran out.
    Budget,
    /// The library is wrong (a `how` naming no schema): reported as is, not searched around.
    Invalid(String),
}

/// The emulator after the commands so far.
#[derive(Clone)]
pub struct State {
    pub emu: Emulator,
    pub out: Vec<PlannedCommand>,
    pub skipped: Vec<String>,
    /// The fluents of `emu`, computed once per state (reset when commands run).
    pub fluents: std::cell::OnceCell<Vec<Term>>,
}

impl State {
    pub fn new(emu: Emulator) -> State {
        State { emu, out: Vec::new(), skipped: Vec::new(), fluents: std::cell::OnceCell::new() }
    }
}

/// What the expansion reads: the world, the library, the generators' limits, the budget.
pub struct Ctx<'a> {
    pub world: &'a World,
    pub lib: &'a Library,
    pub ops: &'a Operators<'a>,
    /// The library's derivation of a state's fluents.
    pub fluents: Fluents<'a>,
    /// The world's static facts as terms (`piece(A)`, `hole(A, socket)`, ..).
    pub statics: Vec<Term>,
    pub budget: Budget,
    pub started: std::time::Instant,
    /// Expansions so far (nodes taken from the queue and progressed).
    pub nodes: Cell<usize>,
    /// The command floor of each schema by name (memo of [`Ctx::floor`]).
    pub floors: RefCell<HashMap<String, usize>>,
}

/// One unit the search starts from: a schema and the binding of its roles (for a conjunction,
/// one per conjunct, carried out as threads).
pub struct Root<'a> {
    pub units: Vec<(&'a Schema, Env)>,
    /// Shown in a refusal: `with ?a = A, ..`.
    pub label: String,
}

/// How a search ended.
pub enum Found {
    /// The goal holds at the end of these commands (the shortest such found).
    Plan { state: State, root: usize },
    /// Complete agendas only, the goal never holding at their end: the shortest of them.
    NotReached { state: State, root: usize },
    /// Every branch failed: the reasons, per root.
    Refused(Vec<(String, Vec<String>)>),
    /// The library is wrong, or the goal's rules failed.
    Invalid(String),
    /// The budget ran out.
    OutOfBudget,
}

type Goals = Rc<Vec<String>>;

/// Conditions made true together (a learned subgoal's fluents), with the schema to use.
struct Cond {
    fs: Vec<Term>,
    how: Option<Term>,
    /// A learned subgoal (recorded as skipped when it holds), not a `pre` or `needs`.
    record: bool,
}

#[derive(Clone)]
enum Task<'a> {
    Achieve { f: Term, how: Option<Term>, reason: Rc<str>, goals: Goals, again: u8 },
    Group { k: usize, cond: Rc<Cond>, reason: Rc<str>, goals: Goals },
    Repair { conds: Rc<Vec<Rc<Cond>>>, round: usize, reason: Rc<str>, goals: Goals },
    CarryOut { s: &'a Schema, env: Rc<Env>, reason: Rc<str>, goals: Goals, top: bool },
    Finish { s: &'a Schema, env: Rc<Env>, reason: Rc<str>, goals: Goals, top: bool },
    Step { s: &'a Schema, i: usize, env: Rc<Env>, reason: Rc<str>, goals: Goals, top: bool },
    /// A unit's boundary: the search may continue another thread here.
    Yield,
}

/// A persistent list of tasks (shared tails between a node and its children).
type List<'a> = Option<Rc<Cons<'a>>>;

struct Cons<'a> {
    task: Task<'a>,
    next: List<'a>,
}

fn push_all<'a>(mut list: List<'a>, tasks: Vec<Task<'a>>) -> List<'a> {
    for task in tasks.into_iter().rev() {
        list = Some(Rc::new(Cons { task, next: list }));
    }
    list
}

fn iter<'b, 'a>(list: &'b List<'a>) -> impl Iterator<Item = &'b Task<'a>> {
    let mut cur = list.as_deref();
    std::iter::from_fn(move || {
        let c = cur?;
        cur = c.next.as_deref();
        Some(&c.task)
    })
}

/// A search node.
#[derive(Clone)]
struct Node<'a> {
    st: State,
    threads: Vec<List<'a>>,
    cur: usize,
    /// What follows once every thread is done (the rest of the agenda that forked them).
    join: List<'a>,
    root: usize,
    depth: usize,
    /// The sampled generators run on the way here, the latest first.
    points: Points<'a>,
}

/// A sampled generator's run on a node's path (`plan::samples`): the search may come back to
/// it for another of its samples when a later step needs what the sample taken did not give.
struct Point<'a> {
    at: Rc<Sampled<'a>>,
    /// The fluents that held before the generator ran and not after the sample taken.
    lost: Vec<Term>,
    /// The fluents after the sample taken, by [`term_hash`].
    after: HashSet<u64>,
}

/// What the samples of one sampled generator's run share: the node just before it ran, and
/// its samples once a later step asked for them.
struct Sampled<'a> {
    /// The node with the generator's task taken off its agenda, before its commands; its
    /// commands and skipped subgoals are left out (`out` and `skipped` of every node on the
    /// path after it begin with them: a node's are only ever appended to).
    before: Node<'a>,
    out: usize,
    skipped: usize,
    call: Term,
    reason: Rc<str>,
    /// The piece the generator moves (its first argument, as every generator's).
    moved: Term,
    /// Every sample (`plan::generate_samples`) with its fluents, made the first time a later
    /// step asks.
    samples: std::cell::OnceCell<Vec<(Vec<Command>, Emulator, Vec<Term>)>>,
    /// The samples some node already carries (the first: the node that ran the generator).
    taken: RefCell<Vec<usize>>,
}

type Points<'a> = Option<Rc<PCons<'a>>>;

struct PCons<'a> {
    point: Point<'a>,
    next: Points<'a>,
}

/// What progressing a node came to.
enum Step<'a> {
    Children(Vec<Node<'a>>),
    /// A generator ran: the node goes back on the queue at its new cost.
    Ran(Node<'a>),
    Complete(Node<'a>),
    Failed(usize, String),
    Invalid(String),
}

struct Entry<'a> {
    f: usize,
    g: usize,
    depth: usize,
    seq: usize,
    done: bool,
    node: Node<'a>,
}

impl PartialEq for Entry<'_> {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry<'_> {}
impl PartialOrd for Entry<'_> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry<'_> {
    /// The greater is taken first: fewer commands estimated, then a complete plan, then more
    /// commands done (nearer the end), deeper, and the first made (the library's order).
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.cmp(&self.f).then(self.done.cmp(&o.done)).then(self.g.cmp(&o.g)).then(self.depth.cmp(&o.depth)).then(o.seq.cmp(&self.seq))
    }
}

fn env_text(env: &Env) -> String {
    let mut v: Vec<String> = env.iter().map(|(k, t)| format!("{k}={t}")).collect();
    v.sort();
    v.join(",")
}

impl Task<'_> {
    /// What the task will do, for merging nodes that reached the same agenda.
    fn key(&self) -> String {
        match self {
            Task::Achieve { f, how, again, .. } => format!("A{f}/{how:?}/{again}"),
            Task::Group { k, cond, .. } => format!("G{k}/{:?}", cond.fs),
            Task::Repair { conds, round, .. } => format!("R{round}/{:?}", conds.iter().map(|c| &c.fs).collect::<Vec<_>>()),
            Task::CarryOut { s, env, .. } => format!("C{}/{}", s.id, env_text(env)),
            Task::Finish { s, env, .. } => format!("F{}/{}", s.id, env_text(env)),
            Task::Step { s, i, env, .. } => format!("S{}/{i}/{}", s.id, env_text(env)),
            Task::Yield => "Y".into(),
        }
    }
}

impl<'a> Ctx<'a> {
    fn tick(&self) -> Result<(), Fail> {
        let n = self.nodes.get() + 1;
        self.nodes.set(n);
        if n > self.budget.nodes || self.started.elapsed() > self.budget.time {
            return Err(Fail::Budget);
        }
        Ok(())
    }

    fn holds(&self, st: &State, f: &Term) -> bool {
        st.fluents.get_or_init(|| self.fluents.of(&st.emu)).iter().any(|g| match_term(f, g, &mut HashMap::new()))
    }

    fn now<'s>(&self, st: &'s State) -> &'s [Term] {
        st.fluents.get_or_init(|| self.fluents.of(&st.emu))
    }

    /// The point of `at`'s run whose sample ended with the fluents `after` (`before`: the
    /// fluents of the state it ran from).
    fn point(at: Rc<Sampled<'a>>, before: &[Term], after: &[Term]) -> Point<'a> {
        let after: HashSet<u64> = after.iter().map(term_hash).collect();
        let lost = before.iter().filter(|f| !after.contains(&term_hash(f))).cloned().collect();
        Point { at, lost, after }
    }

    /// `f` does not hold at `node`: for each sampled generator run on its path whose sample
    /// taken is to blame (it undid `f`, or `f` names the piece it moved and did not hold
    /// after it), a node that took instead each other sample after which `f` holds, made
    /// once per sample (conflict-directed: a later sample is tried only when a later step
    /// needs what the first did not give, never merely because the cost rose).
    fn resample(&self, node: &Node<'a>, f: &Term, later: &mut Vec<Node<'a>>) {
        let found = |fs: &[Term]| fs.iter().any(|g| match_term(f, g, &mut HashMap::new()));
        let mut cur = node.points.as_deref();
        while let Some(c) = cur {
            cur = c.next.as_deref();
            let p = &c.point;
            let at = &p.at;
            let blamed = found(&p.lost) || (mentions(f, &at.moved) && !p.after.contains(&term_hash(f)));
            if !blamed {
                continue;
            }
            let all = at.samples.get_or_init(|| match generate_samples(self.ops, &at.before.st.emu, self.world, &at.call) {
                Ok(runs) => runs
                    .into_iter()
                    .map(|(c, e)| {
                        let fs = self.fluents.of(&e);
                        (c, e, fs)
                    })
                    .collect(),
                Err(_) => Vec::new(),
            });
            for (i, (cmds, end, fs)) in all.iter().enumerate() {
                if at.taken.borrow().contains(&i) || !found(fs) {
                    continue;
                }
                at.taken.borrow_mut().push(i);
                let mut n = at.before.clone();
                n.st.out = node.st.out[..at.out].to_vec();
                n.st.skipped = node.st.skipped[..at.skipped].to_vec();
                let before = self.fluents.of(&n.st.emu);
                emit(&mut n.st, cmds.clone(), end.clone(), &at.reason);
                let _ = n.st.fluents.set(fs.clone());
                n.points = Some(Rc::new(PCons { point: Self::point(Rc::clone(at), &before, fs), next: n.points.take() }));
                later.push(n);
            }
        }
    }

    /// The fewest commands carrying out `s` takes: its generator's floor, or its steps'.
    fn floor(&self, s: &Schema, depth: usize) -> usize {
        if let Some(&n) = self.floors.borrow().get(&s.id.0) {
            return n;
        }
        let n = match &s.by {
            Some(Term::Compound(g, _, _)) => command_floor(g).unwrap_or(0),
            Some(_) => 0,
            None if depth < 16 => s.steps.iter().filter_map(|st| self.lib.schema(&st.pred)).map(|t| self.floor(t, depth + 1)).sum(),
            None => 0,
        };
        self.floors.borrow_mut().insert(s.id.0.clone(), n);
        n
    }

    /// The estimate of the commands still to come: the floors of the generators the agendas
    /// will run whatever is chosen.
    fn estimate(&self, n: &Node) -> usize {
        let mut h = 0;
        for list in n.threads.iter().chain(std::iter::once(&n.join)) {
            for t in iter(list) {
                h += match t {
                    Task::CarryOut { s, .. } | Task::Finish { s, .. } => self.floor(s, 0),
                    Task::Step { s, i, .. } => s.steps.get(*i).and_then(|st| self.lib.schema(&st.pred)).map(|t| self.floor(t, 0)).unwrap_or(0),
                    _ => 0,
                };
            }
        }
        h
    }

    /// Best-first search from `start` over `roots`; a complete node is a plan when `reached`
    /// says its goal holds at its end (an error of the goal's rules ends the search with it).
    pub fn search(&self, start: &State, roots: &[Root<'a>], reached: &dyn Fn(&State) -> Result<bool, String>) -> Found {
        let mut heap: BinaryHeap<Entry<'a>> = BinaryHeap::new();
        let mut seq = 0;
        let mut reasons: Vec<Vec<String>> = vec![Vec::new(); roots.len()];
        let mut seen: HashMap<String, usize> = HashMap::new();
        let mut not_reached: Option<Node<'a>> = None;
        for (i, r) in roots.iter().enumerate() {
            let mut threads: Vec<List<'a>> = r
                .units
                .iter()
                .map(|(s, env)| push_all(None, vec![Task::CarryOut { s, env: Rc::new(env.clone()), reason: instance(s, env).into(), goals: Rc::default(), top: true }]))
                .collect();
            if threads.len() > 1 {
                // which unit goes first is a choice too
                threads[0] = push_all(threads[0].take(), vec![Task::Yield]);
            }
            let node = Node { st: start.clone(), threads, cur: 0, join: None, root: i, depth: 0, points: None };
            let f = node.st.out.len() + self.estimate(&node);
            heap.push(Entry { f, g: node.st.out.len(), depth: 0, seq, done: false, node });
            seq += 1;
        }
        while let Some(e) = heap.pop() {
            if e.done {
                return Found::Plan { root: e.node.root, state: e.node.st };
            }
            let mut node = e.node;
            if node.threads.len() > 1 {
                // interleavings that met again: keep the cheaper
                let key = self.merge_key(&node);
                match seen.get(&key) {
                    Some(&g) if g <= node.st.out.len() => continue,
                    _ => {
                        seen.insert(key, node.st.out.len());
                    }
                }
            }
            if self.tick().is_err() {
                return Found::OutOfBudget;
            }
            node.depth += 1;
            let mut push = |heap: &mut BinaryHeap<Entry<'a>>, node: Node<'a>, done: bool| {
                let g = node.st.out.len();
                let f = if done { g } else { g + self.estimate(&node) };
                heap.push(Entry { f, g, depth: node.depth, seq, done, node });
                seq += 1;
            };
            let mut later = Vec::new();
            let step = self.progress(node, &mut later);
            for c in later {
                push(&mut heap, c, false);
            }
            match step {
                Step::Children(cs) => {
                    for c in cs {
                        push(&mut heap, c, false);
                    }
                }
                Step::Ran(n) => push(&mut heap, n, false),
                Step::Complete(n) => {
                    let ok = match reached(&n.st) {
                        Ok(ok) => ok,
                        Err(why) => return Found::Invalid(why),
                    };
                    if ok {
                        push(&mut heap, n, true);
                    } else if not_reached.as_ref().is_none_or(|b| n.st.out.len() < b.st.out.len()) {
                        not_reached = Some(n);
                    }
                }
                Step::Failed(root, why) => {
                    let r = &mut reasons[root];
                    if r.len() < REASONS && !r.contains(&why) {
                        r.push(why);
                    }
                }
                Step::Invalid(why) => return Found::Invalid(why),
            }
        }
        if let Some(n) = not_reached {
            return Found::NotReached { root: n.root, state: n.st };
        }
        Found::Refused(roots.iter().zip(reasons).map(|(r, w)| (r.label.clone(), w)).collect())
    }

    /// The agendas and the fluents of a node, as one string.
    fn merge_key(&self, n: &Node) -> String {
        let mut fl: Vec<String> = n.st.fluents.get_or_init(|| self.fluents.of(&n.st.emu)).iter().map(|f| f.to_string()).collect();
        fl.sort();
        let mut key = format!("{}|{}|", n.root, n.cur);
        for list in n.threads.iter().chain(std::iter::once(&n.join)) {
            for t in iter(list) {
                key.push_str(&t.key());
                key.push(';');
            }
            key.push('|');
        }
        key.push_str(&fl.join(","));
        key
    }

    /// Progress `node` through the tasks that need no choice, up to a choice, a generator's
    /// commands, the end of the agenda or a failure.
    fn progress(&self, mut node: Node<'a>, later: &mut Vec<Node<'a>>) -> Step<'a> {
        loop {
            let head = node.threads[node.cur].take();
            let Some(cons) = head else {
                // this thread is done: another, or what follows them, or the end
                let open: Vec<usize> = (0..node.threads.len()).filter(|&t| node.threads[t].is_some()).collect();
                if open.is_empty() {
                    if node.join.is_some() {
                        node.threads = vec![node.join.take()];
                        node.cur = 0;
                        continue;
                    }
                    return Step::Complete(node);
                }
                match self.switch(node, &open) {
                    Ok(n) => {
                        node = n;
                        continue;
                    }
                    Err(cs) => return Step::Children(cs),
                }
            };
            node.threads[node.cur] = cons.next.clone();
            let root = node.root;
            let fail = |why: String| Step::Failed(root, why);
            match &cons.task {
                Task::Yield => {
                    let open: Vec<usize> = (0..node.threads.len()).filter(|&t| node.threads[t].is_some()).collect();
                    if open.len() <= 1 {
                        if let Some(&t) = open.first() {
                            node.cur = t;
                        }
                        continue;
                    }
                    match self.switch(node, &open) {
                        Ok(n) => node = n,
                        Err(cs) => return Step::Children(cs),
                    }
                }
                Task::Achieve { f, how, reason, goals, again } => {
                    if self.holds(&node.st, f) {
                        continue;
                    }
                    self.resample(&node, f, later);
                    let key = f.to_string();
                    if goals.contains(&key) {
                        return fail(format!("making {f} true needs {f} first"));
                    }
                    if *again == 0 {
                        return fail(format!("{f} still does not hold after {AGAIN} more applications, in: {reason}"));
                    }
                    let candidates = match self.candidates(f, how.as_ref()) {
                        Ok(c) => c,
                        Err(Fail::Invalid(w)) => return Step::Invalid(w),
                        Err(Fail::Budget) => return fail("budget".into()),
                    };
                    if candidates.is_empty() {
                        return fail(format!("no schema in the library has an effect {f}"));
                    }
                    let mut inner: Vec<String> = goals.to_vec();
                    inner.push(key);
                    let inner: Goals = Rc::new(inner);
                    let mut children = Vec::new();
                    let mut none = Vec::new();
                    for (s, env) in candidates {
                        let completions = self.complete(s, env, &node.st);
                        if completions.is_empty() {
                            none.push(format!("{}: no binding of its roles", s.id));
                        }
                        for env in completions {
                            let inst = instance(s, &env);
                            let mut c = node.clone();
                            let tasks = vec![
                                Task::CarryOut { s, env: Rc::new(env), reason: format!("{inst} for {f}, in: {reason}").into(), goals: inner.clone(), top: false },
                                Task::Achieve { f: f.clone(), how: how.clone(), reason: reason.clone(), goals: goals.clone(), again: again - 1 },
                            ];
                            c.threads[c.cur] = push_all(c.threads[c.cur].take(), tasks);
                            children.push(c);
                        }
                    }
                    if children.is_empty() {
                        return fail(format!("cannot make {f} true: {}", none.join("; ")));
                    }
                    if children.len() == 1 {
                        node = children.pop().unwrap();
                        continue;
                    }
                    return Step::Children(children);
                }
                Task::Group { k, cond, reason, goals } => {
                    let text = cond_text(&cond.fs);
                    if cond.fs.iter().all(|f| self.holds(&node.st, f)) {
                        if cond.record {
                            node.st.skipped.push(text);
                        }
                        continue;
                    }
                    let why: Rc<str> = if cond.record { format!("subgoal {}: make {text} true, in: {reason}", k + 1).into() } else { reason.clone() };
                    let tasks = cond.fs.iter().map(|f| Task::Achieve { f: f.clone(), how: cond.how.clone(), reason: why.clone(), goals: goals.clone(), again: AGAIN }).collect();
                    node.threads[node.cur] = push_all(node.threads[node.cur].take(), tasks);
                }
                Task::Repair { conds, round, reason, goals } => {
                    let undone: Vec<&Rc<Cond>> = conds.iter().filter(|c| !c.fs.iter().all(|f| self.holds(&node.st, f))).collect();
                    if undone.is_empty() {
                        continue;
                    }
                    if *round >= REPAIR_ROUNDS {
                        let text: Vec<String> = undone.iter().map(|c| cond_text(&c.fs)).collect();
                        return fail(format!("{} undone again by later subgoals", text.join(", ")));
                    }
                    let why: Rc<str> = format!("again, undone: {reason}").into();
                    let mut tasks: Vec<Task<'a>> = undone
                        .iter()
                        .flat_map(|c| c.fs.iter().map(|f| Task::Achieve { f: f.clone(), how: c.how.clone(), reason: why.clone(), goals: goals.clone(), again: AGAIN }))
                        .collect();
                    tasks.push(Task::Repair { conds: conds.clone(), round: round + 1, reason: reason.clone(), goals: goals.clone() });
                    node.threads[node.cur] = push_all(node.threads[node.cur].take(), tasks);
                }
                Task::CarryOut { s, env, reason, goals, top } => {
                    let tasks = self.carry_out(s, env, reason, goals, *top);
                    node.threads[node.cur] = push_all(node.threads[node.cur].take(), tasks);
                }
                Task::Finish { s, env, reason, goals, top } => {
                    if let Some(by) = &s.by {
                        let call = substitute(by, env);
                        let sampled = match &call {
                            Term::Compound(g, args, _) if samples(g) > 1 => args.first().cloned(),
                            _ => None,
                        };
                        // a sampled generator: the node before it, to come back to
                        let before = sampled.map(|moved| {
                            let st = State { emu: node.st.emu.clone(), out: Vec::new(), skipped: Vec::new(), fluents: std::cell::OnceCell::new() };
                            let light = Node { st, threads: node.threads.clone(), cur: node.cur, join: node.join.clone(), root: node.root, depth: node.depth, points: node.points.clone() };
                            (light, node.st.out.len(), node.st.skipped.len(), moved)
                        });
                        return match generate_run(self.ops, &node.st.emu, self.world, &call) {
                            Ok((cmds, end)) => {
                                // the fluents before the commands (the state's, computed once)
                                let fs = before.as_ref().map(|_| {
                                    self.now(&node.st);
                                    node.st.fluents.take().unwrap_or_default()
                                });
                                emit(&mut node.st, cmds, end, reason);
                                if let (Some((before, out, skipped, moved)), Some(fs)) = (before, fs) {
                                    let at = Rc::new(Sampled { before, out, skipped, call, reason: reason.clone(), moved, samples: Default::default(), taken: RefCell::new(vec![0]) });
                                    let point = Self::point(at, &fs, self.now(&node.st));
                                    node.points = Some(Rc::new(PCons { point, next: node.points.take() }));
                                }
                                Step::Ran(node)
                            }
                            Err(e) => fail(format!("{e}, in: {reason}")),
                        };
                    }
                    if s.steps.is_empty() {
                        return fail(format!("schema {} has no generator (by) and no steps to expand", s.id));
                    }
                    let step = |i: usize, top: bool| Task::Step { s, i, env: env.clone(), reason: reason.clone(), goals: goals.clone(), top };
                    // two or more task-level steps of a unit: threads that may interleave
                    let composite = s.steps.len() > 1 && s.steps.iter().all(|st| self.lib.schema(&st.pred).is_some_and(|t| t.by.is_none()));
                    if *top && composite && node.threads.len() == 1 && node.join.is_none() {
                        node.join = node.threads[0].take();
                        node.threads = (0..s.steps.len()).map(|i| push_all(None, vec![step(i, true)])).collect();
                        let open: Vec<usize> = (0..node.threads.len()).collect();
                        match self.switch(node, &open) {
                            Ok(n) => node = n,
                            Err(cs) => return Step::Children(cs),
                        }
                        continue;
                    }
                    let tasks = (0..s.steps.len()).map(|i| step(i, false)).collect();
                    node.threads[node.cur] = push_all(node.threads[node.cur].take(), tasks);
                }
                Task::Step { s, i, env, reason, goals, top } => {
                    let st = &s.steps[*i];
                    let Some(sub) = self.lib.schema(&st.pred) else {
                        return Step::Invalid(format!("schema {} has a step {}, which is not in the library", s.id, st.pred));
                    };
                    let args: Vec<Term> = st.args.iter().map(|a| substitute(a, env)).collect();
                    let senv = role_env(sub, &args);
                    let inst = instance(sub, &senv);
                    let completions = self.complete(sub, senv, &node.st);
                    if completions.is_empty() {
                        return fail(format!("{inst}: no binding of its roles, in: {reason}"));
                    }
                    let why: Rc<str> = format!("step {inst}, in: {reason}").into();
                    let mut children: Vec<Node<'a>> = completions
                        .into_iter()
                        .map(|c| {
                            let mut n = node.clone();
                            let t = Task::CarryOut { s: sub, env: Rc::new(c), reason: why.clone(), goals: goals.clone(), top: *top };
                            n.threads[n.cur] = push_all(n.threads[n.cur].take(), vec![t]);
                            n
                        })
                        .collect();
                    if children.len() == 1 {
                        node = children.pop().unwrap();
                        continue;
                    }
                    return Step::Children(children);
                }
            }
        }
    }

    /// Continue with one of the `open` threads: the node itself when there is one, else one
    /// child per thread.
    fn switch(&self, mut node: Node<'a>, open: &[usize]) -> Result<Node<'a>, Vec<Node<'a>>> {
        if open.len() == 1 {
            node.cur = open[0];
            return Ok(node);
        }
        Err(open
            .iter()
            .map(|&t| {
                let mut c = node.clone();
                c.cur = t;
                c
            })
            .collect())
    }

    /// The agenda that carries out `s` under `env`: its conditions (each unit's boundary a
    /// yield when `top`), the repair of what later ones undid, then its generator or steps.
    fn carry_out(&self, s: &'a Schema, env: &Rc<Env>, reason: &Rc<str>, goals: &Goals, top: bool) -> Vec<Task<'a>> {
        let mut conds: Vec<Rc<Cond>> = Vec::new();
        if s.subgoals.is_empty() {
            conds.extend(s.pre.iter().chain(&s.needs).map(|f| Rc::new(Cond { fs: vec![substitute(f, env)], how: None, record: false })));
        } else {
            let mut ks: Vec<u32> = s.subgoals.iter().map(|(k, _, _)| *k).collect();
            ks.dedup();
            for k in ks {
                let g: Vec<&(u32, Term, Term)> = s.subgoals.iter().filter(|(j, _, _)| *j == k).collect();
                let how = substitute(&g[0].2, env);
                let how = matches!(how, Term::Compound(..)).then_some(how);
                conds.push(Rc::new(Cond { fs: g.iter().map(|(_, f, _)| substitute(f, env)).collect(), how, record: true }));
            }
            conds.extend(s.needs.iter().map(|f| Rc::new(Cond { fs: vec![substitute(f, env)], how: None, record: false })));
        }
        let mut tasks = Vec::new();
        for (k, c) in conds.iter().enumerate() {
            tasks.push(Task::Group { k, cond: c.clone(), reason: reason.clone(), goals: goals.clone() });
            if top {
                tasks.push(Task::Yield);
            }
        }
        // re-achieve what a later condition undid, of what the steps need: the conditions, and
        // the subgoals that held from the start in training (`any`); a subgoal made true by a
        // named schema only as a means to a later one (the base cleared to be turned over,
        // then the wheel stacked on it) may be undone by that later one
        let pre: Vec<Term> = s.pre.iter().chain(&s.needs).map(|f| substitute(f, env)).collect();
        let kept: Vec<Rc<Cond>> = conds.into_iter().filter(|c| !c.record || c.how.is_none() || c.fs.iter().any(|f| pre.contains(f))).collect();
        tasks.push(Task::Repair { conds: Rc::new(kept), round: 0, reason: reason.clone(), goals: goals.clone() });
        tasks.push(Task::Finish { s, env: env.clone(), reason: reason.clone(), goals: goals.clone(), top });
        tasks
    }

    /// The schemata that could make `f` true, each with the bindings the match gives.
    fn candidates(&self, f: &Term, how: Option<&Term>) -> Result<Vec<(&'a Schema, Env)>, Fail> {
        if let Some(h @ Term::Compound(name, args, _)) = how {
            let s = self.lib.schema(name).ok_or_else(|| Fail::Invalid(format!("the subgoal {f} names schema {name} ({h}), which is not in the library")))?;
            return Ok(vec![(s, role_env(s, args))]);
        }
        let mut out = Vec::new();
        for s in self.lib.schemata().iter().filter(|s| plannable(self.lib, s, 0)) {
            for e in &s.effects {
                let mut env = Env::new();
                if match_term(e, f, &mut env) {
                    // bind only to values, never a variable to a variable
                    env.retain(|_, v| !matches!(v, Term::Var(..)));
                    out.push((s, env));
                    break;
                }
            }
        }
        Ok(out)
    }

    /// Every completion of `env` over the schema's open variables: `when` conditions against
    /// the static facts, then open `pre` conditions against the current state.
    fn complete(&self, s: &Schema, env: Env, st: &State) -> Vec<Env> {
        let mut conds: Vec<(Term, bool)> = s.when.iter().map(|a| (Term::app(a.pred.clone(), a.args.clone()), true)).collect();
        conds.extend(s.pre.iter().map(|p| (p.clone(), false)));
        let now = st.fluents.get_or_init(|| self.fluents.of(&st.emu)).clone();
        let mut out = vec![env];
        for (c, is_static) in conds {
            let mut next = Vec::new();
            for env in &out {
                let c = substitute(&c, env);
                if !has_var(&c) {
                    next.push(env.clone());
                    continue;
                }
                let pool = if is_static { &self.statics } else { &now };
                let mut any = false;
                for g in pool {
                    let mut e = env.clone();
                    if match_term(&c, g, &mut e) {
                        any = true;
                        next.push(e);
                    }
                }
                if !any && !is_static {
                    // an open state condition nothing matches yet: left to be achieved
                    next.push(env.clone());
                }
            }
            next.truncate(COMPLETIONS);
            out = next;
        }
        out
    }
}

fn cond_text(fs: &[Term]) -> String {
    fs.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(" and ")
}

/// Record a generator's commands and take the emulator they were verified on, `end` (the
/// node's emulator after them: the generator ran them from it).
fn emit(st: &mut State, cmds: Vec<Command>, end: Emulator, reason: &str) {
    st.fluents = std::cell::OnceCell::new();
    st.emu = end;
    for c in cmds {
        st.out.push(PlannedCommand { text: command_text(&c), command: c, reason: reason.to_string() });
    }
}

/// The schema's roles bound positionally to `args` (arguments still variables stay open).
pub fn role_env(s: &Schema, args: &[Term]) -> Env {
    s.roles.iter().zip(args).filter(|(_, a)| !has_var(a)).map(|(r, a)| (r.clone(), a.clone())).collect()
}

/// `Name(v1, ..)` with the roles bound so far (`?r` for the open ones).
pub fn instance(s: &Schema, env: &Env) -> String {
    let args: Vec<String> = s.roles.iter().map(|r| env.get(r).map(|t| t.to_string()).unwrap_or_else(|| format!("?{r}"))).collect();
    format!("{}({})", s.id, args.join(", "))
}

/// Whether the schema bottoms out in generators: it has one, or all its steps do.
fn plannable(lib: &Library, s: &Schema, depth: usize) -> bool {
    s.by.is_some() || (depth < 16 && !s.steps.is_empty() && s.steps.iter().all(|st| lib.schema(&st.pred).is_some_and(|t| plannable(lib, t, depth + 1))))
}

/// Whether `t` is or has the symbol `s` among its arguments.
fn mentions(t: &Term, s: &Term) -> bool {
    t == s || matches!(t, Term::Compound(_, a, _) if a.iter().any(|x| mentions(x, s)))
}

/// A hash of a term's structure (its spans aside, numbers by their bits): fluents compared as
/// sets without printing them.
fn term_hash(t: &Term) -> u64 {
    use std::hash::{Hash, Hasher};
    fn into(t: &Term, h: &mut std::collections::hash_map::DefaultHasher) {
        std::mem::discriminant(t).hash(h);
        match t {
            Term::Num(x, _) => x.to_bits().hash(h),
            Term::Sym(s, _) | Term::Str(s, _) | Term::Var(s, _) => s.hash(h),
            Term::Compound(f, a, _) => {
                f.hash(h);
                a.len().hash(h);
                a.iter().for_each(|x| into(x, h));
            }
            Term::List(a, _) => {
                a.len().hash(h);
                a.iter().for_each(|x| into(x, h));
            }
            Term::Arith(op, a, b, _) => {
                format!("{op:?}").hash(h);
                into(a, h);
                into(b, h);
            }
        }
    }
    let mut h = std::collections::hash_map::DefaultHasher::new();
    into(t, &mut h);
    h.finish()
}
