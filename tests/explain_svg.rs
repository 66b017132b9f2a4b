//! Drawings of explanation networks: golden SVGs of two assemblies, needed commands marked, no overlapping boxes, and `robbie explain --svg`.

use crate::explain::explain_file;
use crate::support::*;
use robbie::explanation_svg;
use std::collections::BTreeSet;


/// The value of attribute `name` in the element text `el`.
fn attr<'a>(el: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = el.find(&key)? + key.len();
    let len = el[start..].find('"')?;
    Some(&el[start..start + len])
}

fn num(el: &str, name: &str) -> f64 {
    attr(el, name).unwrap_or_else(|| panic!("no {name} in {el}")).parse().unwrap_or_else(|_| panic!("{name} of {el} is not a number"))
}

/// Every element `<TAG ...>` of an SVG, as its opening tag's text.
fn elements<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag} ");
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find(&open) {
        let len = rest[i..].find('>').unwrap();
        out.push(&rest[i..i + len + 1]);
        rest = &rest[i + len..];
    }
    out
}

/// The `<g class="CLASS" ...>...</g>` groups of an SVG, whole.
fn groups<'a>(svg: &'a str, class: &str) -> Vec<&'a str> {
    let open = format!("<g class=\"{class}\"");
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find(&open) {
        let len = rest[i..].find("</g>").unwrap();
        out.push(&rest[i..i + len]);
        rest = &rest[i + len..];
    }
    out
}

/// The command numbers of the groups of class `class`.
fn command_numbers(svg: &str, class: &str) -> Vec<u32> {
    groups(svg, class).iter().map(|g| attr(g, "id").unwrap().trim_start_matches("command-").parse().unwrap()).collect()
}

/// Boxes and ellipses as (left, top, right, bottom), the background left out.
fn shapes(svg: &str) -> Vec<(f64, f64, f64, f64)> {
    let mut out: Vec<(f64, f64, f64, f64)> = elements(svg, "rect")
        .into_iter()
        .filter(|r| attr(r, "class") != Some("background"))
        .map(|r| (num(r, "x"), num(r, "y"), num(r, "x") + num(r, "width"), num(r, "y") + num(r, "height")))
        .collect();
    for e in elements(svg, "ellipse") {
        let (cx, cy, rx, ry) = (num(e, "cx"), num(e, "cy"), num(e, "rx"), num(e, "ry"));
        out.push((cx - rx, cy - ry, cx + rx, cy + ry));
    }
    out
}

#[test]
fn golden_explanation_svgs_of_the_papers_episode_and_the_axle() {
    for (file, name) in [("facts/paper/fig4.robbie", "explain_fig4.svg"), ("facts/examples/axle.robbie", "explain_axle.svg")] {
        let x = explain_file(file);
        let svg = explanation_svg(&x);
        // the same input draws the same bytes, and a second explanation draws them too
        assert_eq!(svg, explanation_svg(&x));
        assert_eq!(svg, explanation_svg(&explain_file(file)), "{file}: the drawing is not stable");
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(svg.ends_with("</svg>\n"));
        // every instance, command and the goal is drawn once; every number has at most one decimal
        for i in &x.network.instances {
            assert_eq!(svg.matches(&format!("<title>{}</title>", i.text)).count(), 1, "{file}: {}", i.text);
        }
        assert_eq!(groups(&svg, "command needed").len() + groups(&svg, "command not-needed").len(), x.commands.len());
        assert_eq!(groups(&svg, "goal").len(), 1);
        for el in elements(&svg, "rect").into_iter().chain(elements(&svg, "line")) {
            for a in ["x", "y", "x1", "y1", "width", "height"] {
                if let Some(v) = attr(el, a) {
                    assert!(v.split('.').nth(1).is_none_or(|d| d.len() == 1), "{file}: {a}={v} in {el}");
                }
            }
        }
        golden(name, &svg);
    }
}

#[test]
fn the_drawing_shows_achievers_parts_and_givens() {
    let x = explain_file("facts/paper/fig4.robbie");
    let svg = explanation_svg(&x);
    // MoveAside made C clear for the pick-up of C; the part-of edges are dashed lines; the
    // static fit of D's shaft in A's socket is given from the start
    assert!(svg.contains(">clear(C)</text>"), "no clear(C) label");
    assert!(svg.contains(">facing(A, socket, up)</text>"));
    let parts = elements(&svg, "line").into_iter().filter(|l| attr(l, "class") == Some("part-of")).count();
    let expected: usize = x.network.instances.iter().map(|i| i.parts.len()).sum();
    assert_eq!(parts, expected);
    let givens: Vec<&str> = groups(&svg, "given");
    assert!(givens.iter().any(|g| g.contains("fit(D, shaft, A, socket, snug)</title>")), "{givens:#?}");
    assert!(givens.iter().any(|g| g.contains("<title>given: clear(A)</title>")));
    // the goal is the top box, the commands the bottom row
    let goal_y = num(elements(groups(&svg, "goal")[0], "rect")[0], "y");
    for r in elements(&svg, "rect").into_iter().filter(|r| attr(r, "class") != Some("background")) {
        assert!(num(r, "y") >= goal_y);
    }
    let command_top = groups(&svg, "command needed").iter().map(|g| num(elements(g, "rect")[0], "y")).fold(f64::INFINITY, f64::min);
    for g in groups(&svg, "instance task").into_iter().chain(groups(&svg, "instance joint")) {
        let r = elements(g, "rect")[0];
        assert!(num(r, "y") + num(r, "height") < command_top, "an instance reaches into the command row");
    }
}

