//! docs/json.md against the binary: every subcommand's `--json` output has the shape its
//! example there shows (the same keys at every level, the same kinds of values, `"format": 1`),
//! and every subcommand has an example.

use crate::support::*;
use serde_json::Value;

/// One documented command: its command line (after `robbie`), the exit code it documents,
/// and the example output.
struct Example {
    args: Vec<String>,
    code: i32,
    json: Value,
}

/// The `sh` block and the `json` block after it, for each section of docs/json.md.
fn examples(doc: &str) -> Vec<Example> {
    let mut out = Vec::new();
    let mut lines = doc.lines();
    let mut pending: Option<(Vec<String>, i32)> = None;
    while let Some(line) = lines.next() {
        if line.trim() == "```sh" {
            let cmd = lines.next().expect("a command line in the sh block");
            let (cmd, code) = match cmd.split_once("# exits ") {
                Some((c, n)) => (c, n.trim().parse().expect("an exit code")),
                None => (cmd, 0),
            };
            let args: Vec<String> = cmd.split_whitespace().skip(1).map(str::to_string).collect();
            pending = Some((args, code));
        } else if line.trim() == "```json" {
            let text: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
            let json: Value = serde_json::from_str(&text.join("\n")).unwrap_or_else(|e| panic!("docs/json.md: an example is not JSON: {e}\n{}", text.join("\n")));
            let (args, code) = pending.take().expect("a ```sh command before each ```json example");
            out.push(Example { args, code, json });
        }
    }
    out
}

/// Where `actual` differs in shape from `example`: keys, kinds of values, array elements
/// (each against the example's first), and a `nodes` count's value; `null` in either stands
/// for a value that may be absent.
fn shape_errors(path: &str, example: &Value, actual: &Value, out: &mut Vec<String>) {
    match (example, actual) {
        (Value::Null, _) | (_, Value::Null) => {}
        (Value::Object(e), Value::Object(a)) => {
            // a `bindings` map's keys are roles: their names vary, their values are pieces
            if path.ends_with("bindings") {
                return;
            }
            let ek: Vec<&String> = e.keys().collect();
            let ak: Vec<&String> = a.keys().collect();
            if ek != ak {
                out.push(format!("{path}: keys {ak:?}, documented {ek:?}"));
                return;
            }
            for (k, v) in e {
                shape_errors(&format!("{path}.{k}"), v, &a[k], out);
            }
        }
        (Value::Array(e), Value::Array(a)) => {
            if let Some(first) = e.first() {
                for (i, v) in a.iter().enumerate() {
                    shape_errors(&format!("{path}[{i}]"), first, v, out);
                }
            }
        }
        // a plan's search nodes are shown as the planner counts them (the example's own
        // elements: a later one of an array is checked against the first only in shape)
        (Value::Number(e), Value::Number(a)) if path.ends_with(".nodes") && e != a && !later_element(path) => out.push(format!("{path}: {a}, documented as {e}")),
        (Value::Number(_), Value::Number(_)) | (Value::String(_), Value::String(_)) | (Value::Bool(_), Value::Bool(_)) => {}
        (e, a) => out.push(format!("{path}: {a}, documented as {e}")),
    }
}

#[test]
fn every_subcommand_prints_the_json_shape_docs_json_md_shows() {
    let doc = std::fs::read_to_string(root().join("docs/json.md")).unwrap();
    let examples = examples(&doc);
    assert!(examples.len() >= 10, "docs/json.md has {} examples", examples.len());
    let dir = scratch();
    let store = dir.path().join("store");
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let o = out.display().to_string();
    let mut failures = Vec::new();
    for ex in &examples {
        let args: Vec<String> = ex.args.iter().map(|a| a.replace("OUT/", &format!("{o}/"))).collect();
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = robbie_raw(&store, &argv);
        let line = ex.args.join(" ");
        if run.code != ex.code {
            failures.push(format!("robbie {line}: exit {} (documented {}); stderr:\n{}", run.code, ex.code, run.stderr));
            continue;
        }
        let actual: Value = match serde_json::from_str(&run.stdout) {
            Ok(v) => v,
            Err(e) => {
                failures.push(format!("robbie {line}: stdout is not one JSON value ({e}):\n{}", run.stdout));
                continue;
            }
        };
        if actual["format"] != 1 {
            failures.push(format!("robbie {line}: no \"format\": 1"));
        }
        let mut errs = Vec::new();
        shape_errors("", &ex.json, &actual, &mut errs);
        for e in errs {
            failures.push(format!("robbie {line}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Whether `path` goes through an array element after the first (`.plans[1].nodes`).
fn later_element(path: &str) -> bool {
    path.split('[').skip(1).any(|p| !p.starts_with("0]"))
}

/// The subcommands `robbie [SUB] --help` lists.
fn subcommands(prefix: &[&str]) -> Vec<String> {
    let mut args: Vec<&str> = prefix.to_vec();
    args.push("--help");
    let help = robbie(&root(), &args).stdout;
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect()
}

#[test]
fn docs_json_md_has_an_example_for_every_subcommand() {
    let doc = std::fs::read_to_string(root().join("docs/json.md")).unwrap();
    let documented: Vec<String> = examples(&doc).iter().map(|e| e.args.iter().take_while(|a| !a.starts_with('-') && !a.contains('/') && !a.contains('.')).cloned().collect::<Vec<_>>().join(" ")).collect();
    let mut missing = Vec::new();
    let top = subcommands(&[]);
    assert!(top.len() >= 12, "robbie --help lists {top:?}");
    for c in top {
        // these print a shell script or a roff page, never JSON
        if ["completions", "man"].contains(&c.as_str()) {
            continue;
        }
        let subs = subcommands(&[c.as_str()]);
        let mut wanted = vec![c.clone()];
        wanted.extend(subs.iter().map(|s| format!("{c} {s}")));
        for w in wanted {
            if !documented.iter().any(|d| d == &w || d.starts_with(&format!("{w} "))) {
                missing.push(w);
            }
        }
    }
    assert!(missing.is_empty(), "docs/json.md has no example for: {missing:?} (documented: {documented:?})");
}
