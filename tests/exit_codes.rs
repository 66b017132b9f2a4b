//! The README's exit-code table, run: each row's example exits with the row's code, and each
//! error is printed once.

use crate::support::*;

/// (code, example command line after `robbie`) for each row of the README's table.
fn table() -> Vec<(i32, Vec<String>)> {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    readme
        .lines()
        .skip_while(|l| !l.starts_with("| code | meaning | example |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let code: i32 = cells[1].parse().expect("a code in the first column");
            let cmd = cells[3].trim_matches('`');
            let args = cmd.split_whitespace().skip(1).map(str::to_string).collect();
            (code, args)
        })
        .collect()
}

/// A store holding the paper's example, with its schema learned.
fn paper_store(dir: &std::path::Path) -> std::path::PathBuf {
    let store = dir.join("store");
    let run = robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    store
}

#[test]
fn every_exit_code_in_the_readme_is_what_its_example_exits_with() {
    let rows = table();
    let codes: Vec<i32> = rows.iter().map(|r| r.0).collect();
    assert_eq!(codes, (0..=7).collect::<Vec<_>>(), "the table has one row per code, in order");
    let dir = scratch();
    let store = paper_store(dir.path());
    for (code, args) in rows {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        // `--store` in the example replaces the scratch store
        let run = if args.first() == Some(&"--store") {
            robbie(&root(), &[&["--store", &dir.path().join(args[1]).display().to_string()], &args[2..]].concat())
        } else {
            robbie_raw(&store, &args)
        };
        assert_eq!(run.code, code, "robbie {}: stderr:\n{}", args.join(" "), run.stderr);
        assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
        if code != 0 {
            assert!(!run.stderr.trim().is_empty(), "robbie {}: exit {code} says nothing", args.join(" "));
        }
    }
    assert!(!dir.path().join("no-such-store").exists(), "a command that only reads made a store");
}

#[test]
fn a_facts_error_is_printed_once() {
    let dir = scratch();
    let run = robbie_at(&dir.path().join("store"), &["load", "tests/bad/missing_place.robbie"]);
    assert_eq!(run.code, 3);
    let first = run.stderr.lines().find(|l| l.contains("missing_place.robbie:")).expect("the location");
    let message = first.split(": ").last().unwrap();
    assert_eq!(run.stderr.matches(message).count(), 1, "printed more than once:\n{}", run.stderr);
}

#[test]
fn names_that_do_not_exist_are_usage_errors_with_a_suggestion() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    for (args, says) in [
        (vec!["why", "fig4"], "give a command number N or --piece P"),
        (vec!["why", "fig4", "--piece", "b"], "did you mean `B`?"),
        (vec!["simulate", "fig5"], "did you mean `fig4`?"),
        (vec!["facts", "--episode", "fgi4"], "did you mean `fig4`?"),
        (vec!["schemas", "show", "Stak"], "did you mean `Stack`?"),
        (vec!["why", "fig4", "40"], "there is no command 40"),
        (vec!["query", "queries/resting.robbie", "--episode", "fgi4"], "did you mean `fig4`?"),
    ] {
        let run = robbie_raw(&store, &args);
        assert_eq!(run.code, 2, "robbie {}: {}", args.join(" "), run.stderr);
        assert!(run.stderr.contains(says), "robbie {}: {}", args.join(" "), run.stderr);
    }
    let sub = robbie_raw(&store, &["simulte", "fig4"]);
    assert_eq!(sub.code, 2);
    assert!(sub.stderr.contains("simulate"), "{}", sub.stderr);
}

