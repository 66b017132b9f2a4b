//! Drawings of explanation networks: golden SVGs of two assemblies, needed commands marked, no overlapping boxes, width bounded by depth, no edge through a box, fewer crossings than the drawing in rows, and `robbie explain --svg`.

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
        .filter(|r| !matches!(attr(r, "class"), Some("background" | "card")))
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
        for el in elements(&svg, "rect").into_iter().chain(elements(&svg, "ellipse")) {
            for a in ["x", "y", "cx", "cy", "width", "height"] {
                if let Some(v) = attr(el, a) {
                    assert!(v.split('.').nth(1).is_none_or(|d| d.len() == 1), "{file}: {a}={v} in {el}");
                }
            }
        }
        for p in elements(&svg, "path").into_iter().filter(|p| attr(p, "class").is_some()) {
            let d = attr(p, "d").unwrap();
            assert!(d.split(' ').all(|v| v.split('.').nth(1).is_none_or(|d| d.len() == 1)), "{file}: {d}");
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
    let parts = elements(&svg, "path").into_iter().filter(|l| attr(l, "class") == Some("part-of")).count();
    let expected: usize = x.network.instances.iter().map(|i| i.parts.len()).sum();
    assert_eq!(parts, expected);
    let givens: Vec<&str> = groups(&svg, "given");
    assert!(givens.iter().any(|g| g.contains("fit(D, shaft, A, socket, snug)</title>")), "{givens:#?}");
    assert!(givens.iter().any(|g| g.contains("<title>given: clear(A)</title>")));
    // the goal is the rightmost box, the commands the first column, in order down it
    let goal_x = num(elements(groups(&svg, "goal")[0], "rect")[0], "x");
    for r in shapes(&svg) {
        assert!(r.0 <= goal_x);
    }
    let commands: Vec<(f64, f64, f64)> = groups(&svg, "command needed").iter().map(|g| elements(g, "rect")[0]).map(|r| (num(r, "x"), num(r, "x") + num(r, "width"), num(r, "y"))).collect();
    assert!(commands.windows(2).all(|w| w[0].2 < w[1].2), "the commands go down in order");
    let command_right = commands.iter().map(|c| c.1).fold(0.0, f64::max);
    for g in groups(&svg, "instance task").into_iter().chain(groups(&svg, "instance joint")) {
        let r = elements(g, "rect")[0];
        assert!(num(r, "x") > command_right, "an instance reaches into the command column");
    }
}

