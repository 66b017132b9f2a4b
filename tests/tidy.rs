//! Tidy checks on the tree: every Rust file opens with a `//!` line; no source file names the paper's pieces.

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
    for d in ["src", "tests", "benches"] {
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
        // only the code before the first test module counts
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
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
