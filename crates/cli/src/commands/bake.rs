//! `speculum bake`.

/// Arguments of `speculum bake`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`speculum bake` is not built yet")
}
