//! The dispatch from a parsed command line to the subcommand that serves it.

use super::{Cli, CliError, Cmd, ConceptsCmd, ExportCmd, SchemasCmd};

pub fn dispatch(cli: Cli) -> Result<(), CliError> {
    super::input::set_wait(cli.wait);
    super::progress::set_quiet(cli.quiet);
    super::input::set_rules_budget(cli.max_facts, cli.max_seconds);
    let store = cli.store.as_path();
    match cli.command {
        Cmd::Load { files, replace, json } => super::facts::run_load(store, &files, replace, json),
        Cmd::Facts { episode, json } => super::facts::run_facts(store, episode.as_deref(), json),
        Cmd::Simulate { target, episode, json, full } => super::simulate::run(store, &target, episode.as_deref(), json, full),
        Cmd::Render { target, episode, step, view, storyboard, out, format, fit, width, json } => {
            let req = super::render::Request { step, view, storyboard, out, format, fit, width, json };
            super::render::run(store, &target, episode.as_deref(), &req)
        }
        Cmd::Explain { target, episode, json, dot, svg, trace } => {
            super::explain::run_explain(store, &target, episode.as_deref(), (json, dot, trace), svg.as_deref())
        }
        Cmd::Why { target, command, piece, episode, json } => {
            super::explain::run_why(store, &target, episode.as_deref(), command, piece.as_deref(), json)
        }
        Cmd::Query { file, episode, why, json, dot, why_not } => super::query::run(store, &file, episode.as_deref(), (why, why_not), json, dot),
        Cmd::Learn { target, episode, json } => super::learn::run_learn(store, &target, episode.as_deref(), json),
        Cmd::Schemas { action, json } => {
            let show = match &action {
                Some(SchemasCmd::Show { name }) => Some(name.as_str()),
                None => None,
            };
            super::learn::run_schemas(store, show, json)
        }
        Cmd::Concepts { action, json } => {
            let show = match &action {
                Some(ConceptsCmd::Show { name }) => Some(name.as_str()),
                None => None,
            };
            super::concepts::run_concepts(store, show, json)
        }
        Cmd::Classify { target, episode, schema, json } => super::concepts::run_classify(store, &target, episode.as_deref(), schema.as_deref(), json),
        Cmd::Plan { target, episode, goal, json, save, nodes } => super::plan::run(
            store,
            super::plan::PlanArgs { target: &target, episode: episode.as_deref(), goal: goal.as_deref(), json, save: save.as_deref(), nodes },
        ),
        Cmd::Export { format: ExportCmd::Pddl { target, episode, goal, out, json } } => super::export::run_pddl(
            store,
            super::export::PddlArgs { target: &target, episode: episode.as_deref(), goal: goal.as_deref(), out: &out, json },
        ),
        Cmd::Store { action, json } => super::store::run(store, &action, json),
        Cmd::Completions { shell } => {
            let mut cmd = super::help::command();
            clap_complete::generate(shell, &mut cmd, "robbie", &mut std::io::stdout());
            Ok(())
        }
        Cmd::Man { out } => {
            let mut page = Vec::new();
            clap_mangen::Man::new(super::help::command()).render(&mut page).map_err(anyhow::Error::from)?;
            super::input::write_out(&out, &page)
        }
        Cmd::Demo { out, json } => super::demo::run(store, &out, json),
    }
}
