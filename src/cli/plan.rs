//! `robbie plan`: retrieve a schema by the goal, bind it, plan, prove the plan in the emulator, print or save it.

use super::input::{open_reader, resolve_episode};
use super::CliError;
use robbie::lang::ast::{Atom, Term};
use robbie::{Budget, Plan, StopReason};
use std::path::Path;

/// Options of `robbie plan`.
pub struct PlanArgs<'a> {
    pub target: &'a str,
    pub episode: Option<&'a str>,
    pub goal: Option<&'a str>,
    pub json: bool,
    pub save: Option<&'a Path>,
    pub nodes: usize,
}

pub fn run(store: &Path, a: PlanArgs) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let (ep, file) = resolve_episode(&robbie, a.target, a.episode)?;
    let lib = super::input::library(&robbie, file.as_ref())?;
    let goals = goals(a.goal, &ep, a.target)?;
    // retrieval by goal: the library's goal index (or a concept defined the same way)
    let budget = Budget { nodes: a.nodes, ..Budget::default() };
    let plan = super::progress::during(format!("planning {}", ep.name), || if goals.len() == 1 { robbie.plan(&ep, &goals[0], &lib, budget) } else { robbie.plan_all(&ep, &goals, &lib, budget) })?;
    if let Some(path) = a.save {
        super::input::write_out(path, episode_text(&ep, &plan, &goals, file.as_ref()).as_bytes())?;
        if !super::input::is_stdio(path) {
            eprintln!("wrote {}", path.display());
        }
    }
    if a.save.is_some_and(super::input::is_stdio) {
        // the saved episode is the output; the plan's summary goes to stderr
        eprint!("{}", plan_text(&ep.name, &plan));
    } else if a.json {
        super::json::print(plan_json(&ep.name, &plan));
    } else {
        print_plan(&ep.name, &plan);
    }
    match &plan.stop {
        StopReason::Verified => Ok(()),
        StopReason::Refused(why) => Err(CliError::Refused(format!("no verified plan for {}: {why}", plan.goal))),
        StopReason::OutOfBudget { nodes, elapsed_ms } => {
            Err(CliError::OutOfBudget(format!("planning ran out of budget after {nodes} node(s), {elapsed_ms} ms")))
        }
    }
}


/// The goals of `--goal` (conjuncts separated by commas), else the world's `goal(..)` fact.
pub fn goals(text: Option<&str>, ep: &robbie::Episode, target: &str) -> Result<Vec<Atom>, CliError> {
    Ok(match text {
        Some(text) => {
            let mut goals = Vec::new();
            for part in conjuncts(text) {
                goals.push(match robbie::lang::parse_term(part, "--goal")? {
                    Term::Compound(f, args, sp) => Atom { pred: f, args, span: sp },
                    Term::Sym(f, sp) => Atom { pred: f, args: Vec::new(), span: sp },
                    other => return Err(anyhow::anyhow!("--goal: expected a goal such as Concept(A, C), or goals separated by commas, found {}", other.describe()).into()),
                });
            }
            // a name on the command line that is no piece of the world is a usage error, as `why
            // --piece`; a concept conjunct may name a feature too (`Peg(Pin, shaft)`)
            let names: Vec<&str> = ep.world.pieces.iter().map(|p| p.name.as_str()).collect();
            let model = robbie::Model::build(&ep.world).ok();
            let features: Vec<&str> = model.iter().flat_map(|m| m.pieces()).flat_map(|p| p.holes().iter().map(|h| h.name.as_str()).chain(p.shafts().iter().map(|s| s.name.as_str()))).collect();
            for t in goals.iter().flat_map(|g: &Atom| &g.args) {
                if let Term::Sym(p, _) = t {
                    if !names.contains(&p.as_str()) && !features.contains(&p.as_str()) {
                        let hint = super::input::did_you_mean(p, names.iter().copied());
                        return Err(CliError::Usage(format!("--goal names `{p}`, which is not a piece of {}{hint}; its pieces: {}", ep.name, names.join(", "))));
                    }
                }
            }
            goals
        }
        None => vec![ep.goal.clone().ok_or_else(|| anyhow::anyhow!("{} has no goal(..) fact; give one with --goal", target))?],
    })
}

/// `{"status": "verified"|"refused"|"out_of_budget", "reason": text or null}`.
pub fn stop_json(stop: &StopReason) -> serde_json::Value {
    let (status, reason) = match stop {
        StopReason::Verified => ("verified", None),
        StopReason::Refused(why) => ("refused", Some(why.clone())),
        StopReason::OutOfBudget { nodes, elapsed_ms } => ("out_of_budget", Some(format!("ran out of budget after {nodes} node(s), {elapsed_ms} ms"))),
    };
    serde_json::json!({ "status": status, "reason": reason })
}

/// A plan as docs/json.md shows it.
pub fn plan_json(world: &str, plan: &Plan) -> serde_json::Value {
    serde_json::json!({
        "world": world,
        "goal": plan.goal,
        "schema": plan.schema,
        "bindings": super::json::bindings(plan.bindings.iter().map(|(r, v)| (r, v))),
        "commands": plan.commands.iter().enumerate().map(|(i, c)| serde_json::json!({ "index": i + 1, "command": c.text, "reason": c.reason })).collect::<Vec<_>>(),
        "verified": plan.verified,
        "skipped": plan.skipped,
        "stop": stop_json(&plan.stop),
        "nodes": plan.nodes,
    })
}

