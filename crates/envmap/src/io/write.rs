//! Writing files so that a failure or an interrupt never destroys an old file or leaves a
//! half-written one.
//!
//! - Every file is written to a temporary file beside its destination and renamed onto it
//!   only when complete; a set of files ([`FileSet`]) is renamed into place only when every
//!   file of the set was written.
//! - What a destination may be: a regular file (replaced), nothing (created), or a symlink,
//!   which is written through to the file it points to (as `cp` and shell redirection do).
//!   A folder, device, pipe or socket is refused before anything is written. A file with
//!   several hard links is replaced by a new file under the name given: its other names keep
//!   the old contents (the rename that makes the write atomic cannot keep them linked).
//! - Temporary files are named `.NAME.XXXXXX.tmp` with NAME cut to 32 bytes, so any legal
//!   destination name has a legal temporary name; [`remove_temporaries_on_signal`] makes an
//!   interrupted process delete the ones it still holds.

use std::fs::File;
use std::io::{Error, ErrorKind, Write};
use std::path::{Path, PathBuf};

use crate::error::{EnvMapError, Result};

/// How many levels of symlinks are followed (Linux's own limit).
const MAX_SYMLINK_DEPTH: usize = 40;

/// The longest piece of the destination's name kept in a temporary file's name: with the
/// dots, six random characters and `.tmp` the temporary name stays under 45 bytes.
const TEMP_NAME_BYTES: usize = 32;

/// Where a write to `path` lands, checked: `path` itself or, through any symlinks, the file
/// they point to; it must be a regular file or not exist yet. A folder, device, pipe or
/// socket is refused with an error naming `path` and saying what it is.
pub fn check_destination(path: &Path) -> Result<PathBuf> {
    let target = follow_symlinks(path)?;
    let meta = match std::fs::symlink_metadata(&target) {
        Ok(m) => m,
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(target),
        Err(e) => return Err(EnvMapError::io(path, e)),
    };
    if meta.is_file() {
        return Ok(target);
    }
    let what = if meta.is_dir() {
        "a folder"
    } else {
        special_file_kind(&meta)
    };
    let through = if target != path {
        format!(" (through a symlink, {})", target.display())
    } else {
        String::new()
    };
    Err(EnvMapError::InvalidArgument(format!(
        "{}: is {what}{through}, not a regular file; outputs replace only regular files, \
         so name a file path instead",
        path.display()
    )))
}

#[cfg(unix)]
fn special_file_kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_block_device() || t.is_char_device() {
        "a device"
    } else if t.is_fifo() {
        "a named pipe"
    } else if t.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_file_kind(_: &std::fs::Metadata) -> &'static str {
    "a special file"
}

/// `path` with every symlink in its last component followed (a missing file ends the
/// chain: writing creates it).
fn follow_symlinks(path: &Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_SYMLINK_DEPTH {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p).map_err(|e| EnvMapError::io(path, e))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(EnvMapError::io(
        path,
        Error::other(format!(
            "more than {MAX_SYMLINK_DEPTH} levels of symbolic links"
        )),
    ))
}

/// Files written all-or-nothing: each [`FileSet::add`] checks its destination and writes a
/// complete temporary file beside it; [`FileSet::commit`] renames them all into place. A
/// failure before the commit (or dropping the set) removes the temporaries and leaves every
/// old file as it was. (The renames themselves are atomic one by one; only a failure between
/// two of them, which the checks make as unlikely as the file system allows, would leave a
/// mix.)
#[derive(Default)]
pub struct FileSet {
    staged: Vec<Staged>,
}

struct Staged {
    /// The path as given, for messages and the list of files written.
    shown: PathBuf,
    /// Where it lands (symlinks followed).
    target: PathBuf,
    tmp: Temp,
}

