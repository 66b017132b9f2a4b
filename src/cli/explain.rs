//! `robbie explain` and `robbie why`: explain an episode with the stored schema library, store the explanation, answer why.

use super::input::{open, open_reader, resolve_episode};
use super::{CliError, Missing};
use robbie::Explanation;
use std::path::Path;

/// Explain TARGET (a file or a stored episode) and store the explanation graph; `check`
/// may refuse the episode first.
fn explanation(store: &Path, target: &str, which: Option<&str>, check: impl FnOnce(&robbie::Episode) -> Result<(), CliError>) -> Result<Explanation, CliError> {
    // explain writes: an absent store is made for it (kept only when it succeeds)
    if !super::input::store_exists(store) {
        return super::input::with_writer(store, |robbie| {
            let (ep, file) = resolve_episode(robbie, target, which)?;
            check(&ep)?;
            let lib = super::input::library(robbie, file.as_ref())?;
            let x = super::progress::during(format!("explaining {}", ep.name), || robbie.explain(&ep, &lib))?;
            robbie.record(&x)?;
            Ok(x)
        });
    }
    // read a copy of the store, explain without holding it, then record the explanation
    let reader = open_reader(store)?;
    let (ep, file) = resolve_episode(&reader, target, which)?;
    check(&ep)?;
    let lib = super::input::library(&reader, file.as_ref())?;
    let x = super::progress::during(format!("explaining {}", ep.name), || reader.explain(&ep, &lib))?;
    open(store)?.record(&x)?;
    Ok(x)
}

/// `(json, dot, trace)`: the output form asked for (plain text when none).
pub fn run_explain(store: &Path, target: &str, which: Option<&str>, (json, dot, trace): (bool, bool, bool), svg: Option<&Path>) -> Result<(), CliError> {
    if let Some(out) = svg {
        if !super::input::is_stdio(out) && !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
            return Err(anyhow::anyhow!("--svg {}: the explanation is drawn as SVG; give a file name ending in .svg", out.display()).into());
        }
    }
    let x = explanation(store, target, which, |_| Ok(()))?;
    if svg.is_some_and(super::input::is_stdio) {
        // the drawing is the output
    } else if json {
        super::json::print(x.to_json());
    } else if dot {
        print!("{}", x.to_dot());
    } else if trace {
        print!("{}", x.trace_text());
    } else {
        print!("{}", x.to_text());
    }
    if let Some(out) = svg {
        super::input::write_out(out, robbie::explanation_svg(&x).as_bytes())?;
        if !super::input::is_stdio(out) {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

pub fn run_why(store: &Path, target: &str, which: Option<&str>, command: Option<u32>, piece: Option<&str>, json: bool) -> Result<(), CliError> {
    let check = |ep: &robbie::Episode| -> Result<(), CliError> {
        match (command, piece) {
            (Some(n), None) if n == 0 || n as usize > ep.commands.len() => {
                Err(CliError::not_found(Missing::Command, n, format!("episode {} has {} command(s), numbered from 1; there is no command {n}", ep.name, ep.commands.len())))
            }
            (None, Some(p)) if !ep.world.pieces.iter().any(|q| q.name == p) => {
                let names: Vec<&str> = ep.world.pieces.iter().map(|p| p.name.as_str()).collect();
                Err(CliError::not_found(Missing::Piece, p, format!("episode {} has no piece `{p}`{}; its pieces: {}", ep.name, super::input::did_you_mean(p, names.iter().copied()), names.join(", "))))
            }
            (None, None) => Err(CliError::Usage("give a command number N or --piece P".into())),
            _ => Ok(()),
        }
    };
    let (x, source) = if super::input::store_exists(store) {
        // the explanation `explain` stored, when the episode and library are unchanged
        let reader = open_reader(store)?;
        let (ep, file) = resolve_episode(&reader, target, which)?;
        check(&ep)?;
        let lib = reader.library(file.as_ref())?;
        match reader.stored_explanation(&ep, &lib)? {
            Some(x) => (x, "stored"),
            None => {
                let x = super::progress::during(format!("explaining {}", ep.name), || reader.explain(&ep, &lib))?;
                open(store)?.record(&x)?;
                (x, "recomputed")
            }
        }
    } else {
        // why writes the explanation it computes: an absent store is made for it (kept only
        // when it succeeds)
        (explanation(store, target, which, check)?, "recomputed")
    };
    let why = match (command, piece) {
        (Some(n), _) => x.why_command(n).ok_or_else(|| CliError::not_found(Missing::Command, n, format!("episode {} has {} command(s); there is no command {n}", x.episode, x.commands.len())))?,
        (None, Some(p)) => x.why_piece(p),
        (None, None) => return Err(CliError::Usage("give a command number N or --piece P".into())),
    };
    if json {
        super::json::print(serde_json::json!({
            "episode": x.episode,
            "explanation": source,
            "command": command,
            "piece": piece,
            "subject": why.subject,
            "needed": why.needed,
            "chain": why.chain.iter().map(|s| s.text.clone()).collect::<Vec<_>>(),
        }));
    } else {
        println!("{} — {}", why.subject, if why.needed { "needed" } else { "not needed" });
        for s in &why.chain {
            println!("  {}", s.text);
        }
    }
    Ok(())
}
