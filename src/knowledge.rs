//! Reads parsed facts into typed knowledge: domain parameters, shapes and episodes (world, commands, goal).
//!
//! Vocabulary (every other top-level clause is kept as general knowledge for the rules):
//!
//! | fact | where | meaning |
//! |---|---|---|
//! | `contact_tolerance(d)` | top level or episode | overlaps up to `d` mm are contact, not interpenetration |
//! | `snug_clearance(c)` | " | hole radius - shaft radius in `[0, c]`: snug (friction) fit |
//! | `loose_clearance(c)` | " | clearance of at least `c`: loose fit, turns freely |
//! | `align_tolerance(offset, degrees)` | " | two axes this close are coaxial |
//! | `gripper_max_opening(w)` | " | widest grasp, mm |
//! | `gripper_finger(length, width, thickness)` | " | each finger's box, mm |
//! | `gripper_tcp(d)` | " | the hotspot lies d mm from the palm along the fingers |
//! | `gripper_palm(width, thickness)` | " | the palm's box across and along the approach |
//! | `gripper_wrist(radius, length)` | " | the wrist (flange) cylinder behind the palm |
//! | `gripper_friction(mu)` | " | the pads' Coulomb friction |
//! | `gripper_min_contact(d)` | " | least extent of each pad's contact, mm |
//! | `gripper_reach(r)` | " (optional) | the hotspot stays within r mm of the world origin |
//! | `gripper_home(POSE)` | " | hotspot pose at the start of an episode |
//! | `table(x_min, x_max, y_min, y_max)` | " | usable table area at z = 0 |
//! | `shape(NAME, SOLID)` | top level | a named solid that the pieces of the same file use (a name the file does not define comes from the other files) |
//! | `piece(NAME, SOLID)` | episode | a piece; SOLID may be a shape's name |
//! | `place(NAME, POSE)` | episode | initial pose of a piece |
//! | `gripper_start(POSE, open or closed)` | episode | overrides `gripper_home` |
//! | `start_holding(PIECE)` | episode | the gripper holds PIECE at the start, on purpose |
//! | `command(N, CMD)` | episode | the N-th command, N = 1, 2, ... in order |
//! | `goal(CONCEPT(ARGS))` | episode | the goal the episode is meant to reach |
//!
//! Solids: `block(dx, dy, dz)` (centred), `cylinder(r, h)` (axis Z, centred),
//! `at(SOLID, POSE)`, `union(S, ...)`, `difference(S, H, ...)`, `named(NAME, SOLID)`.
//!
//! Poses: `pose([x, y, z])` or `pose([x, y, z], ROT, ...)` with `ROT = rot(AXIS, degrees)` and
//! `AXIS = x | y | z | [ax, ay, az]`. Rotations turn about the pose's origin by the right-hand
//! rule, in the order written, each about the fixed parent axes: `pose(p, r1, r2)` has rotation
//! `R2 * R1` (first r1, then r2). The emulator prints poses as one axis-angle `rot`.
//!
//! Commands: `open`, `close`, `move_to(POSE)`, `translate(AXIS, distance)`,
//! `rotate(AXIS, degrees)`; translate and rotate axes are world directions through the hotspot.

use crate::lang::ast::{Atom, Block, Clause, ClauseKind, Item, Module, Span, Term};
use crate::lang::LangError;
use crate::world::*;
use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Largest magnitude accepted for any length or coordinate (mm): beyond it an input is absurd.
pub const MAX_LENGTH: f64 = 100_000.0;

/// One source text with its parsed module.
#[derive(Clone, Debug)]
pub struct Doc {
    pub file: String,
    pub text: Arc<str>,
    pub module: Module,
}

impl Doc {
    /// Parse `text` as the file `file`.
    pub fn parse(file: &str, text: &str) -> Result<Doc, LangError> {
        let module = crate::lang::parse(text, file)?;
        Ok(Doc { file: file.to_string(), text: Arc::from(text), module })
    }

    pub fn error(&self, span: Span, msg: impl Into<String>) -> LangError {
        LangError::meaning(span, msg).in_file(&self.file, &self.text)
    }

    /// The top-level clauses.
    pub fn clauses(&self) -> impl Iterator<Item = &Clause> {
        self.module.items.iter().filter_map(|i| match i {
            Item::Clause(c) => Some(c),
            _ => None,
        })
    }

    /// The episode blocks.
    pub fn episodes(&self) -> impl Iterator<Item = &Block> {
        self.blocks("episode")
    }

    /// The schema blocks.
    pub fn schema_blocks(&self) -> impl Iterator<Item = &Block> {
        self.blocks("schema")
    }

