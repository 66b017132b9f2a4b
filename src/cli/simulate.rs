//! `robbie simulate`: TEMPORARY until the emulator lands.
use super::CliError;
pub fn run(_ep: &robbie::Episode, _json: bool) -> Result<(), CliError> {
    Err(anyhow::anyhow!("simulate is not built yet").into())
}