#[test]
fn needed_commands_are_marked_and_the_others_are_not() {
    let x = explain_file("facts/paper/fig4-noisy.robbie");
    let svg = explanation_svg(&x);
    let not_needed = [1, 2, 7, 8, 9, 24, 25, 26, 27, 28];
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
    // a needed command's covering line is solid; the one not-needed command an instance
    // covers (24, the open after the goal first held, inside the insertion) has a dashed one
    let covers: Vec<&str> = elements(&svg, "path").into_iter().filter(|l| attr(l, "class") == Some("covers")).collect();
    let solid = covers.iter().filter(|l| attr(l, "stroke") == Some("#555") && attr(l, "stroke-dasharray").is_none()).count();
    let dashed = covers.iter().filter(|l| attr(l, "stroke") == Some("#aaa") && attr(l, "stroke-dasharray").is_some()).count();
    assert_eq!(solid + dashed, covers.len());
    assert!(solid >= x.needed.len());
    assert_eq!(dashed, 1, "{covers:#?}");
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

/// Every edge of an explanation drawing (each `<line>` and `<path>` of its edges group) as a
/// polyline, cubic curves cut into 16 pieces.
fn edge_polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    let start = svg.find(r#"<g class="edges""#).expect("an edges group");
    let group = &svg[start..start + svg[start..].find("</g>").unwrap()];
    let mut out = Vec::new();
    for l in elements(group, "line") {
        out.push(vec![(num(l, "x1"), num(l, "y1")), (num(l, "x2"), num(l, "y2"))]);
    }
    for p in elements(group, "path") {
        let tokens: Vec<&str> = attr(p, "d").unwrap().split(' ').collect();
        let mut pts: Vec<(f64, f64)> = Vec::new();
        let mut k = 0;
        let at = |k: usize| -> (f64, f64) { (tokens[k].parse().unwrap(), tokens[k + 1].parse().unwrap()) };
        while k < tokens.len() {
            match tokens[k] {
                "M" | "L" => {
                    pts.push(at(k + 1));
                    k += 3;
                }
                "C" => {
                    let (p0, c1, c2, p3) = (*pts.last().unwrap(), at(k + 1), at(k + 3), at(k + 5));
                    for j in 1..=16 {
                        let t = j as f64 / 16.0;
                        let u = 1.0 - t;
                        let b = |a: f64, b: f64, c: f64, d: f64| u * u * u * a + 3.0 * u * u * t * b + 3.0 * u * t * t * c + t * t * t * d;
                        pts.push((b(p0.0, c1.0, c2.0, p3.0), b(p0.1, c1.1, c2.1, p3.1)));
                    }
                    k += 7;
                }
                other => panic!("unexpected path token {other} in {p}"),
            }
        }
        out.push(pts);
    }
    out
}

/// Whether segments a-b and c-d cross at a point inside both (touching ends do not count).
fn segments_cross(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let cross = |o: (f64, f64), p: (f64, f64), q: (f64, f64)| (p.0 - o.0) * (q.1 - o.1) - (p.1 - o.1) * (q.0 - o.0);
    let (d1, d2, d3, d4) = (cross(c, d, a), cross(c, d, b), cross(a, b, c), cross(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// How many times two different edges of a drawing cross.
fn edge_crossings(svg: &str) -> usize {
    let edges = edge_polylines(svg);
    let mut n = 0;
    for (i, e) in edges.iter().enumerate() {
        for f in &edges[i + 1..] {
            for s in e.windows(2) {
                n += f.windows(2).filter(|t| segments_cross(s[0], s[1], t[0], t[1])).count();
            }
        }
    }
    n
}

/// Whether segment a-b passes through the inside of rectangle r (left, top, right, bottom).
fn segment_enters(a: (f64, f64), b: (f64, f64), r: (f64, f64, f64, f64)) -> bool {
    // Liang-Barsky clipping against the open rectangle
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    for (p, q) in [(-dx, a.0 - r.0), (dx, r.2 - a.0), (-dy, a.1 - r.1), (dy, r.3 - a.1)] {
        if p == 0.0 {
            if q <= 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    t1 - t0 > 1e-9
}

/// A plan of more than 50 commands (the planner's plan for a wheel under a stack of eleven
/// plates), its explanation drawn.
fn long_plan_svg() -> (usize, String) {
    let x = explain_file("tests/fixtures/stacked-plan.robbie");
    (x.commands.len(), explanation_svg(&x))
}

#[test]
fn the_drawing_is_as_wide_as_the_explanation_is_deep_not_as_the_episode_is_long() {
    let (n, long) = long_plan_svg();
    assert!(n > 50, "the long plan has {n} commands");
    let width = |svg: &str| num(elements(svg, "svg")[0], "width");
    let height = |svg: &str| num(elements(svg, "svg")[0], "height");
    // a column is at most about 40 characters of bold text wide, and there is one per level of
    // the explanation (commands, three levels of tasks, two of joints, the goal) and a gap
    // between: 2,200 px, where the drawing in rows was 3,336 px for figure 4 and 8,567 px for
    // this plan
    for file in ["facts/paper/fig4.robbie", "facts/paper/fig4-noisy.robbie", "facts/examples/axle.robbie"] {
        let svg = explanation_svg(&explain_file(file));
        assert!(width(&svg) <= 2200.0, "{file}: {} px wide", width(&svg));
    }
    assert!(width(&long) <= 2200.0, "the long plan: {} px wide", width(&long));
    let fig4 = explanation_svg(&explain_file("facts/paper/fig4.robbie"));
    assert!(width(&long) <= width(&fig4) + 1.0, "the long plan is wider ({}) than figure 4 ({})", width(&long), width(&fig4));
    // the length goes down the page instead: every command has its own line of the first column
    assert!(height(&long) >= n as f64 * 26.0, "the long plan is only {} px tall", height(&long));
}

#[test]
fn no_edge_passes_through_a_box_or_a_pill_and_edges_cross_less_than_in_rows() {
    let (_, long) = long_plan_svg();
    // crossings of the earlier drawing in rows (commands along the bottom, 3,336 px wide for
    // figure 4), counted by `edge_crossings` on its goldens at 503dcc3: figure 4 crossed 92
    // times (74 edges, 12 of them the short given -> user lines this drawing replaces by the
    // card), the axle 59 times (51 edges)
    let before = [("facts/paper/fig4.robbie", 92), ("facts/examples/axle.robbie", 59)];
    for (file, rows) in before {
        let svg = explanation_svg(&explain_file(file));
        let n = edge_crossings(&svg);
        assert!(n <= rows, "{file}: {n} crossings, the drawing in rows had {rows}");
    }
    for (what, svg) in [("fig4", explanation_svg(&explain_file("facts/paper/fig4.robbie"))), ("fig4-noisy", explanation_svg(&explain_file("facts/paper/fig4-noisy.robbie"))), ("axle", explanation_svg(&explain_file("facts/examples/axle.robbie"))), ("long plan", long)] {
        let boxes = shapes(&svg);
        let edges = edge_polylines(&svg);
        assert!(edges.len() > 20, "{what}: only {} edges", edges.len());
        for e in &edges {
            for s in e.windows(2) {
                for b in &boxes {
                    // a box's own edges end on its side: look inside it, half a pixel in
                    let inner = (b.0 + 0.5, b.1 + 0.5, b.2 - 0.5, b.3 - 0.5);
                    assert!(!segment_enters(s[0], s[1], inner), "{what}: an edge runs from {:?} to {:?} through the box {b:?}", s[0], s[1]);
                }
            }
        }
    }
}

#[test]
fn the_crossing_counter_counts_crossings() {
    // the helpers the layout tests rest on: two crossing lines, two that touch, a box entered
    let svg = r#"<g class="edges"><line x1="0" y1="0" x2="10" y2="10"/><line x1="0" y1="10" x2="10" y2="0"/><path d="M 10 10 L 20 10"/></g>"#;
    assert_eq!(edge_crossings(svg), 1);
    assert!(segment_enters((0.0, 5.0), (10.0, 5.0), (4.0, 4.0, 6.0, 6.0)));
    assert!(!segment_enters((0.0, 0.0), (10.0, 0.0), (4.0, 4.0, 6.0, 6.0)));
    assert!(!segment_enters((0.0, 5.0), (4.0, 5.0), (4.0, 4.0, 6.0, 6.0)), "ending on a side is not entering");
}