/// A query of an episode's facts with no episode named says so (regression: "nothing
/// defines `on/3`", as if the relation did not exist).
#[test]
fn a_query_of_episode_facts_without_an_episode_says_to_name_one() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_raw(&store, &["query", "tests/fixtures/no-episode-query.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stderr.contains("warning: nothing defines `on/3` (in `?- on(4, ?p, ?q)`): `on` is a fact of an episode, and none is named (--episode NAME, or an `episode(NAME).` fact in the file)"), "{}", run.stderr);
    let named = robbie_raw(&store, &["query", "tests/fixtures/no-episode-query.robbie", "--episode", "fig4"]);
    assert_eq!(named.code, 0, "{}", named.stderr);
    assert!(!named.stderr.contains("warning"), "{}", named.stderr);
    assert!(named.stdout.contains("?p = D, ?q = C"), "{}", named.stdout);
}

#[test]
fn a_query_predicate_nothing_defines_is_warned_about() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let q = dir.path().join("q.robbie");
    std::fs::write(&q, "episode(fig4).\n?- holdng(?t, ?p).\n?- holding(?t, ?p).\n").unwrap();
    let run = robbie_raw(&store, &["query", &q.display().to_string()]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stderr.contains("warning: nothing defines `holdng/2`"), "{}", run.stderr);
    assert!(run.stderr.contains("did you mean `holding`?"), "{}", run.stderr);
    assert_eq!(run.stderr.matches("warning").count(), 1, "only the misspelled one: {}", run.stderr);
}

#[test]
fn a_new_store_is_announced_and_only_a_writer_makes_one() {
    let dir = scratch();
    let store = dir.path().join("store");
    for args in [vec!["facts"], vec!["schemas"], vec!["plan", "facts/paper/fig6.robbie"], vec!["store", "check"]] {
        let run = robbie_raw(&store, &args);
        assert_eq!(run.code, 4, "robbie {}: {}", args.join(" "), run.stderr);
        assert!(run.stderr.contains("never creates one"), "{}", run.stderr);
        assert!(!store.exists(), "robbie {} made a store", args.join(" "));
    }
    // explain and why write (the explanation): each makes the store it needs, and says so;
    // one that fails leaves none
    for (i, args) in [vec!["explain", "tests/fixtures/crate-on-bracket.robbie"], vec!["why", "tests/fixtures/crate-on-bracket.robbie", "12"]].into_iter().enumerate() {
        let fresh = dir.path().join(format!("fresh-{i}"));
        let mut wrong = args.clone();
        wrong[1] = "no_such_episode";
        let bad = robbie_raw(&fresh, &wrong);
        assert_eq!(bad.code, 2, "{}", bad.stderr);
        assert!(!fresh.exists(), "a failed {} left a store", args[0]);
        let run = robbie_raw(&fresh, &args);
        assert_eq!(run.code, 0, "robbie {}: {}", args.join(" "), run.stderr);
        assert!(run.stderr.contains("note: new store at"), "{}", run.stderr);
        assert!(fresh.join("robbie-manifest").exists(), "robbie {} made no store", args.join(" "));
    }
    let load = robbie_raw(&store, &["load", "facts/paper/fig4.robbie"]);
    assert_eq!(load.code, 0);
    assert!(load.stderr.contains("note: new store at"), "{}", load.stderr);
    let again = robbie_raw(&store, &["load", "facts/paper/fig4.robbie"]);
    assert!(!again.stderr.contains("new store"), "{}", again.stderr);
}

#[test]
fn a_command_that_fails_leaves_no_new_store_behind() {
    // a file that parses but means nothing (an unknown shape) is refused only against the
    // stored knowledge: the store it would have made must not outlive the refusal
    let dir = scratch();
    let bad = dir.path().join("unknown-shape.robbie");
    std::fs::write(&bad, "episode e {\n piece(A, no_such_shape).\n place(A, pose([0, 0, 0])).\n}\n").unwrap();
    let bad = bad.display().to_string();
    for store in [dir.path().join("store"), dir.path().join("deeper/still/store")] {
        for args in [vec!["load", bad.as_str()], vec!["learn", bad.as_str()]] {
            let run = robbie_raw(&store, &args);
            assert_eq!(run.code, 3, "robbie {}: {}", args.join(" "), run.stderr);
            assert!(run.stderr.contains("no_such_shape"), "{}", run.stderr);
            assert!(!run.stderr.contains("new store"), "a failed command announced a store: {}", run.stderr);
            assert!(!store.exists(), "robbie {} left {} behind", args.join(" "), store.display());
        }
    }
    let left: Vec<String> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(left, vec!["unknown-shape.robbie".to_string()], "no scratch store is left either");
    // the same store path then takes a good load, and says it is new
    let store = dir.path().join("deeper/still/store");
    let good = robbie_raw(&store, &["load", "facts/paper/fig4.robbie"]);
    assert_eq!(good.code, 0, "{}", good.stderr);
    assert!(good.stderr.contains("note: new store at"), "{}", good.stderr);
    assert_eq!(robbie_raw(&store, &["facts", "--episode", "fig4"]).code, 0);
}

