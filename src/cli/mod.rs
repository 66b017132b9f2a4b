//! Subcommands of the `robbie` binary and the mapping from errors to exit codes.
//!
//! Exit codes: 0 success; 1 other failure; 2 usage error (clap); 3 bad facts input (file, line,
//! column named); 4 store unusable (in use, corrupt); 5 a simulated command could not be
//! executed (named by its number).
//!
//! `store check` exits 0 when the store is sound and 4 when it is not; `load` of a file with
//! nothing in it exits 3 ("nothing to load").

mod commands;
mod demo;
mod explain;
mod facts;
mod input;
mod learn;
mod plan;
mod query;
mod render;
mod simulate;
mod store;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// robbie: teach a manipulator by showing it once.
#[derive(Parser, Debug)]
#[command(name = "robbie", version, about, long_about = None)]
pub struct Cli {
    /// The store directory (created when absent).
    #[arg(long, global = true, env = "ROBBIE_STORE", default_value = "store")]
    pub store: PathBuf,
    /// Seconds to wait for the store while another robbie process has it open.
    #[arg(long, global = true, value_name = "SECS", default_value_t = 5.0)]
    pub wait: f64,
    #[command(subcommand)]
    pub command: Cmd,
}

#[derive(Subcommand, Debug)]
pub enum Cmd {
    /// Load facts files into the store, all or nothing.
    Load {
        /// Facts files (`.robbie`).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Replace stored episodes of the same name that hold other facts.
        #[arg(long)]
        replace: bool,
    },
    /// List what is stored: the knowledge and the episodes, or one episode's facts.
    Facts {
        /// Print this episode's facts.
        #[arg(long)]
        episode: Option<String>,
    },
    /// Run an episode's commands in the arm emulator and print the state after each.
    Simulate {
        /// A facts file, or the name of a stored episode.
        target: String,
        /// Which episode of the file (when it holds several).
        #[arg(long)]
        episode: Option<String>,
        /// Print JSON: {"steps": [{"index", "command", "outcome", "holding", "facts"}]}.
        #[arg(long)]
        json: bool,
        /// Print every state fact after each command, not only what changed.
        #[arg(long)]
        full: bool,
    },
    /// Explain how an episode's commands reach its goal, with the stored schema library.
    Explain {
        /// A facts file, or the name of a stored episode.
        target: String,
        #[arg(long)]
        episode: Option<String>,
        /// Print JSON: goal, achieved, needed, not_needed, pieces, schemata, ...
        #[arg(long)]
        json: bool,
        /// Print the explanation network as Graphviz DOT.
        #[arg(long, conflicts_with = "json")]
        dot: bool,
        /// Draw the explanation network as SVG to this file.
        #[arg(long, value_name = "OUT.svg")]
        svg: Option<PathBuf>,
    },
    /// Why was command N (or piece P) needed for the episode's goal?
    Why {
        /// A facts file, or the name of a stored episode.
        target: String,
        /// The command number (from 1).
        command: Option<u32>,
        /// Ask about a piece instead of a command.
        #[arg(long, conflicts_with = "command")]
        piece: Option<String>,
        #[arg(long)]
        episode: Option<String>,
        /// Print JSON: command, needed, chain.
        #[arg(long)]
        json: bool,
    },
    /// Run the rules and queries of FILE over the store's knowledge and an episode's facts.
    Query {
        /// A facts file with rules and `?- ...` queries.
        file: PathBuf,
        /// The stored episode whose facts and emulated states to query (else the file's
        /// `episode(NAME)` fact).
        #[arg(long)]
        episode: Option<String>,
        /// Print each answer's proof.
        #[arg(long)]
        why: bool,
        /// Print JSON: [{"query", "answers": [{"bindings", "proofs"?}]}].
        #[arg(long)]
        json: bool,
        /// Print each answer's proof as a Graphviz digraph.
        #[arg(long, conflicts_with_all = ["json", "why"])]
        dot: bool,
        /// Budget: facts the rules may derive before evaluation stops with an error.
        #[arg(long, value_name = "N", default_value_t = robbie::MAX_DERIVED)]
        max_facts: usize,
        /// Budget: seconds the rules may run before evaluation stops with an error.
        #[arg(long, value_name = "SECS", default_value_t = robbie::MAX_MILLIS as f64 / 1000.0)]
        max_seconds: f64,
    },
    /// Explain an episode, generalize the explanation into a task schema and store it by goal.
    Learn {
        /// A facts file, or the name of a stored episode.
        target: String,
        #[arg(long)]
        episode: Option<String>,
        /// Print JSON: schema, goal, roles, constraints, steps.
        #[arg(long)]
        json: bool,
    },
    /// List the schema library (name, goal, origin), or print one schema.
    Schemas {
        #[command(subcommand)]
        action: Option<SchemasCmd>,
        /// Print JSON: [{"name", "goal", "origin"}].
        #[arg(long)]
        json: bool,
    },
    /// Plan the goal from a world's placement with the schema the library has for it, and prove
    /// the plan in the emulator.
    Plan {
        /// A facts file with a world (an episode block), or a stored episode's name.
        target: String,
        #[arg(long)]
        episode: Option<String>,
        /// The goal, e.g. "Concept(A, C)" (default: the world's goal(..) fact).
        #[arg(long)]
        goal: Option<String>,
        /// Print JSON: goal, schema, bindings, commands, verified, reasons.
        #[arg(long)]
        json: bool,
        /// Write the plan as an episode (world + commands) to this file.
        #[arg(long, value_name = "FILE")]
        save: Option<PathBuf>,
        /// Budget: role bindings tried at most.
        #[arg(long, default_value_t = 10_000)]
        nodes: usize,
    },
    /// The whole story: load the paper's example, simulate and explain the training episode,
    /// learn a schema from it, plan figures 5 and 6 with it, and draw it all.
    Demo {
        /// Where the pictures go.
        #[arg(long, default_value = "robbie-demo")]
        out: PathBuf,
    },
    /// Check the store (every record re-read) or repair it (keep what reads back).
    Store {
        #[command(subcommand)]
        action: store::StoreCmd,
    },
    /// Draw the workspace at one step of an episode (.svg, .png), or a storyboard of every step (.html).
    Render {
        /// A facts file, or the name of a stored episode.
        target: String,
        /// Which episode of the file (when it holds several).
        #[arg(long)]
        episode: Option<String>,
        /// Draw the state after command N (0: the start; default: after the last command).
        #[arg(long)]
        step: Option<usize>,
        /// The view: iso, front, top or side.
        #[arg(long, default_value = "iso", value_parser = ["iso", "front", "top", "side"])]
        view: String,
        /// A storyboard of every step (OUT must end in .html).
        #[arg(long)]
        storyboard: bool,
        /// The output file; its extension (.svg, .png, .html) picks the format.
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
    },
}