    fn blocks<'a>(&'a self, kind: &'a str) -> impl Iterator<Item = &'a Block> + 'a {
        self.module.items.iter().filter_map(move |i| match i {
            Item::Block(b) if b.kind == kind => Some(b),
            _ => None,
        })
    }
}

/// A clause together with the document it came from, for error messages.
#[derive(Clone, Copy)]
pub struct Src<'a> {
    pub doc: &'a Doc,
    pub clause: &'a Clause,
}

impl<'a> Src<'a> {
    fn err(&self, span: Span, msg: impl Into<String>) -> LangError {
        self.doc.error(span, msg)
    }
}

/// An observed (or planned) episode, ready for the emulator.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    pub name: String,
    pub world: World,
    pub commands: Vec<Command>,
    /// The `command(N, ...)` terms as written, for reports.
    pub command_text: Vec<String>,
    pub goal: Option<Atom>,
    /// (piece, shape): the pieces declared with a shape's name (`piece(C, wheel)`), which
    /// names the concepts learned from them.
    pub shapes: Vec<(String, String)>,
}

/// Predicates an episode block may contain.
const EPISODE_PREDICATES: &[&str] = &[
    "piece",
    "place",
    "gripper_start",
    "command",
    "goal",
    "contact_tolerance",
    "snug_clearance",
    "loose_clearance",
    "align_tolerance",
    "gripper_max_opening",
    "gripper_finger",
    "gripper_tcp",
    "gripper_palm",
    "gripper_wrist",
    "gripper_friction",
    "gripper_min_contact",
    "gripper_reach",
    "gripper_home",
    "start_holding",
    "table",
];

/// Whether a reader of top-level knowledge ([`read_episode`], [`check_shapes`]) looks at the
/// top-level facts of `pred`: the domain parameters and `shape`. The other top-level facts are
/// knowledge for the rules only.
pub fn read_at_top_level(pred: &str) -> bool {
    pred == "shape" || EPISODE_PREDICATES.contains(&pred)
}

/// Checks that do not need an episode: every block is an episode, top-level clauses with a
/// known predicate are well formed, shapes are unique and valid.
pub fn check_doc(doc: &Doc) -> Result<(), LangError> {
    for item in &doc.module.items {
        match item {
            Item::Block(b) if b.kind != "episode" && b.kind != "schema" => {
                return Err(doc.error(b.span, format!("unknown block kind `{}`; expected `episode NAME {{ ... }}` or `schema NAME {{ ... }}`", b.kind)))
            }
            Item::Query(q) => {
                return Err(doc.error(q.span, "a query `?- ...` belongs in a query file (robbie query FILE), not in loaded knowledge"))
            }
            _ => {}
        }
    }
    Ok(())
}