impl FileSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Checks every destination of a set ([`check_destination`]) before any work is done,
    /// so that a bad one fails before a long render or conversion rather than after it.
    pub fn check_all<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<()> {
        for p in paths {
            check_destination(p)?;
        }
        Ok(())
    }

    /// Adds `path` to the set: `write` fills its temporary file.
    pub fn add(&mut self, path: &Path, write: impl FnOnce(&mut File) -> Result<()>) -> Result<()> {
        let target = check_destination(path)?;
        if let Some(twice) = self.staged.iter().find(|s| s.target == target) {
            return Err(EnvMapError::InvalidArgument(format!(
                "{}: written twice in one output (also as {}); give each file its own path",
                path.display(),
                twice.shown.display()
            )));
        }
        let tmp = Temp::write(path, &target, write)?;
        self.staged.push(Staged {
            shown: path.to_path_buf(),
            target,
            tmp,
        });
        Ok(())
    }

    /// Adds `path` with these bytes as its contents.
    pub fn add_bytes(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        self.add(path, |f| {
            f.write_all(bytes).map_err(|e| EnvMapError::io(path, e))
        })
    }

    /// The number of files in the set.
    pub fn len(&self) -> usize {
        self.staged.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.staged.is_empty()
    }

    /// Moves every file into place; returns the paths as they were given.
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        let mut written = Vec::with_capacity(self.staged.len());
        for s in self.staged {
            s.tmp.persist(&s.shown, &s.target)?;
            written.push(s.shown);
        }
        Ok(written)
    }
}

/// Writes `path` atomically: `write` fills a temporary file in the same folder as the
/// destination, which is renamed onto it only if `write` succeeds; on failure the temporary
/// file is removed and any existing file is left untouched. The destination is checked
/// first ([`check_destination`]: a folder or device is refused; a symlink is written
/// through).
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut File) -> Result<()>) -> Result<()> {
    let mut set = FileSet::new();
    set.add(path, write)?;
    set.commit().map(drop)
}

/// Writes `bytes` to `path` atomically ([`write_atomic`]): the one way the project writes an
/// already-encoded file (a PNG, a GIF, a report).
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, |f| {
        f.write_all(bytes).map_err(|e| EnvMapError::io(path, e))
    })
}

/// Writes several files all-or-nothing ([`FileSet`]): every destination is checked first,
/// then every file is written to a temporary, and only then are they renamed into place.
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    FileSet::check_all(files.iter().map(|(p, _)| p.as_path()))?;
    let mut set = FileSet::new();
    for (path, bytes) in files {
        set.add_bytes(path, bytes)?;
    }
    set.commit()
}

/// A complete temporary file waiting to be renamed onto its destination; removed when
/// dropped (and, once [`remove_temporaries_on_signal`] ran, when the process is interrupted).
struct Temp {
    // Field order is drop order: the file is deleted before its registration is dropped,
    // so a signal in between finds it still registered at worst (and unlinking a missing
    // file is harmless).
    path: tempfile::TempPath,
    _live: live::Registration,
}

impl Temp {
    fn write(
        shown: &Path,
        target: &Path,
        write: impl FnOnce(&mut File) -> Result<()>,
    ) -> Result<Temp> {
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut file = tempfile::Builder::new()
            .prefix(&temp_prefix(target))
            .suffix(".tmp")
            .rand_bytes(6)
            .tempfile_in(&dir)
            .map_err(|e| {
                // tempfile's message names the temporary file, which the user never asked
                // for: say which folder refused, with the operating system's reason.
                let full = e.to_string();
                let reason = full.split(" at path ").next().unwrap_or(&full);
                let message = format!("cannot create a file in {}: {reason}", dir.display());
                EnvMapError::io(shown, Error::new(e.kind(), message))
            })?;
        let live = live::Registration::new(file.path());
        write(file.as_file_mut())?;
        file.as_file_mut()
            .flush()
            .map_err(|e| EnvMapError::io(shown, e))?;
        // A temporary file is private (0600); the result should be an ordinary file,
        // readable like any other the user creates (or keep the mode of the file it
        // replaces).
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(target)
                .map(|m| m.permissions().mode())
                .unwrap_or(0o644);
            file.as_file()
                .set_permissions(std::fs::Permissions::from_mode(mode))
                .map_err(|e| EnvMapError::io(shown, e))?;
        }
        Ok(Temp {
            path: file.into_temp_path(),
            _live: live,
        })
    }

    fn persist(self, shown: &Path, target: &Path) -> Result<()> {
        let Temp { path, _live } = self;
        // Renamed before the registration is dropped: an interrupt in between unlinks a
        // name that no longer exists, never the finished file.
        path.persist(target)
            .map_err(|e| EnvMapError::io(shown, e.error))?;
        drop(_live);
        Ok(())
    }
}

/// `.NAME.` with NAME (the destination's file name) cut to [`TEMP_NAME_BYTES`] at a
/// character boundary.
fn temp_prefix(target: &Path) -> String {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut end = name.len().min(TEMP_NAME_BYTES);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.", &name[..end])
}

