//! `speculum convert`.

/// Arguments of `speculum convert`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum convert` is not built yet")
}
