//! Pictures through `robbie render`: golden SVGs of small scenes and of the paper's final
//! state, hidden pieces draw nothing, a socket facing the viewer is drawn, PNG output, the
//! errors, and the storyboard stepping in headless Chromium.

use crate::support::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A small block entirely behind a big one, seen from the front.
const HIDDEN: &str = "
shape(big_box, block(60, 20, 40)).
shape(small_box, block(20, 20, 20)).
episode hidden {
    piece(Big, big_box).
    piece(Small, small_box).
    place(Big, pose([0, 0, 20])).
    place(Small, pose([5, 60, 10])).
    command(1, open).
}
";

/// A block whose socket faces -Y, toward the front viewer.
const SOCKET: &str = "
shape(cup, difference(block(40, 40, 40), named(socket, at(cylinder(8, 24), pose([0, 0, 12]))))).
episode socket_front {
    piece(S, cup).
    place(S, pose([0, 0, 20], rot(x, 90))).
    command(1, open).
}
";

/// A disc with a bore and a pin with a head beside it, the gripper closing on the pin's head.
const PIN: &str = "
shape(disc, difference(cylinder(30, 10), named(bore, cylinder(8, 14)))).
shape(pin, union(named(shaft, at(cylinder(6, 30), pose([0, 0, 15]))), named(head, at(cylinder(10, 6), pose([0, 0, 33]))))).
episode pin_by_disc {
    piece(W, disc).
    piece(P, pin).
    place(W, pose([0, 0, 5])).
    place(P, pose([60, 0, 0])).
    command(1, move_to(pose([60, 0, 33], rot(x, 180)))).
    command(2, close).
}
";

/// Write `text` as `name` in `dir`; its path as a string.
fn fixture(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// `robbie render ARGS -o OUT` on a fresh store; the output file's bytes.
fn render(dir: &Path, args: &[&str], out: &str) -> Vec<u8> {
    let out = dir.join(out).display().to_string();
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", &out]);
    let run = robbie_at(&dir.join("store"), &all);
    assert_eq!(run.code, 0, "render {args:?} failed: {}", run.stderr);
    std::fs::read(&out).unwrap()
}

fn render_svg(dir: &Path, args: &[&str]) -> String {
    String::from_utf8(render(dir, args, "out.svg")).unwrap()
}


/// The `<g class="piece">` element of piece `name` in an SVG.
fn piece_group<'a>(svg: &'a str, name: &str) -> &'a str {
    let start = svg.find(&format!(r#"<g class="piece" id="piece-{name}""#)).unwrap_or_else(|| panic!("no group for {name}"));
    let len = svg[start..].find("</g>").unwrap();
    &svg[start..start + len]
}

#[test]
fn golden_svgs_of_small_scenes() {
    let dir = scratch();
    let hidden = fixture(dir.path(), "hidden.robbie", HIDDEN);
    let socket = fixture(dir.path(), "socket.robbie", SOCKET);
    let pin = fixture(dir.path(), "pin.robbie", PIN);
    golden("hidden_front.svg", &render_svg(dir.path(), &[&hidden, "--view", "front"]));
    golden("socket_front.svg", &render_svg(dir.path(), &[&socket, "--view", "front"]));
    golden("socket_iso.svg", &render_svg(dir.path(), &[&socket, "--view", "iso"]));
    golden("pin_top_step0.svg", &render_svg(dir.path(), &[&pin, "--view", "top", "--step", "0"]));
    golden("pin_iso_step2.svg", &render_svg(dir.path(), &[&pin, "--view", "iso", "--step", "2"]));
}

#[test]
fn golden_svgs_of_the_papers_final_state() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    golden("fig4_step19_iso.svg", &render_svg(dir.path(), &[&fig4, "--step", "19"]));
    golden("fig4_step19_front.svg", &render_svg(dir.path(), &[&fig4, "--step", "19", "--view", "front"]));
    // no --step: after the last command
    assert_eq!(render_svg(dir.path(), &[&fig4]), render_svg(dir.path(), &[&fig4, "--step", "19"]));
}

#[test]
fn svg_output_is_byte_stable_across_runs() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    for view in ["iso", "front", "top", "side"] {
        let a = render_svg(dir.path(), &[&fig4, "--step", "7", "--view", view]);
        let b = render_svg(dir.path(), &[&fig4, "--step", "7", "--view", view]);
        assert_eq!(a, b, "{view}");
    }
}

