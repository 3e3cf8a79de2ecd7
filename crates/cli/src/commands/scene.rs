//! `speculum scene`: print the built-in default scene, or load and check a scene file and
//! summarize it. A thin front over the `scene` crate.

use crate::out::{out, outln};
use std::path::PathBuf;

use anyhow::{Context, anyhow};

/// Arguments of `speculum scene`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// Print the built-in default scene as a scene file to copy and edit
    /// (`speculum scene --print-default > showroom.toml`).
    #[arg(long, conflicts_with = "file")]
    print_default: bool,

    /// A scene file to load, check and summarize (the built-in default scene without one).
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,

    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Load a scene file, check everything in it, and print a summary: objects with their
    /// triangle counts and materials, lights, mirrors, settings.
    Check {
        /// The scene file.
        #[arg(value_name = "FILE")]
        file: PathBuf,
    },
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.print_default {
        out!("{}", scene::DEFAULT_SCENE_TOML)?;
        return Ok(());
    }
    let file = match args.command {
        Some(Command::Check { file }) => Some(file),
        None => args.file,
    };
    let loaded = match &file {
        Some(path) => scene::load(path),
        None => Ok(scene::default_scene()),
    };
    match loaded {
        Ok(s) => {
            let name = file.as_ref().map_or_else(
                || "the built-in default scene".to_owned(),
                |p| p.display().to_string(),
            );
            // What the file names is read too: the environment image is decoded and every
            // fixed environment built, as rendering would, so "ok" means it renders.
            // The whole chain: "cannot access" alone does not say why.
            let (w, h) = s.settings.size.unwrap_or((1280, 720));
            render::memory::check(&s, w, h, &Default::default(), Default::default())
                .with_context(|| name.clone())?;
            render::Renderer::new(&s).with_context(|| name.clone())?;
            outln!("{name}: ok")?;
            out!("{}", s.summary())?;
            Ok(())
        }
        // The error names file:line:column and the key; the excerpt shows the line.
        Err(e) => Err(match e.excerpt() {
            Some(excerpt) => anyhow!("{e}\n{excerpt}"),
            None => anyhow!("{e}"),
        }),
    }
}