/// Read one episode from the global knowledge clauses and the episode's own clauses.
pub fn read_episode(name: &str, globals: &[Src<'_>], own: &[Src<'_>]) -> Result<Episode, LangError> {
    for s in own {
        let c = s.clause;
        if c.kind != ClauseKind::Fact {
            return Err(s.err(c.span, "rules and definitions belong at the top level, not inside an episode"));
        }
        if !EPISODE_PREDICATES.contains(&c.head.pred.as_str()) {
            return Err(s.err(
                c.head.span,
                format!(
                    "unknown episode fact `{}`; expected one of: {}",
                    c.head.pred,
                    EPISODE_PREDICATES.join(", ")
                ),
            ));
        }
    }
    // Episode-level parameters override top-level ones.
    let all: Vec<Src<'_>> = globals.iter().chain(own.iter()).copied().collect();
    let params = Params::read(&all, own)?;

    let shapes = read_shapes(globals, own.first().map(|s| s.doc))?;
    let mut pieces: Vec<PieceDef> = Vec::new();
    let mut piece_src: Vec<Src<'_>> = Vec::new();
    let mut piece_shapes: Vec<(String, String)> = Vec::new();
    for s in own.iter().filter(|s| s.clause.head.pred == "piece") {
        let args = args_n(s, 2, "piece(NAME, SOLID)")?;
        let pname = sym(s, &args[0], "a piece name")?;
        if pname == "table" || pname == "none" {
            return Err(s.err(args[0].span(), format!("`{pname}` is reserved and cannot name a piece")));
        }
        if let Some(i) = pieces.iter().position(|p| p.name == pname) {
            let (l, c) = crate::lang::line_col(&piece_src[i].doc.text, piece_src[i].clause.span.start);
            return Err(s.err(args[0].span(), format!("duplicate piece name `{pname}` (first defined at line {l}, column {c})")));
        }
        let solid = read_solid(s, &args[1], &shapes, 0)?;
        if let Term::Sym(shape, _) = &args[1] {
            piece_shapes.push((pname.to_string(), shape.clone()));
        }
        pieces.push(PieceDef { name: pname.to_string(), solid });
        piece_src.push(*s);
    }
    let mut placements: Vec<Option<Pose>> = vec![None; pieces.len()];
    for s in own.iter().filter(|s| s.clause.head.pred == "place") {
        let args = args_n(s, 2, "place(PIECE, POSE)")?;
        let pname = sym(s, &args[0], "a piece name")?;
        let Some(i) = pieces.iter().position(|p| p.name == pname) else {
            return Err(s.err(args[0].span(), format!("unknown piece `{pname}`; declare it with piece({pname}, SOLID) first")));
        };
        if placements[i].is_some() {
            return Err(s.err(s.clause.span, format!("piece `{pname}` is placed twice")));
        }
        placements[i] = Some(read_pose(s, &args[1])?);
    }
    let mut placed = Vec::new();
    for (i, p) in placements.into_iter().enumerate() {
        match p {
            Some(p) => placed.push(p),
            None => {
                let s = piece_src[i];
                return Err(s.err(s.clause.span, format!("piece `{}` has no place(..) fact giving its initial pose", pieces[i].name)));
            }
        }
    }

    let mut start = GripperStart { hotspot: params.home, open: true, holding: None };
    let mut seen_start = false;
    for s in own.iter().filter(|s| s.clause.head.pred == "gripper_start") {
        if seen_start {
            return Err(s.err(s.clause.span, "gripper_start is given twice"));
        }
        seen_start = true;
        let args = args_n(s, 2, "gripper_start(POSE, open|closed)")?;
        start.hotspot = read_pose(s, &args[0])?;
        start.open = match sym(s, &args[1], "`open` or `closed`")? {
            "open" => true,
            "closed" => false,
            other => return Err(s.err(args[1].span(), format!("expected `open` or `closed`, found `{other}`"))),
        };
    }

    for s in own.iter().filter(|s| s.clause.head.pred == "start_holding") {
        let args = args_n(s, 1, "start_holding(PIECE)")?;
        let pname = sym(s, &args[0], "a piece name")?;
        let Some(i) = pieces.iter().position(|p| p.name == pname) else {
            return Err(s.err(args[0].span(), format!("unknown piece `{pname}`; declare it with piece({pname}, SOLID) first")));
        };
        if start.holding.is_some() {
            return Err(s.err(s.clause.span, "start_holding is given twice"));
        }
        if start.open {
            return Err(s.err(s.clause.span, "start_holding needs a closed gripper: add gripper_start(POSE, closed)"));
        }
        start.holding = Some(PieceId(i as u32));
    }

    let mut cmds: Vec<(u32, Command, String, Src<'_>)> = Vec::new();
    for s in own.iter().filter(|s| s.clause.head.pred == "command") {
        let args = args_n(s, 2, "command(N, COMMAND)")?;
        let n = num(s, &args[0], "a command number")?;
        if n < 1.0 || n.fract() != 0.0 || n > 1e6 {
            return Err(s.err(args[0].span(), format!("expected a command number 1, 2, 3, ..., found {}", show(n))));
        }
        let cmd = read_command(s, &args[1])?;
        cmds.push((n as u32, cmd, args[1].to_string(), *s));
    }
    for (k, (n, _, _, s)) in cmds.iter().enumerate() {
        let want = k as u32 + 1;
        if *n != want {
            return Err(s.err(
                s.clause.head.args[0].span(),
                format!("expected command number {want} here (commands are numbered 1, 2, 3, ... in order), found {}", n),
            ));
        }
    }

    let mut goal = None;
    for s in own.iter().filter(|s| s.clause.head.pred == "goal") {
        if goal.is_some() {
            return Err(s.err(s.clause.span, "an episode has one goal; this is a second"));
        }
        let args = args_n(s, 1, "goal(CONCEPT(PIECE, ...))")?;
        let atom = match &args[0] {
            Term::Compound(f, a, sp) => Atom { pred: f.clone(), args: a.clone(), span: *sp },
            Term::Sym(f, sp) => Atom { pred: f.clone(), args: Vec::new(), span: *sp },
            other => return Err(s.err(other.span(), format!("expected a goal such as `Concept(A, C)`, found {}", other.describe()))),
        };
        for a in &atom.args {
            if let Term::Sym(p, sp) = a {
                if !pieces.iter().any(|q| &q.name == p) {
                    return Err(s.err(*sp, format!("the goal names `{p}`, which is not a piece of this episode")));
                }
            }
        }
        // a goal concept defined (`:=`) only with another number of arguments can never hold
        let defs: Vec<&Src<'_>> = globals.iter().filter(|g| g.clause.kind == ClauseKind::Definition && g.clause.head.pred == atom.pred).collect();
        if let Some(d) = defs.first().filter(|_| !defs.iter().any(|d| d.clause.head.args.len() == atom.args.len())) {
            let (l, c) = crate::lang::line_col(&d.doc.text, d.clause.span.start);
            return Err(s.err(
                atom.span,
                format!(
                    "the goal has {} argument(s), but `{}` is defined with {} ({} at line {l}, column {c}: {})",
                    atom.args.len(),
                    atom.pred,
                    d.clause.head.args.len(),
                    d.doc.file,
                    d.clause.head
                ),
            ));
        }
        goal = Some(atom);
    }

    let world = World {
        pieces,
        placements: placed,
        gripper: params.gripper,
        start,
        tolerances: params.tolerances,
        table: params.table,
    };
    Ok(Episode {
        name: name.to_string(),
        world,
        commands: cmds.iter().map(|c| c.1.clone()).collect(),
        command_text: cmds.iter().map(|c| c.2.clone()).collect(),
        goal,
        shapes: piece_shapes,
    })
}

struct Params {
    tolerances: Tolerances,
    gripper: GripperSpec,
    home: Pose,
    table: Table,
}

impl Params {
    /// Single-valued parameters: the last value in `all` wins, but two different values at
    /// the same level (both global, or both in the episode) are an error.
    fn read(all: &[Src<'_>], own: &[Src<'_>]) -> Result<Params, LangError> {
        fn find<'a>(all: &[Src<'a>], own: &[Src<'a>], pred: &str) -> Result<Option<Src<'a>>, LangError> {
            let pick = |set: &[Src<'a>]| -> Result<Option<Src<'a>>, LangError> {
                let mut found: Option<Src<'a>> = None;
                for s in set.iter().filter(|s| s.clause.head.pred == pred && s.clause.kind == ClauseKind::Fact) {
                    if let Some(f) = found {
                        if f.clause != s.clause {
                            return Err(s.err(
                                s.clause.span,
                                format!("conflicting values for {pred}: `{}` here and `{}` {}", s.clause, f.clause, where_from(&f)),
                            ));
                        }
                    }
                    found = Some(*s);
                }
                Ok(found)
            };
            let own_pick = pick(own)?;
            if own_pick.is_some() {
                return Ok(own_pick);
            }
            // the predicate first: `own` holds every command, so testing membership for each
            // clause of `all` would make reading an episode quadratic in its length
            let globals: Vec<Src<'a>> = all
                .iter()
                .filter(|s| s.clause.head.pred == pred && !own.iter().any(|o| std::ptr::eq(o.clause, s.clause)))
                .copied()
                .collect();
            pick(&globals)
        }
        let missing = |pred: &str, form: &str| -> LangError {
            LangError::meaning(Span::default(), format!("no {pred} fact is known; add `{form}` to the domain knowledge (for example facts/domain.robbie)"))
        };
        let one_num = |pred: &str, form: &str| -> Result<f64, LangError> {
            let s = find(all, own, pred)?.ok_or_else(|| missing(pred, form))?;
            let a = args_n(&s, 1, form)?;
            let x = num(&s, &a[0], "a number")?;
            if x < 0.0 || x > MAX_LENGTH {
                return Err(s.err(a[0].span(), format!("expected a length between 0 and {MAX_LENGTH} mm, found {}", show(x))));
            }
            Ok(x)
        };
        let contact = one_num("contact_tolerance", "contact_tolerance(0.01)")?;
        let snug = one_num("snug_clearance", "snug_clearance(0.5)")?;
        let loose = one_num("loose_clearance", "loose_clearance(1)")?;
        if loose < snug {
            let s = find(all, own, "loose_clearance")?.ok_or_else(|| missing("loose_clearance", ""))?;
            return Err(s.err(s.clause.span, format!("loose_clearance ({loose}) must be at least snug_clearance ({snug})")));
        }
        let max_opening = one_num("gripper_max_opening", "gripper_max_opening(100)")?;
        let nums = |pred: &str, form: &str, n: usize| -> Result<Vec<f64>, LangError> {
            let s = find(all, own, pred)?.ok_or_else(|| missing(pred, form))?;
            let a = args_n(&s, n, form)?;
            a.iter()
                .map(|t| {
                    let x = num(&s, t, "a number")?;
                    if x <= 0.0 || x > MAX_LENGTH {
                        return Err(s.err(t.span(), format!("expected a positive length up to {MAX_LENGTH} mm, found {}", show(x))));
                    }
                    Ok(x)
                })
                .collect()
        };
        let finger = nums("gripper_finger", "gripper_finger(50, 20, 10)", 3)?;
        let tcp = nums("gripper_tcp", "gripper_tcp(45)", 1)?[0];
        if tcp > finger[0] {
            let s = find(all, own, "gripper_tcp")?.ok_or_else(|| missing("gripper_tcp", ""))?;
            return Err(s.err(s.clause.span, format!("gripper_tcp ({tcp}) must be at most the finger length ({})", finger[0])));
        }
        let palm = nums("gripper_palm", "gripper_palm(30, 20)", 2)?;
        let wrist = nums("gripper_wrist", "gripper_wrist(15, 60)", 2)?;
        let friction = nums("gripper_friction", "gripper_friction(0.5)", 1)?[0];
        let min_contact = nums("gripper_min_contact", "gripper_min_contact(5)", 1)?[0];
        let reach = match find(all, own, "gripper_reach")? {
            Some(_) => Some(nums("gripper_reach", "gripper_reach(600)", 1)?[0]),
            None => None,
        };
        let gripper = GripperSpec {
            max_opening,
            finger: FingerSpec { length: finger[0], width: finger[1], thickness: finger[2] },
            tcp,
            palm_width: palm[0],
            palm_thickness: palm[1],
            wrist_radius: wrist[0],
            wrist_length: wrist[1],
            friction,
            min_contact,
            reach,
        };
        let (align_offset, align_angle_deg) = {
            let s = find(all, own, "align_tolerance")?.ok_or_else(|| missing("align_tolerance", "align_tolerance(0.1, 0.5)"))?;
            let a = args_n(&s, 2, "align_tolerance(OFFSET_MM, ANGLE_DEGREES)")?;
            let o = num(&s, &a[0], "an offset in mm")?;
            let g = num(&s, &a[1], "an angle in degrees")?;
            if !(0.0..=MAX_LENGTH).contains(&o) || !(0.0..=90.0).contains(&g) {
                return Err(s.err(s.clause.span, "expected an offset of 0 or more mm and an angle between 0 and 90 degrees"));
            }
            (o, g)
        };
        let home = {
            let s = find(all, own, "gripper_home")?.ok_or_else(|| missing("gripper_home", "gripper_home(pose([0, 0, 400], rot(x, 180)))"))?;
            let a = args_n(&s, 1, "gripper_home(POSE)")?;
            read_pose(&s, &a[0])?
        };
        let table = {
            let s = find(all, own, "table")?.ok_or_else(|| missing("table", "table(-300, 300, -300, 300)"))?;
            let a = args_n(&s, 4, "table(X_MIN, X_MAX, Y_MIN, Y_MAX)")?;
            let v: Vec<f64> = a.iter().map(|t| coord(&s, t)).collect::<Result<_, _>>()?;
            if v[0] >= v[1] || v[2] >= v[3] {
                return Err(s.err(s.clause.span, "expected table(X_MIN, X_MAX, Y_MIN, Y_MAX) with X_MIN < X_MAX and Y_MIN < Y_MAX"));
            }
            Table { x_min: v[0], x_max: v[1], y_min: v[2], y_max: v[3] }
        };
        Ok(Params {
            tolerances: Tolerances { contact, snug_clearance: snug, loose_clearance: loose, align_offset, align_angle_deg },
            gripper,
            home,
            table,
        })
    }
}

/// A shape name as an episode sees it: one definition, or two that disagree (from two other
/// files) and so cannot be used without its own.
#[derive(Clone, Copy)]
enum ShapeDef<'a> {
    One(Src<'a>, &'a Term),
    Ambiguous(Src<'a>, Src<'a>),
}

/// Shapes are the file's: the `shape(NAME, SOLID)` facts of `scope` (the document of the
/// episode that uses them) come first, those of the other documents serve the names `scope`
/// does not define. Unread (they are read where used). Two different definitions in `scope`
/// are an error; two different ones elsewhere make the name [`ShapeDef::Ambiguous`].
fn read_shapes<'a>(globals: &[Src<'a>], scope: Option<&Doc>) -> Result<BTreeMap<String, ShapeDef<'a>>, LangError> {
    let mut shapes: BTreeMap<String, ShapeDef<'a>> = BTreeMap::new();
    let in_scope = |s: &Src<'_>| scope.is_some_and(|d| std::ptr::eq(s.doc, d));
    // the scope's own definitions first, so that they take the name whatever the order
    let (own, other): (Vec<&Src<'a>>, Vec<&Src<'a>>) = globals.iter().filter(|s| s.clause.head.pred == "shape").partition(|s| in_scope(s));
    for (mine, s) in own.into_iter().map(|s| (true, s)).chain(other.into_iter().map(|s| (false, s))) {
        let args = args_n(s, 2, "shape(NAME, SOLID)")?;
        let name = sym(s, &args[0], "a shape name")?;
        let def = ShapeDef::One(*s, &s.clause.head.args[1]);
        match shapes.get(name).copied() {
            None => {
                shapes.insert(name.to_string(), def);
            }
            Some(ShapeDef::One(first, t)) if t != &args[1] => {
                if mine {
                    let (l, c) = crate::lang::line_col(&first.doc.text, first.clause.span.start);
                    return Err(s.err(args[0].span(), format!("shape `{name}` is defined twice, differently (first in {} at line {l}, column {c})", first.doc.file)));
                }
                if !in_scope(&first) {
                    shapes.insert(name.to_string(), ShapeDef::Ambiguous(first, *s));
                }
            }
            Some(_) => {}
        }
    }
    Ok(shapes)
}

