//! The image-based lighting a scene's `pbr` materials (or its `[environment] ibl`) need:
//! made before the first frame, from the on-disk cache when it is there, with a note on
//! where it came from. Every subcommand that rasterizes shares the flags.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use render::Renderer;
use scene::ibl_cache::IblCache;

use crate::common::duration;
use crate::out::errln;
use crate::progress::Bar;
use envmap::Progress;

/// `--no-cache` and `--cache-dir`, the same on every subcommand that rasterizes.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct CacheArgs {
    /// Filter the environment for image-based lighting afresh, neither reading nor writing
    /// the cache.
    #[arg(long)]
    pub no_cache: bool,
    /// The folder of the image-based lighting cache [default: $SPECULUM_CACHE_DIR, else
    /// $XDG_CACHE_HOME/speculum, else ~/.cache/speculum].
    #[arg(long, value_name = "DIR", conflicts_with = "no_cache")]
    pub cache_dir: Option<PathBuf>,
}

impl CacheArgs {
    /// The cache these flags name.
    pub fn cache(&self) -> IblCache {
        if self.no_cache {
            IblCache::disabled()
        } else if let Some(dir) = &self.cache_dir {
            IblCache::at(dir)
        } else {
            IblCache::from_env()
        }
    }
}

/// Makes the scene's image-based lighting when it has `pbr` materials or `[environment]
/// ibl` (from the cache when it is there) and, unless `quiet`, says where it came from.
pub fn prepare_ibl(
    renderer: &Renderer,
    args: &CacheArgs,
    quiet: bool,
    bar: Option<&Bar>,
) -> Result<()> {
    let cache = args.cache();
    if let Some(bar) = bar {
        bar.phase("filtering the environment for image-based lighting");
    }
    let t = Instant::now();
    let Some((ibl, from)) = renderer.environment().ibl(&cache)? else {
        return Ok(());
    };
    if quiet {
        return Ok(());
    }
    let what = format!(
        "image-based lighting: {} levels from {1}x{1}",
        ibl.specular.level_count(),
        ibl.specular.size()
    );
    let note = match from {
        scene::IblProvenance::Memory => format!("{what}, already made"),
        scene::IblProvenance::Cache(p) => format!("{what}, read from {}", p.display()),
        scene::IblProvenance::Computed { cached: Ok(p) } => format!(
            "{what}, filtered in {} and cached in {}",
            duration(t.elapsed()),
            p.display()
        ),
        scene::IblProvenance::Computed { cached: Err(_) } if args.no_cache => {
            format!("{what}, filtered in {} (--no-cache)", duration(t.elapsed()))
        }
        scene::IblProvenance::Computed { cached: Err(why) } => format!(
            "{what}, filtered in {} (not cached: {why})",
            duration(t.elapsed())
        ),
    };
    let say = || errln!("note: {note}");
    match bar {
        Some(bar) => bar.suspend(say),
        None => say(),
    }
    Ok(())
}
