//! `speculum`: the command-line front of the speculum libraries.
//!
//! Each subcommand lives in its own module under `commands/` and is a thin layer: it parses
//! arguments, calls the libraries and reports. No algorithm lives here.
#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

mod commands;
mod common;
mod flags;
mod ibl_prep;
mod out;
mod progress;
mod turntable;
mod vocab_arg;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Reflections the way real-time graphics renders them: environment maps and planar mirrors
/// on a software rasterizer, measured against a ray tracer.
#[derive(Parser)]
#[command(name = "speculum", version, about, long_about = None, propagate_version = true)]
struct Cli {
    /// Worker threads for rendering, 1 to 1024 (default: all cores).
    #[arg(long, global = true, value_name = "N",
          value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,

    /// The most memory one job may take, e.g. 8G or 512M (K, M, G, T: powers of 1024).
    /// Default: 3/4 of the memory this process can have (the machine's, its container's
    /// limit, or half of `ulimit -v`, whichever is least). A job is estimated before it
    /// allocates — meshes, maps, bakes, framebuffers, decoded images — and refused, with the
    /// estimate and the limit, when it would exceed this.
    #[arg(long, global = true, value_name = "SIZE")]
    memory_limit: Option<budget::Bytes>,

    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Rasterize a scene (the built-in default scene when none is given) to a picture.
    Render(commands::render::Args),
    /// Render frames repeatedly and print min / median / max milliseconds per frame and the
    /// peak memory.
    Bench(commands::bench::Args),
    /// Convert an environment map between layouts and file formats.
    Convert(commands::convert::Args),
    /// Filter an environment map for image-based lighting: GGX-prefiltered specular
    /// chain, diffuse irradiance and SH, DFG table.
    Ibl(commands::ibl::Args),
    /// Bake a dynamic cube map of a scene from a point and write it in any layout.
    Bake(commands::bake::Args),
    /// Ray-trace a scene: the exact reference the rasterized techniques are measured against.
    Trace(commands::trace::Args),
    /// Compare two images: PSNR, RMSE, maximum error and a heatmap.
    Diff(commands::diff::Args),
    /// Rasterize and ray-trace a scene, write both, their heatmap and a report.
    Compare(commands::compare::Args),
    /// Work with scene files (print the built-in default scene).
    Scene(commands::scene::Args),
    /// Explore a scene in a window with the software rasterizer.
    View(commands::view::Args),
}

fn main() -> ExitCode {
    // Frames free and allocate hundreds of MB each: keep it mapped between them.
    budget::keep_freed_memory();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help, the version, or a usage error: clap's own text, written without panicking.
        Err(e) => {
            let written = e
                .print()
                .and_then(|()| std::io::Write::flush(&mut std::io::stdout()));
            return match written {
                Err(err) if err.kind() != std::io::ErrorKind::BrokenPipe && !e.use_stderr() => {
                    out::errln!("error: cannot write to standard output: {err}");
                    ExitCode::FAILURE
                }
                _ => ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2)),
            };
        }
    };
    // An interrupted write leaves no temporary file behind.
    envmap::io::remove_temporaries_on_signal();
    if let Some(limit) = cli.memory_limit {
        budget::set_limit(limit.0);
    }
    let result = configure_threads(cli.threads).and_then(|()| match cli.command {
        Command::Render(args) => commands::render::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Convert(args) => commands::convert::run(args),
        Command::Ibl(args) => commands::ibl::run(args),
        Command::Bake(args) => commands::bake::run(args),
        Command::Trace(args) => commands::trace::run(args),
        Command::Diff(args) => commands::diff::run(args),
        Command::Compare(args) => commands::compare::run(args),
        Command::Scene(args) => commands::scene::run(args),
        Command::View(args) => commands::view::run(args),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that closed the pipe wants no more output: nothing went wrong.
        Err(err)
            if err
                .downcast_ref::<out::StdoutError>()
                .is_some_and(out::StdoutError::is_closed_pipe) =>
        {
            ExitCode::SUCCESS
        }
        Err(err) => {
            // A scene error shows the line it points at, with a caret.
            match common::scene_excerpt(&err) {
                Some(excerpt) => out::errln!("error: {err:#}\n{excerpt}"),
                None => out::errln!("error: {err:#}"),
            }
            ExitCode::FAILURE
        }
    }
}

/// Sets the size of rayon's global pool, which every library uses for its parallel work.
fn configure_threads(threads: Option<u16>) -> anyhow::Result<()> {
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(usize::from(n))
            .build_global()?;
    }
    Ok(())
}
