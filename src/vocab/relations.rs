//! The relation signatures, in one table: every state relation the emulator reports, every base and static relation the analyzer gives the rules, and the causality relations the schemata build on.
//!
//! Each relation is documented by its signature (`holding(t, piece)`: ...). The emulator's
//! state facts (`emulator::facts`), the analyzer's base facts (`explain::base`), the learner
//! (which arguments are steps, which are pieces, features or numbers) and the planner's role
//! binding all read this table; the name constants below are the only spelling of each name
//! in Rust. A test checks that every relation here is documented and that the analyzer's
//! facts use no relation outside it.

/// What a relation is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RelKind {
    /// An emulator state fact, `rel(t, ...)` after command t; the rules see it as the fluent
    /// `rel(...)` inside `holds(t, rel(...))`.
    State,
    /// The analyzer's timeline: steps, their order, the commands' kinds.
    Timeline,
    /// A fact of the pieces that does not change during an episode (features, fits).
    Static,
    /// Causality over the states, derived by the rules of `facts/schemata/causality.robbie`
    /// (`holds` is given; `fl`, `became`, `since` are derived).
    Causal,
    /// A measure of one state's geometry that the analyzer and the planner give the rules
    /// beside its `holds` facts (`gap`), for the fluents `causality.robbie` derives from it.
    Geometry,
}

/// What an argument position holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arg {
    /// A step: 0 (the initial state) or a command's index.
    Step,
    /// A piece's name.
    Piece,
    /// A piece's name or `table`.
    Support,
    /// A feature (hole, shaft) or flat surface of a piece.
    Feature,
    /// A number (mm or degrees).
    Number,
    /// A pose term `pose([x, y, z], rot([ax, ay, az], deg))`.
    Pose,
    /// A fluent: a state fact without its step.
    Fluent,
    /// One of a fixed set of words (`snug`, `up`, `hard`, a command kind).
    Word,
}

/// One relation: its name, its arguments, its kind and its signature's documentation.
#[derive(Clone, Copy, Debug)]
pub struct Relation {
    pub name: &'static str,
    pub args: &'static [Arg],
    pub kind: RelKind,
    pub doc: &'static str,
}

use Arg::*;
use RelKind::*;

// State relations (the emulator's facts).
pub const POSE: &str = "pose";
pub const HOTSPOT: &str = "hotspot";
pub const GRIPPER: &str = "gripper";
pub const HOLDING: &str = "holding";
pub const EMPTY: &str = "empty";
pub const ON: &str = "on";
pub const UPRIGHT: &str = "upright";
pub const FACING: &str = "facing";
pub const COAXIAL: &str = "coaxial";
pub const FIT: &str = "fit";
pub const INSERTED: &str = "inserted";
pub const TRAVEL: &str = "travel";
// The analyzer's timeline.
pub const STEP: &str = "step";
pub const NEXT: &str = "next";
pub const LAST: &str = "last";
pub const COMMAND: &str = "command";
// Static relations of the pieces.
pub const PIECE: &str = "piece";
pub const HOLE: &str = "hole";
pub const HOLE_KIND: &str = "hole_kind";
pub const SHAFT: &str = "shaft";
pub const SHAFT_FIT: &str = "shaft_fit";
pub const SHAFT_LENGTH: &str = "shaft_length";
pub const SHAFT_RADIUS: &str = "shaft_radius";
pub const HOLE_DEPTH: &str = "hole_depth";
pub const HOLE_RADIUS: &str = "hole_radius";
pub const HOLE_SHAPE: &str = "hole_shape";
pub const SHAFT_SHAPE: &str = "shaft_shape";
pub const SHAFT_STOP: &str = "shaft_stop";
pub const GRASPABLE: &str = "graspable";
pub const REACH: &str = "reach";
// Geometry of a state.
pub const GAP: &str = "gap";
// Causality.
pub const HOLDS: &str = "holds";
pub const FL: &str = "fl";
pub const BECAME: &str = "became";
pub const SINCE: &str = "since";

