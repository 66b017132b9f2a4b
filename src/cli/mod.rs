//! Subcommands of the `robbie` binary and the mapping from errors to exit codes.
//!
//! Exit codes (the README's table): 0 success; 1 other failure; 2 usage (clap's, or a name on
//! the command line that does not exist); 3 bad facts input (file, line, column named); 4 store
//! unusable (in use, corrupt, absent for a command that only reads); 5 a simulated command
//! could not be executed (named by its number); 6 no plan, refused (saying why); 7 no plan, out
//! of budget.
//!
//! `store check` exits 0 when the store is sound and 4 when it is not; `load` of a file with
//! nothing in it exits 3 ("nothing to load").

mod commands;
mod concepts;
mod demo;
mod explain;
mod export;
mod facts;
mod help;
mod input;
mod json;
mod learn;
mod plan;
mod progress;
mod query;
mod render;
mod simulate;
mod store;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// robbie: teach a manipulator by showing it once.
#[derive(Parser, Debug)]
#[command(
    name = "robbie",
    version,
    about,
    long_about = None
)]
pub struct Cli {
    /// The store directory (created, and said so, only by a command that writes).
    #[arg(long, global = true, env = "ROBBIE_STORE", default_value = "store")]
    pub store: PathBuf,
    /// Seconds to wait for the store while another robbie process has it open.
    #[arg(long, global = true, value_name = "SECS", default_value_t = 5.0)]
    pub wait: f64,
    /// No progress spinners (they are shown only on a terminal anyway).
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,
    /// Budget of every rule evaluation (query, explain, why, learn, plan): facts the rules may
    /// derive before evaluation stops with an error naming the rule that keeps growing.
    #[arg(long, global = true, value_name = "N", default_value_t = robbie::MAX_DERIVED)]
    pub max_facts: usize,
    /// Budget of every rule evaluation: seconds the rules may run before it stops.
    #[arg(long, global = true, value_name = "SECS", default_value_t = robbie::MAX_MILLIS as f64 / 1000.0)]
    pub max_seconds: f64,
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
        /// Print JSON: files, knowledge, episodes and schemata added, replaced, unchanged.
        #[arg(long)]
        json: bool,
    },
    /// List what is stored: the knowledge and the episodes, or one episode's facts.
    Facts {
        /// Print this episode's facts.
        #[arg(long)]
        episode: Option<String>,
        /// Print JSON: knowledge, schemata, episodes (or one episode's file and text).
        #[arg(long)]
        json: bool,
    },
    /// Run an episode's commands in the arm emulator and print the state after each.
    Simulate {
        /// A facts file, or the name of a stored episode.
        target: String,
        /// Which episode of the file (when it holds several).
        #[arg(long)]
        episode: Option<String>,
        /// Print JSON: {"episode", "initial", "steps": [{"index", "command", "outcome", "holding", "facts"}]}.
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
        /// Which episode of the file (when it holds several).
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
        /// Print the timeline: each command's suggestions (with bindings), activations and
        /// cancellations.
        #[arg(long, conflicts_with_all = ["json", "dot"])]
        trace: bool,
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
        /// Which episode of the file (when it holds several).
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
        /// Print JSON: {"episode", "queries": [{"query", "answers": [{"bindings", "proofs"}], "why_not"}]}.
        #[arg(long)]
        json: bool,
        /// Print each answer's proof as a Graphviz digraph.
        #[arg(long, conflicts_with_all = ["json", "why"])]
        dot: bool,
        /// For a query with no answers, say why not: its first literal, in the written order,
        /// that no answer satisfies, and for a ground atom the closest failing condition of
        /// each rule that could derive it (with --json: each query's `why_not`).
        #[arg(long = "why-not", conflicts_with = "dot")]
        why_not: bool,
    },
    /// Explain an episode, generalize the explanation into a task schema and store it by goal.
    Learn {
        /// A facts file, or the name of a stored episode.
        target: String,
        /// Which episode of the file (when it holds several).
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
        /// Print JSON: {"schemas": [{"name", "goal", "learned_from", "file"}]} (with `show`, one schema).
        #[arg(long, global = true)]
        json: bool,
    },
    /// List the object concepts learned with the schemata (what each role's piece must be), or
    /// print one.
    Concepts {
        #[command(subcommand)]
        action: Option<ConceptsCmd>,
        /// Print JSON: {"concepts": [{"name", "schema", "role", "kind", "of", "args", "definition", "conditions"}]} (with `show`, one concept).
        #[arg(long, global = true)]
        json: bool,
    },
    /// Sort a world's pieces by the roles of a learned schema: which pieces (and features)
    /// satisfy each role's concept, and for the others the first condition they fail, with
    /// the numbers.
    Classify {
        /// A facts file with a world (an episode block), or a stored episode's name.
        target: String,
        /// Which episode of the file (when it holds several).
        #[arg(long)]
        episode: Option<String>,
        /// The learned schema whose roles to classify by (default: the one for the world's
        /// goal, else the only one with concepts).
        #[arg(long)]
        schema: Option<String>,
        /// Print JSON: world, schema, fixed, roles [{role, concept, pieces [{piece, fits, features, fails}]}].
        #[arg(long)]
        json: bool,
    },
    /// Plan the goal from a world's placement with the schema the library has for it, and prove
    /// the plan in the emulator.
    Plan {
        /// A facts file with a world (an episode block), or a stored episode's name.
        target: String,
        /// Which episode of the file (when it holds several).
        #[arg(long)]
        episode: Option<String>,
        /// The goal, e.g. "Concept(A, C)" (default: the world's goal(..) fact).
        #[arg(long)]
        goal: Option<String>,
        /// Print JSON: goal, schema, bindings, commands [{index, command, reason}], stop, ...
        #[arg(long)]
        json: bool,
        /// Write the plan as an episode (world + commands) to this file.
        #[arg(long, value_name = "FILE")]
        save: Option<PathBuf>,
        /// Budget: expansion nodes at most (role bindings tried and schema instances carried out).
        #[arg(long, default_value_t = 10_000)]
        nodes: usize,
    },
    /// The whole story: load the paper's example, simulate and explain the training episode,
    /// learn a schema from it, plan figures 5 and 6 with it, and draw it all.
    Demo {
        /// Where the pictures go.
        #[arg(long, default_value = "robbie-demo")]
        out: PathBuf,
        /// Print JSON (the story goes to stderr): episodes, the learned schema, plans, pictures.
        #[arg(long)]
        json: bool,
    },
    /// Export the library's task schemata and a world's start and goal for other planners.
    Export {
        #[command(subcommand)]
        format: ExportCmd,
    },
    /// Check the store (every record re-read) or repair it (keep what reads back).
    Store {
        #[command(subcommand)]
        action: store::StoreCmd,
        /// Print JSON: the check's or the repair's report.
        #[arg(long, global = true)]
        json: bool,
    },
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions {
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff), or write it to a file.
    Man {
        /// The file to write (`-`: standard output, the default).
        #[arg(short = 'o', long = "out", default_value = "-")]
        out: PathBuf,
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
        /// The output file; its extension (.svg, .png, .html) picks the format (`-`: standard
        /// output, SVG unless --format or --storyboard says otherwise).
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        /// The format, when OUT's extension does not say (svg, png, html).
        #[arg(long, value_parser = ["svg", "png", "html"])]
        format: Option<String>,
        /// What the picture is framed on: the pieces and the gripper, or the whole table.
        #[arg(long, default_value = "pieces", value_parser = ["pieces", "table"])]
        fit: String,
        /// The picture's width in pixels (its height follows).
        #[arg(long, value_name = "PX", default_value_t = 800, value_parser = clap::value_parser!(u32).range(16..=8000))]
        width: u32,
        /// Print JSON: file, kind, view, step, bytes.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand, Debug)]
pub enum ExportCmd {
    /// Write domain.pddl (the task schemata a generator carries out, as actions costing their
    /// gripper commands) and problem.pddl (the world's start and goal) into a directory.
    Pddl {
        /// A facts file with a world (an episode block), or a stored episode's name.
        target: String,
        /// Which episode of the file (when it holds several).
        #[arg(long)]
        episode: Option<String>,
        /// The goal, e.g. "Concept(A, C)" (default: the world's goal(..) fact).
        #[arg(long)]
        goal: Option<String>,
        /// The directory for domain.pddl and problem.pddl (`-`: both to standard output).
        #[arg(short = 'o', long = "out", value_name = "DIR")]
        out: std::path::PathBuf,
        /// Print JSON: world, goal, domain, problem, actions [{schema, action}], objects, init, goals.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand, Debug)]
pub enum SchemasCmd {
    /// Print a schema in the facts language.
    Show { name: String },
}

#[derive(Subcommand, Debug)]
pub enum ConceptsCmd {
    /// Print one concept, a condition per line with its relation's meaning.
    Show { name: String },
}

/// What a name on the command line was meant to name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Missing {
    Episode,
    Piece,
    Command,
    Schema,
}

/// Errors the CLI distinguishes by exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A name on the command line that names nothing there (exit 2): what it was meant to
    /// name, the name, and the sentence that says so (with "did you mean" where one is close).
    #[error("{message}")]
    NotFound { missing: Missing, name: String, message: String },
    #[error(transparent)]
    Facts(#[from] robbie::LangError),
    #[error(transparent)]
    Store(#[from] robbie::StoreError),
    /// A command the emulator could not execute (exit 5).
    #[error("{0}")]
    Unexecuted(String),
    /// No plan: the planner refused, saying why (exit 6).
    #[error("{0}")]
    Refused(String),
    /// No plan: the planner's budget ran out (exit 7).
    #[error("{0}")]
    OutOfBudget(String),
    /// A rule evaluation stopped by its budget, naming the rule that keeps growing (exit 3).
    #[error("{0}")]
    RulesStopped(String),
    /// A command that only reads found no store there (exit 4).
    #[error("no store at {0}: a command that only reads never creates one (check --store or ROBBIE_STORE; `robbie load FILE` or `robbie demo` makes a store)")]
    NoStore(String),
    /// A command line that names what does not exist (after clap's own checks).
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Other(#[from] anyhow::Error),
}

impl CliError {
    /// `name`, meant to name a `missing`, names nothing; `message` says so.
    pub fn not_found(missing: Missing, name: impl ToString, message: String) -> CliError {
        CliError::NotFound { missing, name: name.to_string(), message }
    }
}

impl From<robbie::RobbieError> for CliError {
    fn from(e: robbie::RobbieError) -> CliError {
        match e {
            robbie::RobbieError::Facts(f) => CliError::Facts(f),
            robbie::RobbieError::Store(s) => CliError::Store(s),
            robbie::RobbieError::Load(l) => CliError::from(l),
            // a training episode with a command the emulator refused: as `simulate` exits
            robbie::RobbieError::Learn(l @ robbie::LearnError::Unexecuted { .. }) => CliError::Unexecuted(l.to_string()),
            robbie::RobbieError::Explain { episode, source: robbie::ExplainError::Stopped(e) } => CliError::RulesStopped(format!("cannot explain {episode}: {e}")),
            // no schema or no binding for the goal: the planner's refusal, as `plan` gives it
            robbie::RobbieError::Pddl(p @ (robbie::PddlError::NoSchema(_) | robbie::PddlError::NoBinding(_))) => CliError::Refused(p.to_string()),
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
    let parsed = help::command().try_get_matches().and_then(|m| <Cli as clap::FromArgMatches>::from_arg_matches(&m));
    let cli = match parsed {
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

/// Print the error once and give its exit code (the README's table).
fn report(e: CliError) -> i32 {
    let code = exit_code(&e);
    match e {
        // the box names the file, line and column and says the message itself
        CliError::Facts(f) => eprint!("{}", facts_box(&f)),
        CliError::Other(e) => eprintln!("error: {e:#}"),
        other => eprintln!("error: {other}"),
    }
    code
}

/// A facts error as miette's box, unwrapped (so the `file:line:col: message` line stays one
/// line), coloured only on a terminal.
fn facts_box(f: &robbie::LangError) -> String {
    use std::io::IsTerminal;
    let theme = if std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none() {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let mut out = String::new();
    match miette::GraphicalReportHandler::new_themed(theme).with_width(usize::MAX / 4).render_report(&mut out, f) {
        Ok(()) => out,
        Err(_) => format!("error: {f}\n"),
    }
}

/// The exit code of an error.
pub fn exit_code(e: &CliError) -> i32 {
    match e {
        CliError::Other(_) => 1,
        CliError::Usage(_) | CliError::NotFound { .. } => 2,
        CliError::Facts(_) | CliError::RulesStopped(_) => 3,
        CliError::Store(_) | CliError::NoStore(_) => 4,
        CliError::Unexecuted(_) => 5,
        CliError::Refused(_) => 6,
        CliError::OutOfBudget(_) => 7,
    }
}
