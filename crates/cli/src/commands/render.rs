//! `speculum render`.

/// Arguments of `speculum render`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum render` is not built yet")
}