/// Every relation robbie's Rust code produces or reads by name.
pub const RELATIONS: &[Relation] = &[
    Relation { name: POSE, args: &[Step, Piece, Pose], kind: State, doc: "pose(t, piece, POSE): piece's pose in the world after command t" },
    Relation { name: HOTSPOT, args: &[Step, Pose], kind: State, doc: "hotspot(t, POSE): the gripper hotspot's pose after command t" },
    Relation { name: GRIPPER, args: &[Step, Word], kind: State, doc: "gripper(t, open|closed): the fingers' state after command t" },
    Relation { name: HOLDING, args: &[Step, Piece], kind: State, doc: "holding(t, piece): the gripper holds piece after command t" },
    Relation { name: EMPTY, args: &[Step], kind: State, doc: "empty(t): the gripper holds nothing after command t" },
    Relation {
        name: ON,
        args: &[Step, Piece, Support],
        kind: State,
        doc: "on(t, piece, support): unheld piece rests on support (a piece name or `table`) after command t",
    },
    Relation {
        name: UPRIGHT,
        args: &[Step, Piece],
        kind: State,
        doc: "upright(t, piece): piece's own Z axis is within the align angle of world +Z after command t",
    },
    Relation {
        name: FACING,
        args: &[Step, Piece, Feature, Word],
        kind: State,
        doc: "facing(t, piece, feature_or_surface, up|down): a flat surface's outward normal, a hole's opening (both openings of a bore) or a shaft's tip (both ends of a two-ended shaft) points within the align angle of world +Z (up) or -Z (down) after command t",
    },
    Relation {
        name: COAXIAL,
        args: &[Step, Piece, Feature, Piece, Feature],
        kind: State,
        doc: "coaxial(t, p, feature, q, feature2): a hole or shaft of p and one of q (p != q) share an axis within the align tolerances after command t (listed in both orders)",
    },
    Relation {
        name: FIT,
        args: &[Step, Piece, Feature, Piece, Feature, Word],
        kind: State,
        doc: "fit(t, p, shaft, q, hole, snug|loose|uncertain|too_big): how shaft of p fits hole of q (p != q), for every such pair",
    },
    Relation {
        name: INSERTED,
        args: &[Step, Piece, Feature, Piece, Feature, Number],
        kind: State,
        doc: "inserted(t, p, shaft, q, hole, depth): shaft of p lies coaxially in hole of q over an axial length `depth` after command t",
    },
    Relation {
        name: TRAVEL,
        args: &[Step, Piece, Feature, Piece, Feature, Number, Word, Number, Word],
        kind: State,
        doc: "travel(t, p, hole, q, shaft, lo, lo_kind, hi, hi_kind): p, whose hole surrounds q's shaft, can slide along the shaft from lo to hi (mm, from the shaft's tip toward its root, lo <= 0 <= hi); kinds are `hard` (a physical stop) or `soft` (the hole leaves the shaft)",
    },
    Relation { name: STEP, args: &[Step], kind: Timeline, doc: "step(t): t is 0 (the initial state) or the index of a command" },
    Relation { name: NEXT, args: &[Step, Step], kind: Timeline, doc: "next(t, t2): t2 = t + 1, both steps" },
    Relation { name: LAST, args: &[Step], kind: Timeline, doc: "last(n): n is the episode's last step" },
    Relation {
        name: COMMAND,
        args: &[Step, Word],
        kind: Timeline,
        doc: "command(t, kind): command t is of kind open, close, move_to, translate or rotate",
    },
    Relation { name: PIECE, args: &[Piece], kind: Static, doc: "piece(p): p is a piece of the episode" },
    Relation { name: HOLE, args: &[Piece, Feature], kind: Static, doc: "hole(p, h): p has a hole (socket or bore) named h" },
    Relation { name: HOLE_KIND, args: &[Piece, Feature, Word], kind: Static, doc: "hole_kind(p, h, socket|bore): the kind of hole h of p" },
    Relation {
        name: SHAFT,
        args: &[Piece, Feature],
        kind: Static,
        doc: "shaft(p, s): p has a cylinder s, or a block or prism s standing out of the piece along its own Z (at least as long as it is wide), that can serve as a shaft",
    },
    Relation {
        name: SHAFT_FIT,
        args: &[Piece, Feature, Piece, Feature, Word],
        kind: Static,
        doc: "shaft_fit(p, s, q, h, snug|loose|uncertain|too_big): how shaft s of p fits hole h of q (p != q), by the clearance turned as best it can be (a round hole against the shaft's circumscribed radius, a polygonal hole against a round shaft's radius, polygonal in polygonal lined up at the best turn about the axis)",
    },
    Relation { name: SHAFT_LENGTH, args: &[Piece, Feature, Number], kind: Static, doc: "shaft_length(p, s, l): shaft s of p is l mm long" },
    Relation {
        name: SHAFT_RADIUS,
        args: &[Piece, Feature, Number],
        kind: Static,
        doc: "shaft_radius(p, s, r): shaft s of p has circumscribed radius r mm (a round shaft's radius; the smallest round hole it enters)",
    },
    Relation { name: HOLE_DEPTH, args: &[Piece, Feature, Number], kind: Static, doc: "hole_depth(q, h, d): hole h of q is d mm deep" },
    Relation {
        name: HOLE_RADIUS,
        args: &[Piece, Feature, Number],
        kind: Static,
        doc: "hole_radius(q, h, r): hole h of q has inscribed radius r mm (a round hole's radius; the largest round shaft that enters)",
    },
    Relation {
        name: HOLE_SHAPE,
        args: &[Piece, Feature, Word],
        kind: Static,
        doc: "hole_shape(q, h, round|square|rectangle|triangle|pentagon|hexagon|...|polygon): the cross-section of hole h of q across its axis (a regular polygon by its name up to twelve sides)",
    },
    Relation {
        name: SHAFT_SHAPE,
        args: &[Piece, Feature, Word],
        kind: Static,
        doc: "shaft_shape(p, s, round|square|rectangle|triangle|pentagon|hexagon|...|polygon): the cross-section of shaft s of p across its axis (a regular polygon by its name up to twelve sides)",
    },
    Relation {
        name: SHAFT_STOP,
        args: &[Piece, Feature, Number],
        kind: Static,
        doc: "shaft_stop(p, s, r): shaft s of p ends, at its root, against a coaxial cylinder (or prismatic shaft) of p of circumscribed radius r > s's (a head)",
    },
    Relation {
        name: GRASPABLE,
        args: &[Piece],
        kind: Static,
        doc: "graspable(p): p is no wider than the gripper's opening across some horizontal axis of its own frame (its bounding box)",
    },
    Relation {
        name: REACH,
        args: &[Piece, Feature, Number],
        kind: Static,
        doc: "reach(p, h, r): with hole h of p standing vertical, p reaches r mm from h's axis in plan view (the radius it takes about the axis it is put down on)",
    },
    Relation {
        name: GAP,
        args: &[Step, Piece, Piece, Feature, Number],
        kind: Geometry,
        doc: "gap(t, x, q, h, d): x rests on q after command t, d mm away in plan view from the axis of q's hole h (0 when over it)",
    },
    Relation {
        name: HOLDS,
        args: &[Step, Fluent],
        kind: Causal,
        doc: "holds(t, F): the emulator reports F after command t (F is a state fact without its t)",
    },
    Relation { name: FL, args: &[Step, Fluent], kind: Causal, doc: "fl(t, F): fluent F holds after command t (a state fact, or one causality.robbie derives: clear(p), room(q, h, p, g), in_way(x, q, h, p, g))" },
    Relation { name: BECAME, args: &[Step, Fluent], kind: Causal, doc: "became(t, F): command t made F true" },
    Relation {
        name: SINCE,
        args: &[Step, Fluent, Step],
        kind: Causal,
        doc: "since(t, F, t0): F has held from t0 (when it last became true, or the start) through t",
    },
];

