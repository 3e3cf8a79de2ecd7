//! `speculum compare`.

/// Arguments of `speculum compare`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum compare` is not built yet")
}