/// Makes SIGINT, SIGTERM and SIGHUP delete the temporary files this process is writing
/// before it dies of the signal (so the exit status is the usual 128 + signal number, 130
/// for Ctrl-C). For programs: a library does not take signals over by itself. Signals the
/// process ignores (`nohup`) stay ignored. Calling it again does nothing.
pub fn remove_temporaries_on_signal() {
    #[cfg(unix)]
    live::install();
}

/// The process-wide registry of temporary files being written, readable from a signal
/// handler: a fixed array of slots, each holding a leaked C string or null. Whoever swaps a
/// pointer out of its slot owns it, so the handler and a finishing writer never both touch
/// one.
mod live {
    #[cfg(unix)]
    mod imp {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        use std::path::Path;
        use std::ptr::null_mut;
        use std::sync::Once;
        use std::sync::atomic::{AtomicPtr, Ordering};

        /// More temporaries than a render's passes write at once; beyond this, files are
        /// still removed on every ordinary exit, just not on a signal.
        const SLOTS: usize = 1024;

        static LIVE: [AtomicPtr<libc::c_char>; SLOTS] =
            [const { AtomicPtr::new(null_mut()) }; SLOTS];

        pub struct Registration(Option<(usize, *mut libc::c_char)>);

        // The pointer is only a token compared with the slot's content; ownership passes
        // through the atomic slot.
        unsafe impl Send for Registration {}
        unsafe impl Sync for Registration {}

        impl Registration {
            pub fn new(path: &Path) -> Registration {
                let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
                let Ok(c) = CString::new(abs.as_os_str().as_bytes()) else {
                    return Registration(None);
                };
                let ptr = c.into_raw();
                for (i, slot) in LIVE.iter().enumerate() {
                    if slot
                        .compare_exchange(null_mut(), ptr, Ordering::SeqCst, Ordering::SeqCst)
                        .is_ok()
                    {
                        return Registration(Some((i, ptr)));
                    }
                }
                // SAFETY: `ptr` came from `into_raw` above and was never shared.
                drop(unsafe { CString::from_raw(ptr) });
                Registration(None)
            }
        }

        impl Drop for Registration {
            fn drop(&mut self) {
                if let Some((i, ptr)) = self.0
                    && LIVE[i]
                        .compare_exchange(ptr, null_mut(), Ordering::SeqCst, Ordering::SeqCst)
                        .is_ok()
                {
                    // SAFETY: this swap took the pointer out of the registry, so nothing
                    // else can reach it; it came from `CString::into_raw`.
                    drop(unsafe { CString::from_raw(ptr) });
                }
                // Otherwise the signal handler took it: the process is ending.
            }
        }

        extern "C" fn on_signal(sig: libc::c_int) {
            for slot in &LIVE {
                let p = slot.swap(null_mut(), Ordering::SeqCst);
                if !p.is_null() {
                    // SAFETY: `p` is a NUL-terminated string this handler now owns;
                    // unlink is async-signal-safe.
                    unsafe { libc::unlink(p) };
                }
            }
            // SA_RESETHAND restored the default action: raising again ends the process
            // by this signal once the handler returns, as if it had never been caught.
            // SAFETY: raise is async-signal-safe.
            unsafe { libc::raise(sig) };
        }

        pub fn install() {
            static ONCE: Once = Once::new();
            ONCE.call_once(|| {
                for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
                    // SAFETY: plain sigaction calls with zeroed, then filled, structures.
                    unsafe {
                        let mut old: libc::sigaction = std::mem::zeroed();
                        if libc::sigaction(sig, std::ptr::null(), &mut old) != 0
                            || old.sa_sigaction == libc::SIG_IGN
                        {
                            continue;
                        }
                        let mut action: libc::sigaction = std::mem::zeroed();
                        action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
                        action.sa_flags = libc::SA_RESETHAND;
                        libc::sigemptyset(&mut action.sa_mask);
                        libc::sigaction(sig, &action, std::ptr::null_mut());
                    }
                }
            });
        }
    }

    #[cfg(not(unix))]
    mod imp {
        pub struct Registration;
        impl Registration {
            pub fn new(_: &std::path::Path) -> Registration {
                Registration
            }
        }
    }

    pub use imp::Registration;
    #[cfg(unix)]
    pub use imp::install;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_stay_short() {
        let long = "é".repeat(100) + ".png";
        let p = temp_prefix(Path::new(&long));
        assert!(p.len() <= TEMP_NAME_BYTES + 2, "{p}");
        assert!(p.starts_with(".é") && p.ends_with("é."), "{p}");
        assert_eq!(temp_prefix(Path::new("dir/x.png")), ".x.png.");
    }
}