#[test]
fn needed_commands_are_marked_and_the_others_are_not() {
    let x = explain_file("facts/paper/fig4-noisy.robbie");
    let svg = explanation_svg(&x);
    let not_needed = [1, 2, 7, 8, 9, 25, 26, 27, 28];
    assert_eq!(x.not_needed, not_needed);
    assert_eq!(command_numbers(&svg, "command needed"), x.needed);
    assert_eq!(command_numbers(&svg, "command not-needed"), not_needed);
    for g in groups(&svg, "command needed") {
        let rect = elements(g, "rect")[0];
        assert_eq!(attr(rect, "fill"), Some("#cfe8cf"), "{g}");
        assert_eq!(attr(rect, "stroke-dasharray"), None, "{g}");
        assert!(elements(g, "text").iter().all(|t| attr(t, "font-weight") == Some("bold")), "{g}");
    }
    for g in groups(&svg, "command not-needed") {
        let rect = elements(g, "rect")[0];
        assert!(attr(rect, "stroke-dasharray").is_some(), "{g}");
        assert!(elements(g, "text").iter().all(|t| attr(t, "font-weight").is_none() && attr(t, "fill") == Some("#888")), "{g}");
    }
    // only needed commands are covered by an instance: every covering line is solid
    let covers: Vec<&str> = elements(&svg, "line").into_iter().filter(|l| attr(l, "class") == Some("covers")).collect();
    assert!(covers.len() >= x.needed.len());
    assert!(covers.iter().all(|l| attr(l, "stroke") == Some("#555") && attr(l, "stroke-dasharray").is_none()));
}

#[test]
fn no_two_boxes_overlap() {
    for file in ["facts/paper/fig4.robbie", "facts/paper/fig4-noisy.robbie", "facts/examples/axle.robbie"] {
        let svg = explanation_svg(&explain_file(file));
        let width = num(elements(&svg, "svg")[0], "width");
        let height = num(elements(&svg, "svg")[0], "height");
        let boxes = shapes(&svg);
        assert!(boxes.len() > 20, "{file}: only {} shapes", boxes.len());
        for (k, a) in boxes.iter().enumerate() {
            assert!(a.0 >= 0.0 && a.1 >= 0.0 && a.2 <= width && a.3 <= height, "{file}: {a:?} outside the drawing");
            for b in &boxes[k + 1..] {
                let overlap = a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
                assert!(!overlap, "{file}: boxes {a:?} and {b:?} overlap");
            }
        }
    }
}

#[test]
fn an_unreached_goal_is_drawn_with_every_command_not_needed() {
    // a goal no command reaches: the network is empty, the goal box says so
    let x = explain_file("facts/paper/fig4.robbie");
    let mut missed = x.clone();
    missed.achieved = false;
    missed.unmet = Some("RevoluteJoint(A, C) needs <nothing> & more".into());
    missed.network = Default::default();
    missed.not_needed = (1..=x.commands.len() as u32).collect();
    missed.needed.clear();
    let svg = explanation_svg(&missed);
    assert!(groups(&svg, "command needed").is_empty());
    assert_eq!(groups(&svg, "command not-needed").len(), x.commands.len());
    assert!(svg.contains("goal: NOT reached"));
    assert!(svg.contains("needs &lt;nothing&gt; &amp; more"), "the unmet condition is escaped");
    assert!(!svg.contains("<nothing>"));
    // and an episode without commands is still a drawing: just the goal
    missed.commands.clear();
    missed.not_needed.clear();
    let svg = explanation_svg(&missed);
    assert_eq!(groups(&svg, "goal").len(), 1);
    assert_eq!(shapes(&svg).len(), 1);
}

#[test]
fn explain_svg_writes_the_drawing_and_refuses_other_files() {
    let store = scratch();
    let dir = scratch();
    let out = dir.path().join("fig4-explanation.svg");
    let out_s = out.display().to_string();
    assert_eq!(robbie_at(store.path(), &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(store.path(), &["explain", "facts/paper/fig4.robbie", "--svg", &out_s]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("is reached"), "the text still goes to stdout: {}", run.stdout);
    assert!(run.stderr.contains(&format!("wrote {out_s}")), "{}", run.stderr);
    let drawn = std::fs::read_to_string(&out).unwrap();
    assert_eq!(drawn, explanation_svg(&explain_file("facts/paper/fig4.robbie")));

    // --json output stays valid JSON beside the drawing
    let json = robbie_at(store.path(), &["explain", "fig4", "--json", "--svg", &out_s]);
    assert_eq!(json.code, 0, "{}", json.stderr);
    assert!(serde_json::from_str::<serde_json::Value>(&json.stdout).is_ok(), "{}", json.stdout);

    // another extension is refused before anything is written
    let png = dir.path().join("fig4.png");
    let bad = robbie_at(store.path(), &["explain", "fig4", "--svg", &png.display().to_string()]);
    assert_eq!(bad.code, 1);
    assert!(bad.stderr.contains("fig4.png") && bad.stderr.contains(".svg"), "{}", bad.stderr);
    assert!(!png.exists());
    // a directory that does not exist is named
    let missing = dir.path().join("no/such/dir/x.svg");
    let bad = robbie_at(store.path(), &["explain", "fig4", "--svg", &missing.display().to_string()]);
    assert_eq!(bad.code, 1);
    assert!(bad.stderr.contains("cannot write") && bad.stderr.contains(&missing.display().to_string()), "{}", bad.stderr);
    let names: BTreeSet<String> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, BTreeSet::from(["fig4-explanation.svg".to_string()]));
}
