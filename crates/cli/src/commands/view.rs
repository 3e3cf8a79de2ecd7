//! `speculum view`.

/// Arguments of `speculum view`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum view` is not built yet")
}
