//! `speculum trace`.

/// Arguments of `speculum trace`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum trace` is not built yet")
}
