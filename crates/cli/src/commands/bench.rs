//! `speculum bench`.

/// Arguments of `speculum bench`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum bench` is not built yet")
}
