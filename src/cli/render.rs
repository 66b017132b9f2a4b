//! `robbie render`: draws an episode's state at one step as SVG or PNG, or its storyboard as
//! HTML with each command's reason from the explanation (`robbie why`) when there is one.

use super::input::{open_reader, resolve_episode};
use super::CliError;
use anyhow::anyhow;
use robbie::{Doc, Episode, Robbie, SvgConfig, View};
use std::path::{Path, PathBuf};

/// What to draw and where.
pub struct Request {
    pub step: Option<usize>,
    pub view: String,
    pub storyboard: bool,
    pub out: PathBuf,
    pub format: Option<String>,
    pub fit: String,
    pub width: u32,
    pub json: bool,
}

/// Where the PNG labels' font is looked for (Debian's fonts-dejavu-core puts it in the first).
const FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/local/share/fonts/DejaVuSans.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

pub fn run(store: &Path, target: &str, which: Option<&str>, req: &Request) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let (ep, file) = resolve_episode(&robbie, target, which)?;
    let done = draw(&robbie, &ep, file.as_ref(), req);
    robbie.kb().flush()?;
    done
}

fn draw(robbie: &Robbie, ep: &Episode, file: Option<&Doc>, req: &Request) -> Result<(), CliError> {
    let view = View::from_name(&req.view).ok_or_else(|| anyhow!("unknown view `{}` (iso, front, top, side)", req.view))?;
    let ext = match (&req.format, super::input::is_stdio(&req.out)) {
        (Some(f), _) => f.clone(),
        (None, true) if req.storyboard => "html".into(),
        (None, true) => "svg".into(),
        (None, false) => req.out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default(),
    };
    let fit = robbie::Framing::from_name(&req.fit).ok_or_else(|| anyhow!("unknown --fit `{}` (pieces, table)", req.fit))?;
    let bytes: Vec<u8> = match ext.as_str() {
        "html" | "htm" => {
            if req.step.is_some() {
                return Err(CliError::Usage("--step does not apply to a storyboard, which shows every step".into()));
            }
            let reasons = super::progress::during(format!("explaining {}", ep.name), || reasons(robbie, ep, file))?;
            super::progress::during(format!("drawing the storyboard of {} ({} steps)", ep.name, ep.commands.len() + 1), || robbie::storyboard(ep, &reasons, view)).map_err(anyhow::Error::from)?.into_bytes()
        }
        "svg" | "png" if req.storyboard => {
            return Err(CliError::Usage("a storyboard is an HTML file: give -o with a .html name".into()));
        }
        "svg" | "png" => {
            let step = req.step.unwrap_or(ep.commands.len());
            if step > ep.commands.len() {
                // a number on the command line out of range, as `robbie why` says of a command
                return Err(CliError::Usage(format!("episode {}: {}", ep.name, robbie::RenderError::StepBeyond { step, commands: ep.commands.len() })));
            }
            let state = robbie::state_at(ep, step).map_err(|e| anyhow!("episode {}: {e}", ep.name))?;
            let drawing = robbie::draw(&ep.world, &state, view);
            let cfg = SvgConfig { width_px: req.width as f64, fit, ..SvgConfig::default() };
            if ext == "svg" {
                robbie::svg(&drawing, &cfg).into_bytes()
            } else {
                let font = find_font()?;
                robbie::png(&drawing, &cfg, &font).map_err(anyhow::Error::from)?
            }
        }
        "" => return Err(CliError::Usage(format!("{} has no extension: use .svg, .png or .html", req.out.display()))),
        other => return Err(CliError::Usage(format!("unknown output extension `.{other}` of {}: use .svg, .png or .html", req.out.display()))),
    };
    super::input::write_out(&req.out, &bytes)?;
    if req.json {
        super::json::print(serde_json::json!({
            "episode": ep.name,
            "file": req.out.display().to_string(),
            "kind": if matches!(ext.as_str(), "html" | "htm") { "html" } else { ext.as_str() },
            "view": view.to_string(),
            "step": if matches!(ext.as_str(), "html" | "htm") { None } else { Some(req.step.unwrap_or(ep.commands.len())) },
            "bytes": bytes.len(),
        }));
    } else if !super::input::is_stdio(&req.out) {
        eprintln!("wrote {} ({} view, {} bytes)", req.out.display(), view, bytes.len());
    }
    Ok(())
}

/// Why each command is there, from the explanation with the store's library (and the
/// file's own clauses); none when the episode cannot be explained (no goal, say), with a note.
/// The explanation is not stored: rendering changes nothing.
fn reasons(robbie: &Robbie, ep: &Episode, file: Option<&Doc>) -> Result<Vec<Option<String>>, CliError> {
    let lib = robbie.library(file)?;
    match robbie::explain(ep, &lib, robbie::ExplainConfig::default()) {
        Ok(x) => Ok((1..=ep.commands.len() as u32)
            .map(|t| {
                x.why_command(t).map(|w| {
                    let mut text = String::from(if w.needed { "needed" } else { "not needed" });
                    for step in &w.chain {
                        text.push('\n');
                        text.push_str(&step.text);
                    }
                    text
                })
            })
            .collect()),
        Err(e) => {
            eprintln!("note: the storyboard has no reasons: {e}");
            Ok(vec![None; ep.commands.len()])
        }
    }
}

/// The font for PNG labels: `ROBBIE_FONT`, else the first of [`FONTS`] that exists.
pub fn find_font() -> Result<Vec<u8>, CliError> {
    let candidates: Vec<PathBuf> = std::env::var_os("ROBBIE_FONT")
        .map(PathBuf::from)
        .into_iter()
        .chain(FONTS.iter().map(PathBuf::from))
        .collect();
    for c in &candidates {
        if let Ok(bytes) = std::fs::read(c) {
            return Ok(bytes);
        }
    }
    Err(anyhow!(
        "no font for the PNG labels: set ROBBIE_FONT to a .ttf file or install DejaVu Sans (Debian: apt-get install fonts-dejavu-core); looked for {}",
        FONTS[0]
    )
    .into())
}
