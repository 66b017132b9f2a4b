//! Storyboards: one self-contained HTML file with the state at the start and after every
//! command of an episode, stepped with buttons or the arrow keys, each frame captioned with
//! its command, the emulator's outcome and, when one is given, the reason for the command.
//!
//! Self-contained: the SVGs, style and script are inline and a Content-Security-Policy forbids
//! every fetch, so the file opens without a network. Opened with the `#selftest` hash, the
//! page steps through itself (buttons, then the arrow keys) and writes what it saw and any
//! script errors into `<pre id="selftest">`, for a headless browser test. `#step=N` opens the
//! state after command N (stepping keeps the address's hash up to date, so it can be shared).

use std::fmt::Write;

use super::svg::escape;
use super::{draw, replay, svg, Bounds, RenderError, SvgConfig, View};
use crate::knowledge::Episode;

/// One frame of a storyboard: the picture and its caption.
#[derive(Clone, Debug, PartialEq)]
pub struct StoryFrame {
    pub svg: String,
    /// `N. command` (none for the start).
    pub command: Option<String>,
    /// The emulator's report of the command.
    pub outcome: Option<String>,
    /// Why the command is there (from the explanation, when there is one).
    pub reason: Option<String>,
    /// The gripper after it: `open`, `closed, holding P` or `closed on nothing`.
    pub gripper: String,
}

/// The gripper's state as the caption says it.
fn gripper_text(ep: &Episode, s: &super::ArmState) -> String {
    match (s.open, s.holding) {
        (true, _) => "open".into(),
        (false, Some(p)) => format!("closed, holding {}", ep.world.name(p)),
        (false, None) => "closed on nothing".into(),
    }
}

/// The storyboard of an episode seen from `view`. `reasons[i]` (optional, may be shorter
/// than the episode) explains command i + 1.
pub fn storyboard(ep: &Episode, reasons: &[Option<String>], view: View) -> Result<String, RenderError> {
    if reasons.len() > ep.commands.len() {
        return Err(RenderError::Reasons { reasons: reasons.len(), commands: ep.commands.len() });
    }
    let (start, steps) = replay(ep)?;
    let mut drawings = vec![draw(&ep.world, &start, view)];
    drawings.extend(steps.iter().map(|(s, _)| draw(&ep.world, s, view)));
    let frame = drawings.iter().fold(Bounds::empty(), |b, d| b.union(&d.framed(super::Framing::Subject)));
    let cfg = SvgConfig { frame: Some(frame), width_px: 720.0, ..SvgConfig::default() };
    let mut frames = vec![StoryFrame { svg: svg(&drawings[0], &cfg), command: None, outcome: None, reason: None, gripper: gripper_text(ep, &start) }];
    for (i, ((state, report), d)) in steps.iter().zip(&drawings[1..]).enumerate() {
        let text = ep.command_text.get(i).cloned().unwrap_or_default();
        frames.push(StoryFrame {
            svg: svg(d, &cfg),
            command: Some(format!("{}. {text}", i + 1)),
            outcome: Some(report.to_string()),
            reason: reasons.get(i).cloned().flatten(),
            gripper: gripper_text(ep, state),
        });
    }
    Ok(html(&format!("episode {}", ep.name), &frames))
}

