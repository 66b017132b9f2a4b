//! Tidy checks on the tree: every Rust file opens with a `//!` line; no source file names the paper's pieces; the import structure ARCHITECTURE.md states.

use crate::support::root;
use std::path::Path;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_rust_file_opens_with_a_module_doc_line() {
    let mut files = Vec::new();
    for d in ["src", "tests", "benches", "examples"] {
        if root().join(d).exists() {
            rust_files(&root().join(d), &mut files);
        }
    }
    assert!(files.len() > 10);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        assert!(first.starts_with("//!"), "{} does not open with a `//!` line", f.display());
    }
}

/// Outside `#[cfg(test)]` code, `src/` must not know the paper's example: no piece names as
/// string literals and none of its distinctive numbers.
#[test]
fn src_does_not_name_the_papers_pieces() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        // the whole file, but for its `#[cfg(test)]` items
        let code = without_test_items(&text);
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        // tests.rs files are test code; embedded_files.rs only names the example files it embeds
        if name == "tests.rs" || name == "embedded_files.rs" {
            continue;
        }
        for needle in ["\"A\"", "\"B\"", "\"C\"", "\"D\"", "WheelAndPeg", "fig4", "-150.0", "150.0"] {
            assert!(!code.contains(needle), "{} mentions {needle}", f.display());
        }
    }
}