/// The comment line the stored knowledge's text gives each chunk: `# from FILE`, the file its
/// clauses were loaded from (errors name it beside the line in the stored text).
pub const FROM_MARK: &str = "# from ";

/// Where a shape definition was written: its document, line and column, and for the stored
/// knowledge the file it was loaded from (the `# from FILE` line its chunk starts with).
fn origin(s: &Src<'_>) -> String {
    let (l, c) = crate::lang::line_col(&s.doc.text, s.clause.span.start);
    let from = s.doc.text[..s.clause.span.start.min(s.doc.text.len())]
        .rfind(FROM_MARK)
        .and_then(|i| s.doc.text[i + FROM_MARK.len()..].lines().next())
        .map(|f| format!(" (loaded from {f})"))
        .unwrap_or_default();
    format!("{} at line {l}, column {c}{from}", s.doc.file)
}

/// Check the shapes `scope` defines, each read as its episodes would read it (used at load
/// time).
pub fn check_shapes(globals: &[Src<'_>], scope: &Doc) -> Result<(), LangError> {
    let shapes = read_shapes(globals, Some(scope))?;
    for def in shapes.values() {
        if let ShapeDef::One(s, t) = def {
            if std::ptr::eq(s.doc, scope) {
                read_solid(s, t, &shapes, 0)?;
            }
        }
    }
    Ok(())
}

fn read_solid(s: &Src<'_>, t: &Term, shapes: &BTreeMap<String, ShapeDef<'_>>, depth: usize) -> Result<Solid, LangError> {
    if depth > 64 {
        return Err(s.err(t.span(), "solid nested too deeply (or a shape refers to itself)"));
    }
    let form = "a solid: block(DX, DY, DZ), cylinder(R, H), prism(N, R, H), at(SOLID, POSE), union(S, ...), difference(S, H, ...), named(NAME, SOLID) or a shape name";
    match t {
        Term::Sym(name, sp) => match shapes.get(name) {
            Some(ShapeDef::One(ss, st)) => read_solid(ss, st, shapes, depth + 1),
            Some(ShapeDef::Ambiguous(a, b)) => Err(s.err(
                *sp,
                format!("shape `{name}` is defined differently in {} and in {}; define it in this file to say which", origin(a), origin(b)),
            )),
            None => Err(s.err(*sp, format!("unknown shape `{name}`{}; expected {form}", crate::did_you_mean(name, shapes.keys().map(String::as_str))))),
        },
        Term::Compound(f, args, sp) => match f.as_str() {
            "block" => {
                expect_len(s, args, 3, *sp, "block(DX, DY, DZ)")?;
                let v: Vec<f64> = args.iter().map(|a| length(s, a)).collect::<Result<_, _>>()?;
                Ok(Solid::Primitive { prim: Primitive::Block { size: Vector3::new(v[0], v[1], v[2]) }, name: None })
            }
            "cylinder" => {
                expect_len(s, args, 2, *sp, "cylinder(RADIUS, HEIGHT)")?;
                let r = length(s, &args[0])?;
                let h = length(s, &args[1])?;
                Ok(Solid::Primitive { prim: Primitive::Cylinder { radius: r, height: h }, name: None })
            }
            "prism" => {
                expect_len(s, args, 3, *sp, "prism(SIDES, RADIUS, HEIGHT)")?;
                let n = num(s, &args[0], "a number of sides")?;
                let max = crate::world::MAX_PRISM_SIDES;
                if n.fract() != 0.0 || n < 3.0 || n > f64::from(max) {
                    return Err(s.err(args[0].span(), format!("expected a whole number of sides from 3 to {max}, found {}", show(n))));
                }
                let r = length(s, &args[1])?;
                let h = length(s, &args[2])?;
                Ok(Solid::Primitive { prim: Primitive::Prism { sides: n as u32, radius: r, height: h }, name: None })
            }
            "at" => {
                expect_len(s, args, 2, *sp, "at(SOLID, POSE)")?;
                let inner = read_solid(s, &args[0], shapes, depth + 1)?;
                let pose = read_pose(s, &args[1])?;
                Ok(Solid::Placed { solid: Box::new(inner), pose })
            }
            "union" => {
                let parts = args.iter().map(|a| read_solid(s, a, shapes, depth + 1)).collect::<Result<_, _>>()?;
                Ok(Solid::Union(parts))
            }
            "difference" => {
                if args.len() < 2 {
                    return Err(s.err(*sp, "expected difference(SOLID, HOLE, ...) with at least one hole"));
                }
                let base = read_solid(s, &args[0], shapes, depth + 1)?;
                let minus = args[1..].iter().map(|a| read_solid(s, a, shapes, depth + 1)).collect::<Result<_, _>>()?;
                Ok(Solid::Difference { base: Box::new(base), minus })
            }
            "named" => {
                expect_len(s, args, 2, *sp, "named(NAME, SOLID)")?;
                let n = sym(s, &args[0], "a feature name")?;
                let inner = read_solid(s, &args[1], shapes, depth + 1)?;
                name_primitive(inner, n).ok_or_else(|| s.err(args[1].span(), "named(NAME, SOLID) names one primitive: its SOLID must be a block or cylinder, possibly inside at(..)"))
            }
            other => Err(s.err(*sp, format!("unknown solid `{other}`; expected {form}"))),
        },
        other => Err(s.err(other.span(), format!("expected {form}, found {}", other.describe()))),
    }
}

fn name_primitive(s: Solid, n: &str) -> Option<Solid> {
    match s {
        Solid::Primitive { prim, .. } => Some(Solid::Primitive { prim, name: Some(n.to_string()) }),
        Solid::Placed { solid, pose } => Some(Solid::Placed { solid: Box::new(name_primitive(*solid, n)?), pose }),
        _ => None,
    }
}

/// Read a pose term (see the module doc).
pub fn read_pose(s: &Src<'_>, t: &Term) -> Result<Pose, LangError> {
    let form = "a pose: pose([X, Y, Z]) or pose([X, Y, Z], rot(AXIS, DEGREES), ...)";
    let Term::Compound(f, args, sp) = t else {
        return Err(s.err(t.span(), format!("expected {form}, found {}", t.describe())));
    };
    if f != "pose" || args.is_empty() {
        return Err(s.err(*sp, format!("expected {form}, found `{f}(..)`")));
    }
    let p = vec3(s, &args[0], false)?;
    let mut rot = UnitQuaternion::identity();
    for r in &args[1..] {
        let (axis, deg) = match r {
            Term::Compound(g, ra, rsp) if g == "rot" => {
                expect_len(s, ra, 2, *rsp, "rot(AXIS, DEGREES)")?;
                (axis(s, &ra[0])?, angle(s, &ra[1])?)
            }
            other => return Err(s.err(other.span(), format!("expected a rotation rot(AXIS, DEGREES), found {}", other.describe()))),
        };
        rot = UnitQuaternion::from_axis_angle(&axis, deg.to_radians()) * rot;
    }
    Ok(Pose::from_parts(Translation3::from(p), rot))
}

fn read_command(s: &Src<'_>, t: &Term) -> Result<Command, LangError> {
    let form = "a command: open, close, move_to(POSE), translate(AXIS, DISTANCE) or rotate(AXIS, DEGREES)";
    match t {
        Term::Sym(w, sp) => match w.as_str() {
            "open" => Ok(Command::Open),
            "close" => Ok(Command::Close),
            other => Err(s.err(*sp, format!("unknown command `{other}`; expected {form}"))),
        },
        Term::Compound(f, args, sp) => match f.as_str() {
            "move_to" => {
                expect_len(s, args, 1, *sp, "move_to(POSE)")?;
                Ok(Command::MoveTo(read_pose(s, &args[0])?))
            }
            "translate" => {
                expect_len(s, args, 2, *sp, "translate(AXIS, DISTANCE)")?;
                let dir = axis(s, &args[0])?;
                let d = num(s, &args[1], "a distance in mm")?;
                if d.abs() > MAX_LENGTH {
                    return Err(s.err(args[1].span(), format!("expected a distance of at most {MAX_LENGTH} mm, found {}", show(d))));
                }
                if d < 0.0 {
                    return Err(s.err(
                        args[1].span(),
                        format!("expected a distance of 0 or more mm, found {}; to move the other way, negate the axis (translate([0, 0, -1], 40) goes down)", show(d)),
                    ));
                }
                Ok(Command::Translate { dir, distance: d })
            }
            "rotate" => {
                expect_len(s, args, 2, *sp, "rotate(AXIS, DEGREES)")?;
                Ok(Command::Rotate { axis: axis(s, &args[0])?, degrees: angle(s, &args[1])? })
            }
            "open" | "close" => Err(s.err(*sp, format!("`{f}` takes no arguments: write `{f}`"))),
            other => Err(s.err(*sp, format!("unknown command `{other}`; expected {form}"))),
        },
        other => Err(s.err(other.span(), format!("expected {form}, found {}", other.describe()))),
    }
}

fn axis(s: &Src<'_>, t: &Term) -> Result<Unit<Vector3<f64>>, LangError> {
    match t {
        Term::Sym(w, sp) => match w.as_str() {
            "x" => Ok(Vector3::x_axis()),
            "y" => Ok(Vector3::y_axis()),
            "z" => Ok(Vector3::z_axis()),
            other => Err(s.err(*sp, format!("expected an axis x, y, z or [AX, AY, AZ], found `{other}`"))),
        },
        Term::List(..) => {
            let v = vec3(s, t, false)?;
            if v.norm() < 1e-9 {
                return Err(s.err(t.span(), "expected a non-zero axis vector"));
            }
            Ok(Unit::new_normalize(v))
        }
        other => Err(s.err(other.span(), format!("expected an axis x, y, z or [AX, AY, AZ], found {}", other.describe()))),
    }
}

fn vec3(s: &Src<'_>, t: &Term, _positive: bool) -> Result<Vector3<f64>, LangError> {
    match t {
        Term::List(items, sp) => {
            if items.len() != 3 {
                return Err(s.err(*sp, format!("expected a vector [X, Y, Z] of 3 numbers, found {} items", items.len())));
            }
            let v: Vec<f64> = items.iter().map(|i| coord(s, i)).collect::<Result<_, _>>()?;
            Ok(Vector3::new(v[0], v[1], v[2]))
        }
        other => Err(s.err(other.span(), format!("expected a vector [X, Y, Z], found {}", other.describe()))),
    }
}

fn coord(s: &Src<'_>, t: &Term) -> Result<f64, LangError> {
    let x = num(s, t, "a coordinate in mm")?;
    if x.abs() > MAX_LENGTH {
        return Err(s.err(t.span(), format!("expected a coordinate within ±{MAX_LENGTH} mm, found {}", show(x))));
    }
    Ok(x)
}

fn length(s: &Src<'_>, t: &Term) -> Result<f64, LangError> {
    let x = num(s, t, "a length in mm")?;
    if x <= 0.0 || x > MAX_LENGTH {
        return Err(s.err(t.span(), format!("expected a length greater than 0 and at most {MAX_LENGTH} mm, found {}", show(x))));
    }
    Ok(x)
}

fn angle(s: &Src<'_>, t: &Term) -> Result<f64, LangError> {
    let x = num(s, t, "an angle in degrees")?;
    if x.abs() > 3600.0 {
        return Err(s.err(t.span(), format!("expected an angle within ±3600 degrees, found {}", show(x))));
    }
    Ok(x)
}

fn num(s: &Src<'_>, t: &Term, what: &str) -> Result<f64, LangError> {
    match t {
        Term::Num(x, _) => Ok(*x),
        other => Err(s.err(other.span(), format!("expected {what}, found {}", other.describe()))),
    }
}

fn sym<'t>(s: &Src<'_>, t: &'t Term, what: &str) -> Result<&'t str, LangError> {
    match t {
        Term::Sym(x, _) => Ok(x),
        other => Err(s.err(other.span(), format!("expected {what}, found {}", other.describe()))),
    }
}

fn args_n<'a>(s: &Src<'a>, n: usize, form: &str) -> Result<&'a [Term], LangError> {
    let a = &s.clause.head.args;
    if a.len() != n {
        return Err(s.err(s.clause.head.span, format!("expected {form} with {n} argument(s), found {}", a.len())));
    }
    Ok(a)
}

fn expect_len(s: &Src<'_>, args: &[Term], n: usize, sp: Span, form: &str) -> Result<(), LangError> {
    if args.len() != n {
        return Err(s.err(sp, format!("expected {form} with {n} argument(s), found {}", args.len())));
    }
    Ok(())
}

/// A number for messages: plain when moderate, scientific when huge or tiny.
fn show(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        crate::lang::fmt_num(x)
    }
}

/// "in FILE at line L, column C", or "already in the store" for stored knowledge.
fn where_from(s: &Src<'_>) -> String {
    if s.doc.file.starts_with("store:") {
        "already in the store".to_string()
    } else {
        let (l, c) = crate::lang::line_col(&s.doc.text, s.clause.span.start);
        format!("in {} at line {l}, column {c}", s.doc.file)
    }
}