/// The relation named `name`, if it is in the table.
pub fn relation(name: &str) -> Option<&'static Relation> {
    RELATIONS.iter().find(|r| r.name == name)
}

/// How a static relation that does not hold is said where "not so: " and its documentation
/// would read as a double negative (a quantifier or a "no" in the documentation): the
/// relation and the documentation's negation, in its parameters.
pub const NEGATIONS: [(&str, &str); 1] =
    [(GRASPABLE, "p is wider than the gripper's opening across every horizontal axis of its own frame (its bounding box)")];

/// The negation of relation `name`'s documentation (without its signature), when
/// [`NEGATIONS`] words one.
pub fn negation(name: &str) -> Option<&'static str> {
    NEGATIONS.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// The measures the solid model decides a static relation by, each `m(piece, feature, number)`:
/// a refusal that names a failing condition on the relation shows them, with their numbers (a
/// fit by the shaft's circumscribed radius and the hole's inscribed one).
pub const DECIDED_BY: &[(&str, &[&str])] = &[(SHAFT_FIT, &[SHAFT_RADIUS, HOLE_RADIUS])];

/// The measures [`DECIDED_BY`] gives for relation `name` (none for most).
pub fn decided_by(name: &str) -> &'static [&'static str] {
    DECIDED_BY.iter().find(|(r, _)| *r == name).map_or(&[], |(_, m)| m)
}

/// Whether `name` is a static relation of the pieces.
pub fn is_static(name: &str) -> bool {
    relation(name).is_some_and(|r| r.kind == Static)
}

