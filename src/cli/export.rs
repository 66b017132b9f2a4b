//! `robbie export pddl`: the library's task schemata and a world's start and goal as a PDDL domain and problem, for planners that read PDDL.

use super::input::{is_stdio, open_reader, resolve_episode, write_out};
use super::CliError;
use std::path::Path;

/// Options of `robbie export pddl`.
pub struct PddlArgs<'a> {
    pub target: &'a str,
    pub episode: Option<&'a str>,
    pub goal: Option<&'a str>,
    pub out: &'a Path,
    pub json: bool,
}

pub fn run_pddl(store: &Path, a: PddlArgs) -> Result<(), CliError> {
    if is_stdio(a.out) && a.json {
        return Err(CliError::Usage("-o - writes the PDDL to standard output; --json needs a directory for the files".into()));
    }
    let robbie = open_reader(store)?;
    let (ep, file) = resolve_episode(&robbie, a.target, a.episode)?;
    let lib = super::input::library(&robbie, file.as_ref())?;
    let goals = super::plan::goals(a.goal, &ep, a.target)?;
    let [goal] = goals.as_slice() else {
        return Err(CliError::Usage(format!("export pddl takes one goal, given {}", goals.len())));
    };
    let pddl = robbie.export_pddl(&ep, goal, &lib)?;
    if is_stdio(a.out) {
        write_out(a.out, format!("{}\n{}", pddl.domain, pddl.problem).as_bytes())?;
        return Ok(());
    }
    std::fs::create_dir_all(a.out).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", a.out.display()))?;
    let (domain, problem) = (a.out.join("domain.pddl"), a.out.join("problem.pddl"));
    write_out(&domain, pddl.domain.as_bytes())?;
    write_out(&problem, pddl.problem.as_bytes())?;
    if a.json {
        super::json::print(serde_json::json!({
            "world": ep.name,
            "goal": goal.to_string(),
            "domain": domain.display().to_string(),
            "problem": problem.display().to_string(),
            "actions": pddl.actions.iter().map(|(s, n)| serde_json::json!({ "schema": s, "action": n })).collect::<Vec<_>>(),
            "objects": pddl.objects,
            "init": pddl.init,
            "goals": pddl.goals,
        }));
    } else {
        println!("wrote {} ({} action(s): {}) and {} ({} object(s), {} init fact(s), goal {goal})",
            domain.display(),
            pddl.actions.len(),
            pddl.actions.iter().map(|(_, n)| n.as_str()).collect::<Vec<_>>().join(", "),
            problem.display(),
            pddl.objects,
            pddl.init);
    }
    Ok(())
}