#[derive(Subcommand, Debug)]
pub enum SchemasCmd {
    /// Print a schema in the facts language.
    Show { name: String },
}

/// Errors the CLI distinguishes by exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Facts(#[from] robbie::LangError),
    #[error(transparent)]
    Store(#[from] robbie::StoreError),
    #[error("{0}")]
    Refused(String),
    #[error(transparent)]
    Other(#[from] anyhow::Error),
}

impl From<robbie::RobbieError> for CliError {
    fn from(e: robbie::RobbieError) -> CliError {
        match e {
            robbie::RobbieError::Facts(f) => CliError::Facts(f),
            robbie::RobbieError::Store(s) => CliError::Store(s),
            robbie::RobbieError::Load(l) => CliError::from(l),
            other => CliError::Other(anyhow::anyhow!(other.to_string())),
        }
    }
}

impl From<robbie::LoadError> for CliError {
    fn from(e: robbie::LoadError) -> CliError {
        match e {
            robbie::LoadError::Facts(f) => CliError::Facts(f),
            robbie::LoadError::Store(s) => CliError::Store(s),
            other => CliError::Other(anyhow::anyhow!(other.to_string())),
        }
    }
}

pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    match commands::dispatch(cli) {
        Ok(()) => 0,
        Err(e) => report(e),
    }
}

fn report(e: CliError) -> i32 {
    match e {
        CliError::Facts(f) => {
            eprintln!("error: {f}");
            eprintln!("{:?}", miette::Report::new(f));
            3
        }
        CliError::Store(s) => {
            eprintln!("error: {s}");
            4
        }
        CliError::Refused(msg) => {
            eprintln!("error: {msg}");
            5
        }
        CliError::Other(e) => {
            eprintln!("error: {e:#}");
            1
        }
    }
}