/// How many leading arguments of `name` are steps as the rules see it (`next(t, t2)`: 2,
/// `fl(t, F)`: 1). State relations reach the rules untimed, inside `holds(t, F)`: 0.
pub fn rule_step_args(name: &str) -> usize {
    match relation(name) {
        Some(r) if r.kind != State => r.args.iter().take_while(|a| **a == Step).count(),
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_condition_is_said_in_the_words_of_its_relation() {
        let atom = |t: &str| match crate::lang::parse_term(t, "test") {
            Ok(crate::lang::ast::Term::Compound(pred, args, span)) => crate::lang::ast::Atom { pred, args, span },
            other => panic!("{t}: {other:?}"),
        };
        // the parenthesised notes of the documentation are left out
        assert_eq!(in_words(&atom("fl(7, on(Knob, table))")).as_deref(), Some("not so: unheld Knob rests on table after command 7"));
        let w = in_words(&atom("holds(3, inserted(Rod, ?s, Cup, rim, ?d))")).unwrap();
        assert!(w.starts_with("for no shaft, depth: ") && w.contains("shaft of Rod lies coaxially in rim of Cup") && w.ends_with("after command 3"), "{w}");
        assert_eq!(in_words(&atom("fl(2, wobbly(X))")), None);
    }

    #[test]
    fn every_relation_is_documented_by_its_signature() {
        for r in RELATIONS {
            let sig = r.doc.split(':').next().unwrap_or("");
            assert!(sig.starts_with(&format!("{}(", r.name)), "{}: {}", r.name, r.doc);
            assert_eq!(sig.matches(',').count() + 1, r.args.len(), "{}: arity of {sig}", r.name);
        }
    }

    #[test]
    fn names_are_unique() {
        for (i, r) in RELATIONS.iter().enumerate() {
            assert!(RELATIONS[..i].iter().all(|o| o.name != r.name), "{} twice", r.name);
        }
    }

    #[test]
    fn step_arguments_as_the_rules_see_them() {
        assert_eq!(rule_step_args(NEXT), 2);
        assert_eq!(rule_step_args(SINCE), 1);
        assert_eq!(rule_step_args(ON), 0);
        assert_eq!(rule_step_args(PIECE), 0);
    }
}

/// A state condition in words, from its relation's documentation: `fl(5, inserted(P, ?s, B,
/// ?h, ?d))` (or `holds(..)`, or the state fact itself) is "shaft of P lies coaxially in hole of
/// B over an axial length `depth` after command 5", each bound argument put in place of its
/// name, the unbound ones left as the names and listed first ("for no shaft, hole, depth: ..").
/// `None` for a condition that is not a documented state relation.
pub fn in_words(atom: &crate::lang::ast::Atom) -> Option<String> {
    use crate::lang::ast::Term;
    let (name, args): (&str, Vec<&Term>) = if (atom.pred == FL || atom.pred == HOLDS) && atom.args.len() == 2 {
        match &atom.args[1] {
            Term::Compound(f, xs, _) => (f.as_str(), std::iter::once(&atom.args[0]).chain(xs.iter()).collect()),
            Term::Sym(f, _) => (f.as_str(), vec![&atom.args[0]]),
            _ => return None,
        }
    } else {
        (atom.pred.as_str(), atom.args.iter().collect())
    };
    let rel = RELATIONS.iter().find(|r| r.name == name && r.kind == State && r.args.len() == args.len())?;
    let (sig, text) = rel.doc.split_once("): ")?;
    // the parenthesised notes (units, what a word may be) name no argument of this fact
    let mut text_kept = String::new();
    let mut depth = 0usize;
    for c in text.chars() {
        match c {
            '(' => depth += 1,
            ')' if depth > 0 => depth -= 1,
            _ if depth == 0 => text_kept.push(c),
            _ => {}
        }
    }
    let text = text_kept.split_whitespace().collect::<Vec<_>>().join(" ").replace(" ;", ";").replace(" ,", ",");
    let params: Vec<&str> = sig.split_once('(')?.1.split(", ").collect();
    if params.len() != args.len() {
        return None;
    }
    let mut free = Vec::new();
    let words: Vec<String> = text
        .split_inclusive(|c: char| !(c.is_alphanumeric() || c == '_' || c == '|'))
        .map(|piece| {
            let cut = piece.find(|c: char| !(c.is_alphanumeric() || c == '_' || c == '|')).unwrap_or(piece.len());
            let (word, rest) = piece.split_at(cut);
            match params.iter().position(|p| *p == word) {
                Some(k) => match args[k] {
                    Term::Var(..) => format!("{word}{rest}"),
                    t => format!("{}{rest}", if k == 0 { format!("command {t}").replace("command command", "command") } else { t.to_string() }),
                },
                None => piece.to_string(),
            }
        })
        .collect();
    for (k, a) in args.iter().enumerate() {
        if matches!(a, Term::Var(..)) {
            free.push(params[k].trim_matches('`'));
        }
    }
    let said = words.concat().replace("command command", "command");
    Some(if free.is_empty() { format!("not so: {said}") } else { format!("for no {}: {said}", free.join(", ")) })
}