/// `X, Y` split at the commas outside parentheses and brackets.
fn conjuncts(text: &str) -> Vec<&str> {
    let (mut depth, mut start, mut out) = (0i32, 0, Vec::new());
    for (i, c) in text.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(text[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(text[start..].trim());
    out
}

pub fn print_plan(world: &str, plan: &Plan) {
    print!("{}", plan_text(world, plan));
}

/// The plan as `robbie plan` prints it.
pub fn plan_text(world: &str, plan: &Plan) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "plan for {} in {world}: {} command(s), schema {}, {}",
        plan.goal,
        plan.commands.len(),
        plan.schema.clone().unwrap_or_else(|| "none".into()),
        if plan.verified { "verified in the emulator" } else { "NOT verified" }
    );
    if !plan.bindings.is_empty() {
        let _ = writeln!(s, "  bindings: {}", plan.bindings.iter().map(|(r, v)| format!("?{r} = {v}")).collect::<Vec<_>>().join(", "));
    }
    let out = &mut s;
    for sk in &plan.skipped {
        let _ = writeln!(out, "  already true, skipped: {sk}");
    }
    for (i, c) in plan.commands.iter().enumerate() {
        let _ = writeln!(out, "  {:>2}. {:<60}  # {}", i + 1, c.text, c.reason);
    }
    s
}

/// The plan as an episode: the world's facts and the planned commands, so that it can be
/// loaded, simulated, explained and rendered like an observed one.
/// A conjunction of goals (`--goal "X, Y"`) is saved as one goal: an episode has one
/// `goal(..)`, so the file gains a definition of the conjunction over the pieces it names,
/// `GoalNamePlan(?p1, ..) := X, Y.`, and the episode's goal is that concept of the pieces.
fn episode_text(ep: &robbie::Episode, plan: &Plan, goals: &[Atom], file: Option<&robbie::Doc>) -> String {
    let mut s = format!("# A plan robbie made for {} (schema {}).\n", plan.goal, plan.schema.clone().unwrap_or_default());
    if let Some(d) = file {
        for c in d.clauses() {
            s.push_str(&format!("{c}\n"));
        }
    }
    let goal = match goals {
        [_, _, ..] => {
            let (definition, goal) = conjunction_goal(ep, goals, file);
            s.push_str(&format!("# the goals planned together, as one concept (an episode has one goal)\n{definition}\n"));
            goal
        }
        _ => plan.goal.clone(),
    };
    s.push_str(&format!("episode {}_plan {{\n", ep.name));
    if let Some(d) = file {
        for b in d.episodes().filter(|b| b.name == ep.name) {
            for item in &b.items {
                if let robbie::lang::ast::Item::Clause(c) = item {
                    if c.head.pred != "command" && c.head.pred != "goal" {
                        s.push_str(&format!("    {c}\n"));
                    }
                }
            }
        }
    }
    s.push_str(&format!("    goal({goal}).\n"));
    for (i, c) in plan.commands.iter().enumerate() {
        s.push_str(&format!("    command({}, {}).   # {}\n", i + 1, c.text, c.reason));
    }
    s.push_str("}\n");
    s
}

/// The definition of a conjunction of goals over the pieces they name, and the goal atom
/// that applies it to them. The concept's name is the episode's in CamelCase, `..Plan`,
/// numbered on when the file already defines that name.
fn conjunction_goal(ep: &robbie::Episode, goals: &[Atom], file: Option<&robbie::Doc>) -> (String, String) {
    let camel: String = ep.name.split(|c: char| !c.is_ascii_alphanumeric()).filter(|w| !w.is_empty()).map(|w| {
        let mut c = w.chars();
        c.next().map(|f| f.to_ascii_uppercase().to_string() + c.as_str()).unwrap_or_default()
    }).collect();
    let taken = |n: &str| file.is_some_and(|d| d.clauses().any(|c| c.head.pred == n)) || goals.iter().any(|g| g.pred == n);
    let base = format!("Goal{camel}Plan");
    let name = (1..).map(|i| if i == 1 { base.clone() } else { format!("{base}{i}") }).find(|n| !taken(n)).unwrap_or(base);
    let mut pieces: Vec<String> = Vec::new();
    let var = |t: &Term, pieces: &mut Vec<String>| match t {
        Term::Sym(p, sp) => {
            let i = pieces.iter().position(|q| q == p).unwrap_or_else(|| {
                pieces.push(p.clone());
                pieces.len() - 1
            });
            Term::Var(format!("p{}", i + 1), *sp)
        }
        other => other.clone(),
    };
    let body: Vec<String> = goals
        .iter()
        .map(|g| Atom { pred: g.pred.clone(), args: g.args.iter().map(|t| var(t, &mut pieces)).collect(), span: g.span }.to_string())
        .collect();
    let head: Vec<String> = (1..=pieces.len()).map(|i| format!("?p{i}")).collect();
    (format!("{name}({}) := {}.", head.join(", "), body.join(", ")), format!("{name}({})", pieces.join(", ")))
}
