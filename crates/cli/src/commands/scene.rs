//! `speculum scene`.

/// Arguments of `speculum scene`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum scene` is not built yet")
}
