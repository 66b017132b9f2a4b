//! The explanation as the store keeps it for `why`: the answers `why` reads (needed set, redundancy, crucial motions, timeline, failure, the network, what each command did) and the digest of the episode and library they were computed from.
//!
//! `explain` records them ([`answers`], with [`Explanation::digest`]); `why` reads them back
//! ([`from_answers`]) when the digest of the episode and library it is asked about is the
//! recorded one, and recomputes the explanation otherwise. The digest is FNV-1a (64 bits)
//! over the build that computed it ([`Build`]: the crate's version and the text of the
//! built-in facts compiled into it, so a robbie with other rules or schemata never reads back
//! an older one's explanation), the episode (world, commands, goal) and the library (its
//! clauses and schemata), in their debug form, which holds every field, so any change to
//! either gives another digest.

use super::{Crucial, Event, Explanation, Failure, Network, Redundant, Refusal, Support};
use crate::knowledge::Episode;
use crate::vocab::Library;

/// What `why` needs of an explanation, as stored.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Answers {
    episode: String,
    goal: String,
    achieved: bool,
    unmet: Option<String>,
    failure: Option<Failure>,
    #[serde(default)]
    refused: Vec<Refusal>,
    commands: Vec<String>,
    needed: Vec<u32>,
    not_needed: Vec<u32>,
    pieces: Vec<String>,
    goal_first_held: Option<u32>,
    keeps_goal: Vec<u32>,
    timeline: Vec<Event>,
    redundant: Vec<Redundant>,
    crucial: Vec<Crucial>,
    #[serde(default)]
    supports: Vec<Support>,
    network: Network,
    /// What each command did, in words (index 0: command 1).
    effects: Vec<String>,
}

/// What of the robbie that explains goes into the digest: its version and the built-in
/// facts it was built with (`(file, text)`: the domain and the schema library).
#[derive(Clone, Copy, Debug)]
pub struct Build<'a> {
    pub version: &'a str,
    pub builtin: &'a [(&'a str, &'a str)],
}

/// The built-in facts of this build: `facts/domain.robbie` and `facts/schemata/`.
const BUILTIN: [(&str, &str); 4] = [
    crate::embedded_files::DOMAIN,
    crate::embedded_files::SCHEMATA[0],
    crate::embedded_files::SCHEMATA[1],
    crate::embedded_files::SCHEMATA[2],
];

impl Build<'static> {
    /// This build: the crate's version and its embedded built-in facts.
    pub fn current() -> Build<'static> {
        Build { version: env!("CARGO_PKG_VERSION"), builtin: &BUILTIN }
    }
}

/// The digest of `ep` explained with `lib` by this build: equal digests, the same explanation.
pub fn digest(ep: &Episode, lib: &Library) -> String {
    digest_by(Build::current(), ep, lib)
}

/// The digest of `ep` explained with `lib` by `build`.
pub fn digest_by(build: Build<'_>, ep: &Episode, lib: &Library) -> String {
    let mut h = Fnv::default();
    h.write(b"robbie-explanation 4\0");
    h.write(format!("{}\0", build.version).as_bytes());
    for (file, text) in build.builtin {
        h.write(format!("{file}\0{}\0{text}\0", text.len()).as_bytes());
    }
    h.write(format!("{:?}\0{:?}\0{:?}\0{:?}\0", ep.world, ep.commands, ep.command_text, ep.goal).as_bytes());
    for c in lib.clauses() {
        h.write(format!("{c:?}\0").as_bytes());
    }
    for s in lib.schemata() {
        h.write(format!("{s:?}\0").as_bytes());
    }
    format!("{:016x}", h.0)
}

/// The answers of `x` to store.
pub fn answers(x: &Explanation) -> serde_json::Value {
    let a = Answers {
        episode: x.episode.clone(),
        goal: x.goal.clone(),
        achieved: x.achieved,
        unmet: x.unmet.clone(),
        failure: x.failure.clone(),
        refused: x.refused.clone(),
        commands: x.commands.clone(),
        needed: x.needed.clone(),
        not_needed: x.not_needed.clone(),
        pieces: x.pieces.clone(),
        goal_first_held: x.goal_first_held,
        keeps_goal: x.keeps_goal.clone(),
        timeline: x.timeline.clone(),
        redundant: x.redundant.clone(),
        crucial: x.crucial.clone(),
        supports: x.supports.clone(),
        network: x.network.clone(),
        effects: (1..=x.commands.len() as u32).map(|t| x.effect_of(t)).collect(),
    };
    serde_json::to_value(a).unwrap_or(serde_json::Value::Null)
}

/// The explanation `why` answers from, read back from stored answers recorded under
/// `digest` (`None` when they do not read back). It has no emulator trace, proof or joints:
/// `why` does not use them.
pub fn from_answers(v: &serde_json::Value, digest: &str) -> Option<Explanation> {
    let a: Answers = serde_json::from_value(v.clone()).ok()?;
    Some(Explanation {
        episode: a.episode,
        goal: a.goal,
        achieved: a.achieved,
        unmet: a.unmet,
        failure: a.failure,
        unmet_in_words: Vec::new(),
        refused: a.refused,
        network: a.network,
        commands: a.commands,
        needed: a.needed,
        not_needed: a.not_needed,
        pieces: a.pieces,
        observations: Vec::new(),
        goal_first_held: a.goal_first_held,
        keeps_goal: a.keeps_goal,
        timeline: a.timeline,
        redundant: a.redundant,
        crucial: a.crucial,
        supports: a.supports,
        trace: None,
        effects: a.effects,
        suggested_schemata: Vec::new(),
        joints: Vec::new(),
        goal_proof: None,
        digest: digest.to_string(),
    })
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}