#[test]
fn completions_man_page_and_stdout_as_dash() {
    let dir = scratch();
    let store = dir.path().join("store");
    for shell in ["bash", "zsh", "fish"] {
        let run = robbie_raw(&store, &["completions", shell]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        assert!(run.stdout.contains("simulate") && run.stdout.contains("json"), "{shell}: {}", &run.stdout[..run.stdout.len().min(300)]);
    }
    let man = robbie_raw(&store, &["man"]);
    assert!(man.stdout.starts_with(".ie") || man.stdout.contains(".TH robbie 1"), "{}", &man.stdout[..man.stdout.len().min(200)]);
    assert!(!store.exists(), "completions and man need no store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let svg = robbie_raw(&store, &["render", "fig4", "-o", "-"]);
    assert_eq!(svg.code, 0, "{}", svg.stderr);
    assert!(svg.stdout.starts_with("<svg "), "{}", &svg.stdout[..svg.stdout.len().min(100)]);
    for sub in ["load", "facts", "simulate", "explain", "why", "query", "learn", "schemas", "plan", "demo", "store", "render", "completions", "man"] {
        let help = robbie_raw(&store, &[sub, "--help"]);
        assert!(help.stdout.contains("Examples:\n  robbie "), "robbie {sub} --help has no examples:\n{}", help.stdout);
    }
}

/// `robbie ARGS` with stderr on a pseudo-terminal (util-linux `script`), its stderr and
/// stdout together; `None` when `script` is not installed.
fn on_a_terminal(store: &std::path::Path, args: &str) -> Option<String> {
    let bin = env!("CARGO_BIN_EXE_robbie");
    let line = format!("{bin} --store {} {args}", store.display());
    let out = std::process::Command::new("script").current_dir(root()).stdin(std::process::Stdio::null()).args(["-qec", &line, "/dev/null"]).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    // the run itself must show (its stdout), else `script` could not make a terminal here
    text.contains("plan for").then_some(text)
}

#[test]
fn a_spinner_shows_on_a_terminal_only_and_never_with_quiet() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let piped = robbie_raw(&store, &["plan", "facts/paper/fig6.robbie"]);
    assert_eq!(piped.code, 0);
    assert!(!piped.stderr.contains("planning"), "a spinner on a pipe: {}", piped.stderr);
    let Some(tty) = on_a_terminal(&store, "plan facts/paper/fig6.robbie") else {
        eprintln!("skipped the terminal half: util-linux `script` is not installed or cannot make a terminal here");
        return;
    };
    assert!(tty.contains("planning"), "no spinner on a terminal: {tty}");
    let quiet = on_a_terminal(&store, "--quiet plan facts/paper/fig6.robbie").expect("the same run with --quiet");
    assert!(!quiet.contains("planning"), "a spinner despite --quiet: {quiet}");
}

#[test]
fn export_pddl_refuses_as_plan_does() {
    // (world, store learned from fig4?) -> `plan` and `export pddl` both exit 6 (refused)
    let dir = scratch();
    let learned = paper_store(dir.path());
    let bare = dir.path().join("bare");
    assert_eq!(robbie_at(&bare, &["load", "facts/paper/fig6.robbie"]).code, 0);
    let out = dir.path().join("pddl").display().to_string();
    for (store, world, says) in [
        (&learned, "facts/worlds/fat-only.robbie", "cannot be used with"),
        (&learned, "facts/worlds/long-pin.robbie", "cannot be used with"),
        (&bare, "facts/paper/fig6.robbie", "no schema in the library achieves"),
    ] {
        for args in [vec!["plan", world], vec!["export", "pddl", world, "-o", out.as_str()]] {
            let run = robbie_raw(store, &args);
            assert_eq!(run.code, 6, "robbie {}: {}", args.join(" "), run.stderr);
            assert!(run.stderr.contains(says), "robbie {}: {}", args.join(" "), run.stderr);
        }
    }
}
