//! Shared helpers: run the `robbie` binary on a scratch store, read fixture files.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The output of one `robbie` run.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Run `robbie ARGS` with `--store store` inside `dir`.
pub fn robbie(dir: &Path, args: &[&str]) -> Run {
    let bin = std::env::var("ROBBIE_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_robbie").to_string());
    let out = Command::new(bin)
        .current_dir(dir)
        .env_remove("ROBBIE_STORE")
        .args(args)
        .output()
        .expect("the robbie binary runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The repository root (where `facts/` lives).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch directory.
pub fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

/// Absolute path of a repository file, as a string.
pub fn repo_file(rel: &str) -> String {
    root().join(rel).display().to_string()
}

/// Run `robbie --store STORE ARGS` from the repository root, so relative fact paths work; a
/// store that does not exist yet is made first (`robbie store init`), since a command that
/// only reads never makes one.
pub fn robbie_at(store: &Path, args: &[&str]) -> Run {
    if !["robbie-manifest", "conf", "db"].iter().any(|f| store.join(f).exists()) && args.first() != Some(&"store") {
        let s = store.display().to_string();
        let init = robbie(&root(), &["--store", &s, "store", "init"]);
        assert_eq!(init.code, 0, "store init failed: {}", init.stderr);
    }
    robbie_raw(store, args)
}

/// Run `robbie --store STORE ARGS` from the repository root as it is (no store made first).
pub fn robbie_raw(store: &Path, args: &[&str]) -> Run {
    let mut all: Vec<&str> = vec!["--store"];
    let s = store.display().to_string();
    all.push(&s);
    all.extend_from_slice(args);
    robbie(&root(), &all)
}

/// Everything a store holds, as `robbie facts` prints it plus each episode's facts.
pub fn store_dump(store: &Path) -> String {
    let listing = robbie_at(store, &["facts"]);
    assert_eq!(listing.code, 0, "facts failed: {}", listing.stderr);
    let mut out = listing.stdout.clone();
    for line in listing.stdout.lines().skip_while(|l| !l.starts_with("# episodes")).skip(1) {
        if let Some((name, _)) = line.split_once(':') {
            out.push_str(&robbie_at(store, &["facts", "--episode", name]).stdout);
        }
    }
    out
}

/// Compare with `tests/golden/NAME`; `ROBBIE_BLESS=1` rewrites the golden file instead.
pub fn golden(name: &str, actual: &str) {
    let path = root().join("tests/golden").join(name);
    if std::env::var_os("ROBBIE_BLESS").is_some() {
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("no golden file {}; run with ROBBIE_BLESS=1", path.display()));
    if expected != actual {
        let line = expected.lines().zip(actual.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "{} differs at line {}:\n  golden: {}\n  actual: {}\n(rerun with ROBBIE_BLESS=1 to accept, then review the diff)",
            path.display(),
            line + 1,
            expected.lines().nth(line).unwrap_or(""),
            actual.lines().nth(line).unwrap_or("")
        );
    }
}

/// An in-memory store seeded as a new one is (domain knowledge and schema library), with the
/// facts files `files` (repository paths) loaded.
pub fn memory_store(files: &[&str]) -> robbie::Kb {
    let kb = robbie::Kb::in_memory();
    let mut docs = vec![robbie::Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap()];
    for (f, t) in robbie::embedded::SCHEMATA {
        docs.push(robbie::Doc::parse(f, t).unwrap());
    }
    for rel in files {
        let text = std::fs::read_to_string(root().join(rel)).unwrap();
        docs.push(robbie::Doc::parse(rel, &text).unwrap());
    }
    kb.load(&docs, false).expect("the files load");
    kb
}

/// The library of a store: its knowledge and schemata.
pub fn library(kb: &robbie::Kb) -> robbie::Library {
    robbie::Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap()
}

/// The name of the (first) episode of a repository facts file.
pub fn episode_name(rel: &str) -> String {
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    robbie::Doc::parse(rel, &text).unwrap().episodes().next().expect("an episode").name.clone()
}

/// A small deterministic generator (xorshift), so a failing run can be repeated by its seed.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// A number below `n` (0 when `n` is 0).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }

    /// An index below `n` (0 when `n` is 0).
    pub fn index(&mut self, n: usize) -> usize {
        self.below(n as u64) as usize
    }
}