#[test]
fn a_piece_hidden_behind_another_draws_no_edge_and_no_label() {
    let dir = scratch();
    let hidden = fixture(dir.path(), "hidden.robbie", HIDDEN);
    let svg = render_svg(dir.path(), &[&hidden, "--view", "front"]);
    let small = piece_group(&svg, "Small");
    assert!(!small.contains("<path"), "the hidden block draws:\n{small}");
    assert!(!svg.contains(">Small</text>"));
    assert!(piece_group(&svg, "Big").contains(r#"<path class="edges""#));
    assert!(svg.contains(">Big</text>"));
    // from the side both are seen
    let side = render_svg(dir.path(), &[&hidden, "--view", "side"]);
    assert!(piece_group(&side, "Small").contains(r#"<path class="edges""#));
}

/// The same block with a square socket (16 x 16, cut by a block) facing -Y.
const SQUARE_SOCKET: &str = "
shape(square_cup, difference(block(40, 40, 40), named(socket, at(block(16, 16, 24), pose([0, 0, 12]))))).
episode square_socket_front {
    piece(S, square_cup).
    place(S, pose([0, 0, 20], rot(x, 90))).
    command(1, open).
}
";

#[test]
fn a_socket_opening_toward_the_viewer_is_drawn() {
    // (scene, arcs, lines): a round socket's rim and floor are each a full circle of four
    // arcs; a square socket's rim and floor each four sides (its walls, seen end-on, are points)
    for (text, arcs, lines) in [(SOCKET, 8, 0), (SQUARE_SOCKET, 0, 8)] {
        let dir = scratch();
        let socket = fixture(dir.path(), "socket.robbie", text);
        let front = render_svg(dir.path(), &[&socket, "--view", "front"]);
        let g = piece_group(&front, "S");
        let features = g.split(r#"<path class="features""#).nth(1).unwrap_or_else(|| panic!("no features drawn:\n{g}"));
        let features = &features[..features.find("/>").unwrap_or(features.len())];
        assert_eq!((features.matches('C').count(), features.matches('L').count()), (arcs, lines), "{features}");
        // seen from behind (the side view looks at +X; the socket faces -Y) nothing of it shows
        let side = render_svg(dir.path(), &[&socket, "--view", "side"]);
        assert!(!piece_group(&side, "S").contains("features"));
    }
}

#[test]
fn png_output_is_a_png_of_the_svgs_size() {
    let dir = scratch();
    let pin = fixture(dir.path(), "pin.robbie", PIN);
    let png = render(dir.path(), &[&pin, "--view", "iso"], "out.png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
    assert_eq!(width, 800);
    let svg = render_svg(dir.path(), &[&pin, "--view", "iso"]);
    let height: f64 = svg.split("height=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap();
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), height.round() as u32);
}

#[test]
fn render_errors_name_what_is_wrong() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    let store = dir.path().join("store");
    let out = |name: &str| dir.path().join(name).display().to_string();
    // a mistake on the command line is a usage error (exit 2); a file that cannot be written is not
    let r = robbie_at(&store, &["render", &fig4, "-o", &out("x.txt")]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("unknown output extension `.txt`"), "{}", r.stderr);
    let r = robbie_at(&store, &["render", &fig4, "--step", "25", "-o", &out("x.svg")]);
    assert_eq!(r.code, 2, "a step out of range, like `why fig4 25`");
    assert!(r.stderr.contains("step 25 is beyond the episode's 19 command(s)"), "{}", r.stderr);
    let r = robbie_at(&store, &["render", &fig4, "-o", &out("no/such/dir/x.svg")]);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("cannot write"), "{}", r.stderr);
    let r = robbie_at(&store, &["render", &fig4, "--storyboard", "-o", &out("x.svg")]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains(".html"), "{}", r.stderr);
    let r = robbie_at(&store, &["render", &fig4, "--view", "bottom", "-o", &out("x.svg")]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(!dir.path().join("x.svg").exists());
}

#[test]
fn a_stored_episode_renders_like_its_file() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", &fig4]).code, 0);
    assert_eq!(render_svg(dir.path(), &["fig4", "--step", "3"]), render_svg(dir.path(), &[&fig4, "--step", "3"]));
}

/// The paper's episode, read through the library.
fn fig4() -> robbie::Episode {
    let (file, text) = robbie::embedded::DOMAIN;
    let domain = robbie::Doc::parse(file, text).unwrap();
    let path = repo_file("facts/paper/fig4.robbie");
    let doc = robbie::Doc::parse(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
    let globals = robbie::knowledge_srcs(&[&domain]);
    robbie::episode_of(&doc, &globals, "fig4").unwrap()
}

#[test]
fn a_storyboard_has_a_frame_per_state_and_captions_with_reasons() {
    let ep = fig4();
    let mut reasons = vec![None; ep.commands.len()];
    reasons[17] = Some("the guarded move <inserts> the peg".to_string());
    let html = robbie::storyboard(&ep, &reasons, robbie::View::Iso).unwrap();
    for i in 0..=19 {
        assert!(html.contains(&format!(r#"id="frame-{i}""#)), "frame {i}");
    }
    assert!(!html.contains(r#"id="frame-20""#));
    assert_eq!(html.matches("<svg ").count(), 20);
    assert!(html.contains("why: the guarded move &lt;inserts&gt; the peg"));
    assert_eq!(html.matches(r#"class="reason""#).count(), 1);
    assert!(html.contains(r#"<span class="command">18. "#));
    assert!(html.contains("outcome: done"));
    // stepping changes the picture: the start differs from the state after the first move
    let figures: Vec<&str> = html.split("<figure").skip(1).map(|f| f.split("<figcaption>").next().unwrap_or("")).collect();
    assert_eq!(figures.len(), 20);
    let picture = |i: usize| figures[i].split_once('>').map(|(_, svg)| svg).unwrap_or("");
    assert_ne!(picture(0), picture(1), "a move_to moves the gripper");
    assert_ne!(picture(2), picture(3), "a held piece moves with the gripper");
    // self-contained: nothing is fetched
    for needle in ["src=", "href=", "url(", "@import", "https:"] {
        assert!(!html.contains(needle), "the storyboard refers to {needle}");
    }
    let too_many = vec![None; ep.commands.len() + 1];
    assert!(robbie::storyboard(&ep, &too_many, robbie::View::Iso).is_err());
}

/// Run `cmd` for at most `limit`; its stdout and stderr.
fn run_with_timeout(cmd: &mut std::process::Command, limit: Duration) -> (String, String) {
    use std::io::Read;
    let mut child = cmd.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().expect("chromium starts");
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    (t_out.join().unwrap(), t_err.join().unwrap())
}

/// Headless Chromium dumping the DOM of `url`, with a profile of its own and no network
/// chatter; `extra` flags before the URL.
fn headless(chromium: &std::path::Path, profile: &std::path::Path, url: &str, extra: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(chromium);
    c.args(["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"])
        .args(extra)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--dump-dom", url]);
    c
}

#[test]
fn the_storyboard_steps_in_headless_chromium_without_errors() {
    let chromium = PathBuf::from("/usr/bin/chromium");
    if !chromium.exists() {
        assert!(std::env::var_os("CI").is_none(), "CI is set but {} is missing (.ci/run installs it)", chromium.display());
        eprintln!("note: {} is absent; the storyboard's browser test did not run", chromium.display());
        return;
    }
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    render(dir.path(), &[&fig4, "--storyboard"], "story.html");
    let page = dir.path().join("story.html");
    let profile = dir.path().join("profile");
    let (dom, stderr) = run_with_timeout(
        &mut headless(&chromium, &profile, &format!("file://{}#selftest", page.display()), &["--enable-logging=stderr", "--v=0"]),
        Duration::from_secs(120),
    );
    let report = dom
        .split(r#"<pre id="selftest">"#)
        .nth(1)
        .and_then(|s| s.split("</pre>").next())
        .unwrap_or_else(|| panic!("no self-test report in the page; stderr:\n{stderr}\nDOM:\n{}", &dom[..dom.len().min(2000)]));
    let line = |key: &str| {
        report.lines().find_map(|l| l.strip_prefix(&format!("{key} "))).unwrap_or_else(|| panic!("no `{key}` in\n{report}")).to_string()
    };
    assert_eq!(line("errors"), "0", "script errors:\n{report}");
    assert_eq!(line("frames"), "20");
    let seen: Vec<String> = line("seen").split(' ').map(String::from).collect();
    let expected: Vec<String> = (0..20).map(|i| format!("frame-{i}")).collect();
    assert_eq!(seen, expected, "Next shows each frame in turn, one at a time");
    assert_eq!(line("left"), "frame-18", "the Left arrow steps back");
    assert_eq!(line("right"), "frame-19", "the Right arrow steps forward");
    assert_eq!(line("prev"), "frame-18", "Prev steps back");
    assert!(report.ends_with("end"), "{report}");
    // a deep link opens the state after command 7, and only it
    let (deep, stderr) = run_with_timeout(
        &mut headless(&chromium, &profile, &format!("file://{}#step=7", page.display()), &[]),
        Duration::from_secs(120),
    );
    let shown: Vec<&str> = deep
        .split("<figure ")
        .skip(1)
        .filter(|f| !f[..f.find('>').unwrap_or(0)].contains("hidden"))
        .filter_map(|f| f.split(r#"id=""#).nth(1).and_then(|s| s.split('"').next()))
        .collect();
    assert_eq!(shown, vec!["frame-7"], "#step=7 shows the state after command 7; stderr:\n{stderr}");
    assert!(deep.contains("after command 7 (8 of 20)"), "the counter follows the link");
    assert!(!stderr.contains("Uncaught"), "console errors:\n{stderr}");
}

#[test]
fn the_cli_storyboard_shows_why_each_command_is_there_when_the_episode_can_be_explained() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    let html = String::from_utf8(render(dir.path(), &[&fig4, "--storyboard"], "fig4.html")).unwrap();
    assert_eq!(html.matches(r#"class="reason">why: "#).count(), 19, "a reason under every command");
    assert!(html.contains(r#"class="reason">why: needed"#));
    // an episode without a goal has nothing to explain: commands and outcomes only
    let pin = fixture(dir.path(), "pin.robbie", PIN);
    let html = String::from_utf8(render(dir.path(), &[&pin, "--storyboard"], "pin.html")).unwrap();
    assert!(!html.contains(r#"class="reason""#));
    assert_eq!(html.matches(r#"class="outcome""#).count(), 2);
    let r = robbie_at(&dir.path().join("store"), &["render", &pin, "--storyboard", "--step", "1", "-o", &dir.path().join("x.html").display().to_string()]);
    assert_ne!(r.code, 0);
    assert!(r.stderr.contains("--step does not apply to a storyboard"), "{}", r.stderr);
}

/// The numbers of an SVG path's `d` (M, L and C points), as points.
fn path_points(d: &str) -> Vec<[f64; 2]> {
    d.split(|c: char| c.is_ascii_alphabetic() || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .filter_map(|t| {
            let (x, y) = t.split_once(',')?;
            Some([x.parse().ok()?, y.parse().ok()?])
        })
        .collect()
}

/// Every point of every piece's outline (`<path d>` inside `<g class="piece">`).
fn piece_points(svg: &str) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for g in svg.split(r#"<g class="piece""#).skip(1) {
        let g = &g[..g.find("</g>").unwrap()];
        for d in g.split(r#" d=""#).skip(1) {
            out.extend(path_points(&d[..d.find('"').unwrap()]));
        }
    }
    out
}

/// Each label's box, from its `data-box`.
fn label_boxes(svg: &str) -> Vec<(String, [f64; 4])> {
    svg.split(r#"data-box=""#)
        .skip(1)
        .map(|t| {
            let nums: Vec<f64> = t[..t.find('"').unwrap()].split(' ').map(|n| n.parse().unwrap()).collect();
            let name = t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].to_string();
            (name, [nums[0], nums[1], nums[2], nums[3]])
        })
        .collect()
}

fn view_box(svg: &str) -> [f64; 4] {
    let t = &svg[svg.find(r#"viewBox=""#).unwrap() + 9..];
    let v: Vec<f64> = t[..t.find('"').unwrap()].split(' ').map(|n| n.parse().unwrap()).collect();
    [v[0], v[1], v[2], v[3]]
}

#[test]
fn labels_sit_off_every_outline_apart_and_the_pieces_fill_the_picture() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    let axle = repo_file("facts/examples/axle.robbie");
    for (file, step, view) in [(&fig4, "0", "iso"), (&fig4, "9", "iso"), (&fig4, "19", "front"), (&fig4, "19", "top"), (&axle, "0", "iso"), (&axle, "6", "side")] {
        let svg = render_svg(dir.path(), &[file, "--step", step, "--view", view]);
        let what = format!("{file} step {step} {view}");
        let boxes = label_boxes(&svg);
        assert!(!boxes.is_empty(), "{what}: no labels");
        let points = piece_points(&svg);
        for (name, b) in &boxes {
            assert!(
                !points.iter().any(|p| p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3]),
                "{what}: label {name} lies on an outline"
            );
        }
        for (i, (n, a)) in boxes.iter().enumerate() {
            for (m, b) in &boxes[i + 1..] {
                assert!(a[2] < b[0] || b[2] < a[0] || a[3] < b[1] || b[3] < a[1], "{what}: labels {n} and {m} overlap");
            }
        }
        // the pieces span at least half the picture: its width in the iso view (the demo's), its
        // longer side in the others (a scene deep along y is tall from the top)
        let vb = view_box(&svg);
        let extent = |k: usize| points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[k]), hi.max(p[k])));
        let ((x0, x1), (y0, y1)) = (extent(0), extent(1));
        let share = if view == "iso" { (x1 - x0) / vb[2] } else { ((x1 - x0) / vb[2]).max((y1 - y0) / vb[3]) };
        assert!(share >= 0.5, "{what}: the pieces span {:.0}% of the picture", 100.0 * share);
        assert!(svg.contains(r#"<g class="scale""#) && svg.contains(r#"<g class="triad""#), "{what}: no scale bar or triad");
    }
}

#[test]
fn the_held_piece_is_highlighted() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    // after command 9 the gripper holds D (it closed on it at 8 and lifted it)
    let svg = render_svg(dir.path(), &[&fig4, "--step", "9"]);
    let held: Vec<&str> = svg.split(r#"<g class="piece""#).skip(1).filter(|g| g[..g.find("</g>").unwrap()].contains(r##"class="edges" stroke="#c05000""##)).collect();
    assert_eq!(held.len(), 1, "exactly one piece highlighted");
    let start = render_svg(dir.path(), &[&fig4, "--step", "0"]);
    assert!(!start.contains("#c05000"), "nothing is held at the start");
}

/// The pieces an SVG marks as moved by the command before it (`data-moved`), by name.
fn moved_pieces(svg: &str) -> Vec<String> {
    svg.split(r#"<g class="piece""#).skip(1).filter(|g| g[..g.find('>').unwrap()].contains(r#"data-moved="true""#)).map(|g| {
        let at = g.find("data-piece=\"").unwrap() + "data-piece=\"".len();
        g[at..at + g[at..].find('"').unwrap()].to_string()
    }).collect()
}

#[test]
fn the_piece_the_command_moves_is_highlighted_in_pictures_and_the_storyboard() {
    let dir = scratch();
    let fig4 = repo_file("facts/paper/fig4.robbie");
    let ep = robbie::Doc::parse(&fig4, &std::fs::read_to_string(&fig4).unwrap()).unwrap();
    let ep = robbie::Robbie::in_memory().unwrap().episode_of(&ep, "fig4").unwrap();
    let (_, steps) = robbie::replay(&ep).unwrap();
    assert!(moved_pieces(&render_svg(dir.path(), &[&fig4, "--step", "0"])).is_empty(), "nothing is moved at the start");
    let mut seen_moves = 0;
    for (k, cmd) in ep.command_text.iter().enumerate() {
        let step = k + 1;
        let svg = render_svg(dir.path(), &[&fig4, "--step", &step.to_string()]);
        let moved = moved_pieces(&svg);
        let held_before = if k == 0 { None } else { steps[k - 1].0.holding };
        let motion = cmd.starts_with("move_to") || cmd.starts_with("translate") || cmd.starts_with("rotate");
        match held_before {
            // a motion carrying a piece moves it, and it is drawn heavier and orange
            Some(p) if motion => {
                let name = ep.world.name(p).to_string();
                assert!(moved.contains(&name), "step {step} ({cmd}): {name} is carried but not marked: {moved:?}");
                let g = piece_group(&svg, &name);
                assert!(g.contains(r##"class="edges" stroke="#c05000""##), "step {step}: {g}");
                seen_moves += 1;
            }
            // closing on a piece does not move it; nor does a motion with empty fingers here
            _ if cmd == "close" || motion => assert!(moved.is_empty(), "step {step} ({cmd}): {moved:?} marked as moved"),
            _ => {}
        }
    }
    assert!(seen_moves >= 6, "only {seen_moves} carrying motions in figure 4");
    // the storyboard's frames mark the same pieces
    let html = robbie::storyboard(&ep, &[], robbie::View::Iso).unwrap();
    let frames: Vec<&str> = html.split("<svg ").skip(1).collect();
    assert_eq!(frames.len(), ep.commands.len() + 1);
    for (k, (state, _)) in steps.iter().enumerate() {
        let names: Vec<String> = state.moved.iter().map(|&p| ep.world.name(p).to_string()).collect();
        assert_eq!(moved_pieces(frames[k + 1]), names, "storyboard frame {}", k + 1);
    }
    assert!(moved_pieces(frames[0]).is_empty());
}
