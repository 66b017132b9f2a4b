//! What every subcommand reads: the store (seeded when new, with a note), facts files, and the episode a TARGET names.
//!
//! sled locks its directory for as long as a database is open, so two processes cannot have
//! one store open at once. Readers (`facts`, `schemas`, `simulate`, `render`, `query`, `plan`,
//! and `explain`/`why` until they record the explanation) therefore open the store, copy its
//! records into memory ([`open_reader`]), and close it again within milliseconds; every open,
//! reader or writer, retries while the directory is locked, for up to `--wait` seconds
//! (default 5), and only then says "store in use".

use super::{CliError, Missing};
use anyhow::{anyhow, Context};
use robbie::{Doc, Episode, LoadDoc, Robbie};
use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

static WAIT: OnceLock<Duration> = OnceLock::new();
static RULES_BUDGET: OnceLock<robbie::EvalBudget> = OnceLock::new();

/// Set the budget of every rule evaluation (once, from `--max-facts` and `--max-seconds`).
pub fn set_rules_budget(max_facts: usize, max_seconds: f64) {
    let _ = RULES_BUDGET.set(robbie::EvalBudget { max_derived: max_facts, max_millis: (max_seconds.clamp(0.0, 1e9) * 1000.0) as u64 });
}

/// The schema library of the store (and of `file`), its rules run within the command line's budget.
pub fn library(robbie: &Robbie, file: Option<&Doc>) -> Result<robbie::Library, CliError> {
    Ok(robbie.library(file)?.with_budget(RULES_BUDGET.get().copied().unwrap_or_default()))
}

/// Set how long opening the store waits for another process (once, from `--wait`).
pub fn set_wait(secs: f64) {
    let _ = WAIT.set(Duration::from_secs_f64(secs.clamp(0.0, 86_400.0)));
}

/// How long opening the store waits for another process.
pub fn wait() -> Duration {
    WAIT.get().copied().unwrap_or(Duration::from_secs(5))
}

/// Whether `dir` holds a store (its manifest or sled's files), as opposed to nothing yet.
pub fn store_exists(dir: &Path) -> bool {
    ["robbie-manifest", "conf", "db"].iter().any(|f| dir.join(f).exists())
}

/// Open the store for reading: copy it into memory, let go of it. A command that only reads
/// never creates a store: an absent one is an error (a mistyped `--store`, most likely).
pub fn open_reader(dir: &Path) -> Result<Robbie, CliError> {
    if !store_exists(dir) {
        return Err(CliError::NoStore(dir.display().to_string()));
    }
    let robbie = open(dir)?;
    let copy = robbie.snapshot()?;
    drop(robbie);
    Ok(copy)
}

/// Open the store to write, waiting up to `--wait` for another process; a new one is seeded
/// with the built-in domain knowledge and schema library, and announced.
pub fn open(dir: &Path) -> Result<Robbie, CliError> {
    let robbie = Robbie::open_wait(dir, wait())?;
    if robbie.seeded() {
        announce(dir);
    }
    Ok(robbie)
}

fn announce(dir: &Path) {
    eprintln!("note: new store at {}, seeded with the built-in domain knowledge and schema library (facts/domain.robbie, facts/schemata/)", dir.display());
}

/// Run `f` on the store in `dir` opened to write. An absent store is made in a scratch
/// directory beside `dir` and moved into place only when `f` succeeds, so a command that
/// fails leaves no new store behind (and announces none); a new store is announced once it
/// is in place.
pub fn with_writer<T>(dir: &Path, f: impl FnOnce(&Robbie) -> Result<T, CliError>) -> Result<T, CliError> {
    // a store, a file, or a directory with other things in it: opened where it is (the open
    // says what is wrong with it)
    let empty = |d: &Path| d.read_dir().is_ok_and(|mut r| r.next().is_none());
    if store_exists(dir) || dir.exists() && !empty(dir) {
        return f(&open(dir)?);
    }
    let name = dir.file_name().map_or_else(|| "store".into(), |n| n.to_string_lossy().into_owned());
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // the scratch store sits in the nearest directory that exists; the missing ones between
    // are made only on success
    let base = parent.ancestors().find(|a| a.is_dir()).filter(|a| !a.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let scratch = base.join(format!(".{name}.new-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let result = Robbie::open_wait(&scratch, wait()).map_err(CliError::from).and_then(|robbie| {
        let out = f(&robbie);
        drop(robbie);
        out
    });
    match result {
        Ok(v) => {
            // an empty directory at `dir` (made by hand) is replaced; anything else is kept
            let _ = std::fs::remove_dir(dir);
            if let Err(e) = std::fs::create_dir_all(parent).and_then(|()| std::fs::rename(&scratch, dir)) {
                let _ = std::fs::remove_dir_all(&scratch);
                return Err(CliError::Store(robbie::StoreError::Io { dir: dir.display().to_string(), detail: format!("cannot move the new store into place: {e}") }));
            }
            announce(dir);
            Ok(v)
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&scratch);
            Err(e)
        }
    }
}

