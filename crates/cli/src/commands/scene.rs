//! `speculum scene`: print the built-in default scene, or load and check a scene file and
//! summarize it. A thin front over the `scene` crate.

use crate::out::{out, outln};
use std::path::PathBuf;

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
            // An error at a key already names the file; others get its name.
            let checked = render::memory::check(&s, w, h, &Default::default(), Default::default())
                .and_then(|()| render::Renderer::new(&s).map(drop));
            if let Err(e) = checked {
                let at_key = matches!(&e, render::RenderError::Environment(env) if env.scene_error().is_some());
                return Err(if at_key {
                    e.into()
                } else {
                    anyhow::Error::new(e).context(name)
                });
            }
            outln!("{name}: ok")?;
            out!("{}", s.summary())?;
            Ok(())
        }
        // The error names file:line:column and the key; main prints the excerpt of the line.
        Err(e) => Err(e.into()),
    }
}