/// `text` without its `#[cfg(test)]` items (a `mod tests;` line, or an item up to its
/// matching closing brace), so that code after a test module is still checked.
fn without_test_items(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..i]);
        let item = &rest[i..];
        let semi = item.find(';');
        let brace = item.find('{');
        let end = match (semi, brace) {
            (Some(s), Some(b)) if s < b => s + 1,
            (_, Some(b)) => {
                let mut depth = 0usize;
                let mut end = item.len();
                for (k, ch) in item[b..].char_indices() {
                    match ch {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = b + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            (Some(s), None) => s + 1,
            (None, None) => item.len(),
        };
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

/// The non-test code of every file under `src/<dir>` (or the file `src/<dir>.rs`).
fn code_of(dir: &str) -> Vec<(std::path::PathBuf, String)> {
    let mut files = Vec::new();
    let d = root().join("src").join(dir);
    if d.is_dir() {
        rust_files(&d, &mut files);
    }
    let f = root().join("src").join(format!("{dir}.rs"));
    if f.exists() {
        files.push(f);
    }
    files
        .into_iter()
        .filter(|f| f.file_name().is_some_and(|n| n != "tests.rs"))
        .map(|f| {
            let text = std::fs::read_to_string(&f).unwrap();
            (f, without_test_items(&text))
        })
        .collect()
}

#[test]
fn test_items_are_cut_but_code_after_them_is_kept() {
    let text = "fn a() {}\n#[cfg(test)]\nmod tests;\nfn b() {}\n#[cfg(test)]\nmod more { fn c() { if x { } } }\nfn d() {}\n";
    let code = without_test_items(text);
    assert!(code.contains("fn a") && code.contains("fn b") && code.contains("fn d"), "{code}");
    assert!(!code.contains("mod tests") && !code.contains("fn c"), "{code}");
}

/// The binary's modules live in `src/cli/`; nothing in the library reaches into them.
#[test]
fn no_library_module_imports_cli() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    for f in files {
        let rel = f.strip_prefix(root().join("src")).unwrap().to_string_lossy().replace('\\', "/");
        if rel.starts_with("cli/") || rel == "main.rs" {
            continue;
        }
        let code = without_test_items(&std::fs::read_to_string(&f).unwrap());
        for needle in ["crate::cli", "mod cli", "super::cli"] {
            assert!(!code.contains(needle), "src/{rel} imports the binary's `cli` ({needle})");
        }
    }
}

/// The store sits below the stages it serves: `kb.rs` and its checker name none of them.
#[test]
fn the_store_imports_no_stage_above_it() {
    for (f, code) in code_of("kb").into_iter().chain(code_of("store_check")).chain(code_of("storage")) {
        for stage in ["explain", "learn", "planner", "plan", "emulator", "api", "render", "rules"] {
            for needle in [format!("crate::{stage}::"), format!("crate::{stage}}}"), format!("use crate::{stage};")] {
                assert!(!code.contains(&needle), "{} imports the stage `{stage}`", f.display());
            }
        }
    }
}

/// The analyzer, the generalizer and the planner take their vocabulary from `vocab` and
/// `lang::term`, not from each other.
#[test]
fn learner_and_planner_do_not_borrow_the_analyzers_vocabulary() {
    for dir in ["learn", "planner"] {
        for (f, code) in code_of(dir) {
            for needle in ["explain::parse_fact", "explain::match_term", "explain::Library", "explain::static_facts", "explain::untimed_term", "STATIC_RELATIONS"] {
                assert!(!code.contains(needle), "{} uses {needle}", f.display());
            }
        }
    }
    for dir in ["planner", "plan", "kb"] {
        for (f, code) in code_of(dir) {
            assert!(!code.contains("crate::explain"), "{} imports the analyzer", f.display());
        }
    }
}

/// Proofs are typed: no module parses a fact back from its text.
#[test]
fn nothing_parses_a_fact_back_from_text() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    for f in files {
        let code = without_test_items(&std::fs::read_to_string(&f).unwrap());
        assert!(!code.contains("parse_fact"), "{} parses facts from text", f.display());
    }
}

/// The binary's modules import each other without a circle: `mod.rs` parses and maps errors,
/// `commands.rs` dispatches to the subcommands, and what they share is in `input.rs`.
#[test]
fn the_cli_has_no_import_circle() {
    let dir = root().join("src/cli");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    let names: Vec<String> = files.iter().map(|f| f.file_stem().unwrap().to_string_lossy().into_owned()).filter(|n| n != "mod").collect();
    let mut edges: Vec<(String, String)> = Vec::new();
    for f in &files {
        let me = f.file_stem().unwrap().to_string_lossy().into_owned();
        if me == "mod" {
            continue;
        }
        let code = without_test_items(&std::fs::read_to_string(f).unwrap());
        for other in &names {
            if *other != me && code.contains(&format!("super::{other}::")) {
                edges.push((me.clone(), other.clone()));
            }
        }
    }
    assert!(!edges.is_empty(), "no imports between the CLI's modules found: the check reads nothing");
    // depth-first search for a cycle
    fn visit(n: &str, edges: &[(String, String)], path: &mut Vec<String>, done: &mut Vec<String>) {
        if done.iter().any(|d| d == n) {
            return;
        }
        assert!(!path.iter().any(|p| p == n), "the CLI imports in a circle: {} -> {n}", path.join(" -> "));
        path.push(n.to_string());
        for (_, to) in edges.iter().filter(|(from, _)| from == n) {
            visit(to, edges, path, done);
        }
        path.pop();
        done.push(n.to_string());
    }
    let mut done = Vec::new();
    for n in &names {
        visit(n, &edges, &mut Vec::new(), &mut done);
    }
}

/// The planner names no fluent, no schema and no generator: which fluents to make true, in
/// which order, and by which schema comes from the library (data); the geometry a schema's
/// `by(..)` names is the operators' layer (`plan/achieve.rs`).
#[test]
fn the_planner_names_no_fluent_or_schema() {
    let mut names: Vec<String> = robbie::RELATIONS.iter().filter(|r| r.kind == robbie::RelKind::State).map(|r| r.name.to_string()).collect();
    names.push("clear".into());
    for d in std::fs::read_dir(root().join("facts/schemata")).unwrap() {
        let text = std::fs::read_to_string(d.unwrap().path()).unwrap();
        for line in text.lines() {
            if let Some(rest) = line.trim_start().strip_prefix("schema ") {
                names.push(rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap().to_string());
            }
            // and the generators the schemata name: the planner knows them only from by(..)
            if let Some(rest) = line.trim_start().strip_prefix("by(") {
                names.push(rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap().to_string());
            }
        }
    }
    assert!(names.len() > 15, "{names:?}");
    for (f, code) in code_of("planner") {
        for n in &names {
            assert!(!code.contains(&format!("\"{n}\"")), "{} names `{n}`", f.display());
        }
    }
}
