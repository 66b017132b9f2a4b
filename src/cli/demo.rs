//! `robbie demo`: TEMPORARY until the emulator lands.
use super::CliError;
pub fn run(_kb: &robbie::Kb, _dir: &std::path::Path) -> Result<(), CliError> {
    Err(anyhow::anyhow!("demo is not built yet").into())
}
