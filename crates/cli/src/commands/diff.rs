//! `speculum diff`.

/// Arguments of `speculum diff`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum diff` is not built yet")
}