/// A facts file (`-`: standard input, named `<stdin>`), parsed; text that is not UTF-8 is a
/// located error.
pub fn read_doc(path: &Path) -> Result<Doc, CliError> {
    let (file, text) = read_text(path)?;
    Ok(Doc::parse(&file, &text)?)
}

/// [`read_doc`] for a load: the file read lean ([`LoadDoc`]), so a large one is never held whole.
pub fn read_load_doc(path: &Path) -> Result<LoadDoc, CliError> {
    let (file, text) = read_text(path)?;
    Ok(LoadDoc::parse(&file, &text)?)
}

/// The file's name as errors show it, and its text (UTF-8, else a located error).
fn read_text(path: &Path) -> Result<(String, String), CliError> {
    let (bytes, file) = if path.as_os_str() == "-" {
        // read once: a command may parse its input twice (learn loads, then resolves)
        static STDIN: OnceLock<Vec<u8>> = OnceLock::new();
        if STDIN.get().is_none() {
            let mut b = Vec::new();
            std::io::Read::read_to_end(&mut std::io::stdin(), &mut b).context("cannot read standard input")?;
            let _ = STDIN.set(b);
        }
        (STDIN.get().cloned().unwrap_or_default(), "<stdin>".to_string())
    } else {
        (std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?, path.display().to_string())
    };
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let byte = e.as_bytes()[at];
            let shown = String::from_utf8_lossy(e.as_bytes()).into_owned();
            let span = robbie::lang::ast::Span::new(at, at + 1);
            return Err(robbie::LangError::syntax(span, robbie::lang::Expected::Text("UTF-8 text".into()), format!("the byte 0x{byte:02x}")).in_file(&file, &shown).into());
        }
    };
    Ok((file, text))
}

/// A facts file (its one episode, or `--episode`), or else a stored episode's name; with
/// the file's document when it came from a file (its own knowledge counts too).
pub fn resolve_episode(robbie: &Robbie, target: &str, which: Option<&str>) -> Result<(Episode, Option<Doc>), CliError> {
    let path = Path::new(target);
    if path.exists() || target == "-" {
        let doc = read_doc(path)?;
        robbie::check_doc(&doc)?;
        let names: Vec<String> = doc.episodes().map(|b| b.name.clone()).collect();
        let name = match (which, names.as_slice()) {
            (Some(w), _) if names.iter().any(|n| n == w) => w.to_string(),
            (Some(w), _) => {
                return Err(CliError::not_found(Missing::Episode, w, format!("{target} holds no episode `{w}`{}; it holds: {}", did_you_mean(w, names.iter().map(String::as_str)), names.join(", "))))
            }
            (None, [one]) => one.clone(),
            (None, []) => return Err(anyhow!("{target} holds no `episode NAME {{ ... }}` block").into()),
            (None, _) => return Err(anyhow!("{target} holds several episodes ({}); choose one with --episode", names.join(", ")).into()),
        };
        let ep = robbie.episode_of(&doc, &name)?;
        return Ok((ep, Some(doc)));
    }
    match robbie.episode(target)? {
        Some(ep) => Ok((ep, None)),
        None => {
            let names = robbie.kb().episode_names()?;
            Err(CliError::not_found(Missing::Episode, target, format!("`{target}` is neither a file nor a stored episode{} (stored: {})", did_you_mean(target, names.iter().map(String::as_str)), names.join(", "))))
        }
    }
}

pub use robbie::did_you_mean;

/// Write `bytes` to `path`, or to standard output when it is `-`.
pub fn write_out(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if path.as_os_str() == "-" {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        out.write_all(bytes).and_then(|_| out.flush()).context("cannot write standard output")?;
    } else {
        std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Whether `path` is `-` (standard input or output).
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == "-"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::Missing;

    #[test]
    fn a_target_that_names_nothing_is_a_typed_not_found_with_a_suggestion() {
        let robbie = Robbie::in_memory().unwrap();
        let doc = Doc::parse("t.robbie", "episode tower { piece(A, block(10, 10, 10)). place(A, pose([0, 0, 5])). }\n").unwrap();
        robbie.load(&[doc], false).unwrap();
        match resolve_episode(&robbie, "towr", None) {
            Err(CliError::NotFound { missing: Missing::Episode, name, message }) => {
                assert_eq!(name, "towr");
                assert!(message.contains("did you mean `tower`?"), "{message}");
            }
            other => panic!("not a typed not-found: {:?}", other.map(|_| ())),
        }
        assert_eq!(crate::cli::exit_code(&CliError::not_found(Missing::Schema, "S", String::new())), 2);
    }
}
