//! `robbie explain` and `robbie why`: explain an episode with the stored schema library, store the explanation, answer why.

use super::input::{open, open_reader, resolve_episode};
use super::CliError;
use robbie::Explanation;
use std::path::Path;

/// Explain TARGET (a file or a stored episode) and store the explanation graph.
fn explanation(store: &Path, target: &str, which: Option<&str>) -> Result<Explanation, CliError> {
    // read a copy of the store, explain without holding it, then record the explanation
    let reader = open_reader(store)?;
    let (ep, file) = resolve_episode(&reader, target, which)?;
    let lib = reader.library(file.as_ref())?;
    let x = reader.explain(&ep, &lib)?;
    open(store)?.record(&x)?;
    Ok(x)
}

pub fn run_explain(store: &Path, target: &str, which: Option<&str>, json: bool, dot: bool, svg: Option<&Path>) -> Result<(), CliError> {
    if let Some(out) = svg {
        if !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
            return Err(anyhow::anyhow!("--svg {}: the explanation is drawn as SVG; give a file name ending in .svg", out.display()).into());
        }
    }
    let x = explanation(store, target, which)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&x.to_json()).unwrap_or_default());
    } else if dot {
        print!("{}", x.to_dot());
    } else {
        print!("{}", x.to_text());
    }
    if let Some(out) = svg {
        std::fs::write(out, robbie::explanation_svg(&x)).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

pub fn run_why(store: &Path, target: &str, which: Option<&str>, command: Option<u32>, piece: Option<&str>, json: bool) -> Result<(), CliError> {
    let x = explanation(store, target, which)?;
    let why = match (command, piece) {
        (Some(n), None) => x.why_command(n).ok_or_else(|| {
            anyhow::anyhow!("episode {} has {} command(s); there is no command {n}", x.episode, x.commands.len())
        })?,
        (None, Some(p)) => x.why_piece(p),
        _ => return Err(anyhow::anyhow!("give a command number N or --piece P (not both)").into()),
    };
    if json {
        let out = serde_json::json!({
            "episode": x.episode,
            "command": command,
            "piece": piece,
            "needed": why.needed,
            "chain": why.chain.iter().map(|s| s.text.clone()).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        println!("{} — {}", why.subject, if why.needed { "needed" } else { "not needed" });
        for s in &why.chain {
            println!("  {}", s.text);
        }
    }
    Ok(())
}