/// The HTML page of a list of frames.
pub(crate) fn html(title: &str, frames: &[StoryFrame]) -> String {
    let mut s = String::new();
    let title = escape(title);
    let _ = write!(
        s,
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; style-src 'unsafe-inline'; script-src 'unsafe-inline'">
<title>robbie storyboard: {title}</title>
<style>
body {{ font-family: "DejaVu Sans", Verdana, sans-serif; margin: 1em auto; max-width: 760px; color: #111; }}
nav {{ display: flex; gap: 1em; align-items: center; margin: 0.5em 0; }}
figure {{ margin: 0; }}
figure svg {{ width: 100%; height: auto; border: 1px solid #ccc; }}
figcaption {{ margin-top: 0.4em; line-height: 1.4; }}
figcaption span {{ display: block; }}
.command {{ font-family: "DejaVu Sans Mono", monospace; font-weight: bold; }}
.outcome {{ color: #333; }}
.reason {{ color: #1d4f91; white-space: pre-line; }}
</style>
</head>
<body>
<h1>{title}</h1>
<nav><button id="prev" type="button">&larr; Prev</button><span id="counter"></span><button id="next" type="button">Next &rarr;</button><span>(or the Left and Right arrow keys)</span></nav>
<main>
"#
    );
    for (i, f) in frames.iter().enumerate() {
        let hidden = if i == 0 { "" } else { " hidden" };
        let _ = writeln!(s, r#"<figure class="frame" id="frame-{i}" data-step="{i}"{hidden}>"#);
        // ids are unique in a page: each frame's piece groups get the frame's prefix
        s.push_str(&f.svg.replace(r#" id="piece-"#, &format!(r#" id="f{i}-piece-"#)));
        s.push_str("<figcaption>");
        match &f.command {
            Some(c) => {
                let _ = write!(s, r#"<span class="command">{}</span>"#, escape(c));
            }
            None => s.push_str(r#"<span class="command">start</span>"#),
        }
        if let Some(o) = &f.outcome {
            let _ = write!(s, r#"<span class="outcome">outcome: {}</span>"#, escape(o));
        }
        let _ = write!(s, r#"<span class="gripper">gripper: {}</span>"#, escape(&f.gripper));
        if let Some(r) = &f.reason {
            let _ = write!(s, r#"<span class="reason">why: {}</span>"#, escape(r));
        }
        s.push_str("</figcaption>\n</figure>\n");
    }
    s.push_str(SCRIPT);
    s
}

/// The page's script: stepping, and the `#selftest` run.
const SCRIPT: &str = r##"</main>
<pre id="selftest" hidden></pre>
<script>
(function () {
  "use strict";
  var errors = [];
  window.addEventListener("error", function (e) { errors.push(String(e.message)); });
  var consoleError = console.error;
  console.error = function () { errors.push(Array.prototype.join.call(arguments, " ")); consoleError.apply(console, arguments); };
  var frames = document.querySelectorAll("figure.frame");
  var prev = document.getElementById("prev");
  var next = document.getElementById("next");
  var counter = document.getElementById("counter");
  var current = 0;
  var selftest = window.location.hash === "#selftest";
  function show(i) {
    current = Math.max(0, Math.min(frames.length - 1, i));
    for (var k = 0; k < frames.length; k++) { frames[k].hidden = k !== current; }
    counter.textContent = (current === 0 ? "start" : "after command " + current) + " (" + (current + 1) + " of " + frames.length + ")";
    prev.disabled = current === 0;
    next.disabled = current === frames.length - 1;
    if (!selftest) { try { history.replaceState(null, "", "#step=" + current); } catch (e) { /* a page without history */ } }
  }
  function shown() {
    var ids = [];
    for (var k = 0; k < frames.length; k++) { if (!frames[k].hidden) { ids.push(frames[k].id); } }
    return ids.join(",");
  }
  prev.addEventListener("click", function () { show(current - 1); });
  next.addEventListener("click", function () { show(current + 1); });
  document.addEventListener("keydown", function (e) {
    if (e.key === "ArrowLeft") { show(current - 1); e.preventDefault(); }
    else if (e.key === "ArrowRight") { show(current + 1); e.preventDefault(); }
  });
  // a deep link: #step=N opens the state after command N
  var deep = /^#step=(\d+)$/.exec(window.location.hash);
  show(deep ? parseInt(deep[1], 10) : 0);
  if (selftest) {
    var seen = [shown()];
    for (var i = 1; i < frames.length; i++) { next.click(); seen.push(shown()); }
    document.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowLeft" }));
    var left = shown();
    document.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowRight" }));
    var right = shown();
    prev.click();
    var back = shown();
    var out = document.getElementById("selftest");
    out.textContent = "frames " + frames.length + "\nseen " + seen.join(" ") + "\nleft " + left + "\nright " + right +
      "\nprev " + back + "\nerrors " + errors.length + (errors.length ? "\n" + errors.join("\n") : "") + "\nend";
    out.hidden = false;
  }
})();
</script>
</body>
</html>
"##;
