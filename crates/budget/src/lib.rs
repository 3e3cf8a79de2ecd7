//! The memory budget of a job.
//!
//! Every parameter of a job has a bound of its own (a map's size, a mesh's vertex count, a
//! framebuffer's side), but nothing bounds their sum: forty big meshes, twenty dynamic cube
//! maps or a small PNG that decodes to 16384x8192 pixels each fit their own bound and still
//! ask for tens of GB. So before anything large is allocated, a job adds up what it will
//! allocate — from counts, sizes and image headers — into an [`Estimate`], and
//! [`Estimate::check`] refuses it with the estimate, its largest parts and the limit when the
//! total exceeds [`limit`].
//!
//! The limit is one per process ([`set_limit`], the command line's `--memory-limit`), and by
//! default [`default_limit`]: three quarters of the memory this process can have (see there
//! for why). Estimates count the large buffers only (texels, vertices, triangles, pixels), so
//! they sit a little under what the process really uses; the quarter left over covers the
//! rest.
//!
//! A program also sets, with [`keep_freed_memory`], that memory a frame frees is kept for
//! the next one rather than handed back to the system and faulted in again.
//!
//! This crate depends on nothing of speculum's; every crate that allocates for a job uses it.

use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};

/// Asks the C allocator to keep the memory a job frees for the job's next allocations
/// rather than give it back to the system: glibc serves allocations from its heaps, never
/// from a mapping of their own, never trims the heaps and never unmaps a worker thread's
/// heap that has become empty. By default every allocation over 32 MiB at most is a mapping
/// of its own, unmapped when freed. A frame allocates and frees hundreds of MB (shaded
/// vertices, set-up triangles, bins), so each frame's first touch of those pages faults and
/// has the kernel zero them again. Kept, the 1.3 M-triangle benchmark took 169,000 page
/// faults in eleven frames instead of 654,000, and a fifth less time, for the same peak.
///
/// The trim threshold alone does not keep a worker's heaps: glibc's `heap_trim`
/// (`malloc/arena.c`) deletes a secondary heap (64 MiB on 64-bit systems) whose whole space
/// is free unless the top pad is at least a heap's size, whatever the threshold. With the
/// default pad (128 KiB) the same benchmark still faulted in about 8,000 pages (33 MB) a
/// frame, in the workers' set-up and binning; with a 64 MiB pad, 30, and the frame took
/// 0.79 of its time, for a peak 3-4 % higher (254 → 261-265 MiB). The pad also makes the
/// main heap grow 64 MiB at a time, which is address space only until touched.
///
/// A single allocation larger than a thread heap (64 MiB) is still mapped on its own. For a
/// program's start (a library leaves the process's allocator alone); does nothing where the
/// C library is not glibc.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets allocator parameters (under glibc's own arena lock); no
    // memory is read or written, and only where later allocations come from changes.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, libc::c_int::MAX);
        // glibc's HEAP_MAX_SIZE on 64-bit systems (2 × DEFAULT_MMAP_THRESHOLD_MAX).
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
    }
}

/// The most memory this process has held resident so far, in bytes: the kernel's high-water
/// mark of its resident set (`VmHWM` in `/proc/self/status`, proc(5)). `None` where the
/// system does not report it. What `speculum bench` prints as a job's peak memory: unlike an
/// [`Estimate`] it counts everything, the program and its libraries included. Linux updates
/// the mark lazily, so memory handed back to the system before the read may be missed; a
/// program that calls [`keep_freed_memory`] hands none back, and its mark is its peak.
pub fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    kib.checked_mul(1024)
}

/// The limit set with [`set_limit`]; 0 while none is set (then [`default_limit`] applies).
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// The memory limit of the jobs of this process, in bytes: the one [`set_limit`] gave, else
/// [`default_limit`].
pub fn limit() -> u64 {
    match LIMIT.load(Ordering::Relaxed) {
        0 => default_limit().bytes,
        n => n,
    }
}

/// Sets the memory limit of the jobs of this process (the command line's `--memory-limit`).
/// A limit of 0 goes back to [`default_limit`].
pub fn set_limit(bytes: u64) {
    LIMIT.store(bytes, Ordering::Relaxed);
}

/// Where the limit comes from, for messages: "--memory-limit" or the default's reason.
fn limit_origin() -> String {
    match LIMIT.load(Ordering::Relaxed) {
        0 => default_limit().reason,
        _ => "set with --memory-limit".to_owned(),
    }
}

/// The default limit and why it is what it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DefaultLimit {
    /// The limit in bytes.
    pub bytes: u64,
    /// Why, in words: which of the machine's limits set it.
    pub reason: String,
}

/// The default memory limit: three quarters of the memory this process can have, which is
/// the smallest of the machine's physical memory (`MemTotal` of `/proc/meminfo`), the
/// memory limit of its control group (`memory.max`, cgroup v2, as a container sets it),
/// and half the address-space limit (`ulimit -v`, `RLIMIT_AS`).
///
/// Why three quarters: estimates count the large buffers of a job, not each small
/// allocation, the operating system and the page cache need memory too, and a job that
/// swaps is slower than one refused; a quarter covers all of that on any machine a renderer
/// runs on. Why half the address space: address space is also taken by what no estimate
/// counts — the program itself, each thread's stack and the allocator's per-thread arenas
/// (64 MiB each reserved by glibc) — so an estimate at half of it is what can really be had.
/// Where none of these can be read (not Linux), the default is 4 GiB.
pub fn default_limit() -> DefaultLimit {
    let mut bytes = u64::MAX;
    let mut what = String::new();
    let mut consider = |candidate: Option<u64>, name: &str| {
        if let Some(c) = candidate
            && c < bytes
        {
            bytes = c;
            what = name.to_owned();
        }
    };
    consider(physical_memory(), "the machine's memory");
    consider(cgroup_memory_max(), "the container's memory limit");
    consider(
        address_space_limit().map(|a| a / 2),
        "half the address-space limit (ulimit -v)",
    );
    if bytes == u64::MAX {
        return DefaultLimit {
            bytes: 4 << 30,
            reason: "the default, 4 GiB (the machine's memory is unknown)".to_owned(),
        };
    }
    let limit = bytes / 4 * 3;
    DefaultLimit {
        bytes: limit,
        reason: format!("the default: 3/4 of {what}, {}", Bytes(bytes)),
    }
}

/// `MemTotal` from `/proc/meminfo`.
fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The cgroup v2 `memory.max` of this process's group (`max` means none).
fn cgroup_memory_max() -> Option<u64> {
    let group = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    // cgroup v2: one line `0::/path`.
    let path = group.lines().find_map(|l| l.strip_prefix("0::"))?;
    let file = format!("/sys/fs/cgroup{}/memory.max", path.trim_end());
    std::fs::read_to_string(file).ok()?.trim().parse().ok()
}

/// The soft `RLIMIT_AS` of this process, if it has one.
fn address_space_limit() -> Option<u64> {
    #[cfg(unix)]
    {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit writes one rlimit into the struct it is given.
        let ok = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut r) } == 0;
        (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(r.rlim_cur)
    }
    #[cfg(not(unix))]
    None
}

/// A number of bytes, shown in binary units (`1.5 GiB`) and read from a size as people write
/// it (`512M`, `4G`, `1.5GiB`, `8000000000`; K, M, G, T are powers of 1024).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
        let mut v = self.0 as f64;
        let mut unit = 0;
        while v >= 1024.0 && unit + 1 < UNITS.len() {
            v /= 1024.0;
            unit += 1;
        }
        if unit == 0 {
            write!(f, "{} bytes", self.0)
        } else {
            write!(f, "{v:.2} {}", UNITS[unit])
        }
    }
}

impl std::str::FromStr for Bytes {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let split = t
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(t.len());
        let (number, unit) = t.split_at(split);
        let bad = || {
            format!(
                "`{s}` is not a size: write a number of bytes with an optional unit K, M, G or \
                 T (powers of 1024), e.g. 512M or 8G"
            )
        };
        let value: f64 = number.parse().map_err(|_| bad())?;
        let shift = match unit.trim().to_ascii_lowercase().as_str() {
            "" | "b" => 0,
            "k" | "kb" | "kib" => 10,
            "m" | "mb" | "mib" => 20,
            "g" | "gb" | "gib" => 30,
            "t" | "tb" | "tib" => 40,
            _ => return Err(bad()),
        };
        let bytes = value * f64::from(1u32 << (shift / 2)) * f64::from(1u32 << (shift - shift / 2));
        if !bytes.is_finite() || bytes < 1.0 || bytes >= u64::MAX as f64 {
            return Err(format!("`{s}` is not a size from 1 byte to 16 EiB"));
        }
        Ok(Bytes(bytes as u64))
    }
}

/// What a job will allocate, part by part, added up before it allocates.
#[derive(Clone, Debug, Default)]
pub struct Estimate {
    parts: Vec<(String, u64)>,
}

impl Estimate {
    /// An empty estimate.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `bytes` for `what` (e.g. "12 meshes", "the 4096² dynamic cube map of \"ball\"").
    /// Parts of nothing are left out.
    pub fn add(&mut self, what: impl Into<String>, bytes: u64) -> &mut Self {
        if bytes > 0 {
            self.parts.push((what.into(), bytes));
        }
        self
    }

    /// Adds every part of `other`.
    pub fn extend(&mut self, other: Estimate) -> &mut Self {
        self.parts.extend(other.parts);
        self
    }

    /// The sum of the parts (saturating: an estimate past 16 EiB is refused all the same).
    pub fn total(&self) -> u64 {
        self.parts.iter().fold(0u64, |s, p| s.saturating_add(p.1))
    }

    /// The parts, in the order they were added.
    pub fn parts(&self) -> &[(String, u64)] {
        &self.parts
    }

    /// Refuses the job when the total exceeds [`limit`]: the error names `job`, the total, its
    /// largest parts and the limit.
    pub fn check(&self, job: &str) -> Result<(), OverBudget> {
        self.check_against(job, limit())
    }

    /// [`Estimate::check`] against a given limit.
    pub fn check_against(&self, job: &str, limit: u64) -> Result<(), OverBudget> {
        let total = self.total();
        if total <= limit {
            return Ok(());
        }
        let mut parts = self.parts.clone();
        parts.sort_by_key(|p| std::cmp::Reverse(p.1));
        Err(OverBudget {
            job: job.to_owned(),
            total,
            largest: parts.into_iter().take(3).collect(),
            limit,
            origin: limit_origin(),
        })
    }
}

/// Checks one allocation of `bytes` for `what` against the limit (an [`Estimate`] of one part).
pub fn check(what: &str, bytes: u64) -> Result<(), OverBudget> {
    let mut e = Estimate::new();
    e.add(what, bytes);
    e.check(what)
}

/// A job refused because its estimate exceeds the memory limit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OverBudget {
    /// The job, e.g. "rendering scenes/big.toml at 1920x1080".
    pub job: String,
    /// The estimate in bytes.
    pub total: u64,
    /// Its largest parts, largest first (at most three).
    pub largest: Vec<(String, u64)>,
    /// The limit in bytes.
    pub limit: u64,
    /// Where the limit came from.
    pub origin: String,
}

impl fmt::Display for OverBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} would need about {} of memory, more than the limit of {} ({})",
            self.job,
            Bytes(self.total),
            Bytes(self.limit),
            self.origin
        )?;
        // One part is the job itself: nothing to itemize.
        if self.largest.len() > 1 {
            let parts: Vec<String> = self
                .largest
                .iter()
                .map(|(w, b)| format!("{w}: {}", Bytes(*b)))
                .collect();
            write!(f, "; the largest parts: {}", parts.join(", "))?;
        }
        write!(
            f,
            "; make the job smaller or raise the limit with --memory-limit SIZE"
        )
    }
}

impl std::error::Error for OverBudget {}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(target_os = "linux")]
    #[test]
    fn the_peak_counts_a_buffer_the_process_touched() {
        let before = peak_resident_bytes().expect("Linux reports VmHWM");
        // 96 MiB, every page written: resident at once, so the high-water mark rises by
        // about that much whatever was resident before.
        let v = vec![1u8; 96 << 20];
        std::hint::black_box(&v);
        let after = peak_resident_bytes().expect("Linux reports VmHWM");
        drop(v);
        assert!(before > 0);
        assert!(after >= before + (90 << 20), "{before} -> {after}");
    }

    #[test]
    fn sizes_are_read_as_people_write_them() {
        let cases = [
            ("512M", 512 << 20),
            ("4G", 4 << 30),
            ("1.5GiB", 3 << 29),
            ("8000000000", 8_000_000_000),
            ("2 tb", 2 << 40),
            ("64k", 64 << 10),
        ];
        for (text, bytes) in cases {
            assert_eq!(text.parse::<Bytes>(), Ok(Bytes(bytes)), "{text}");
        }
        for bad in ["", "G", "-1G", "4X", "1e3", "0", "nan", "99999999999T"] {
            let err = bad.parse::<Bytes>().unwrap_err();
            assert!(err.contains(&format!("`{bad}`")), "{bad}: {err}");
        }
    }

    #[test]
    fn sizes_print_in_binary_units() {
        assert_eq!(Bytes(999).to_string(), "999 bytes");
        assert_eq!(Bytes(3 << 29).to_string(), "1.50 GiB");
        assert_eq!(Bytes(100 << 20).to_string(), "100.00 MiB");
    }

    #[test]
    fn an_estimate_over_the_limit_names_total_parts_and_limit() {
        let mut e = Estimate::new();
        e.add("40 meshes", 9 << 30)
            .add("the framebuffer", 8 << 20)
            .add("nothing", 0)
            .add("the environment map", 100 << 20);
        assert_eq!(e.parts().len(), 3, "a part of 0 bytes is left out");
        assert!(e.check_against("rendering x.toml", 10 << 30).is_ok());
        let err = e.check_against("rendering x.toml", 4 << 30).unwrap_err();
        assert_eq!(err.total, (9 << 30) + (108 << 20));
        assert_eq!(err.largest[0].0, "40 meshes");
        let text = err.to_string();
        for needle in [
            "rendering x.toml",
            "9.11 GiB",
            "4.00 GiB",
            "40 meshes: 9.00 GiB",
            "--memory-limit",
        ] {
            assert!(text.contains(needle), "{needle:?} missing from: {text}");
        }
    }

    #[test]
    fn estimates_saturate_instead_of_wrapping() {
        let mut e = Estimate::new();
        e.add("a", u64::MAX).add("b", u64::MAX);
        assert_eq!(e.total(), u64::MAX);
        assert!(e.check_against("job", u64::MAX - 1).is_err());
    }

    #[test]
    fn the_default_is_three_quarters_of_the_machine_at_most() {
        let d = default_limit();
        assert!(d.bytes > 0);
        if let Some(mem) = physical_memory() {
            assert!(d.bytes <= mem / 4 * 3, "{d:?} against {mem}");
            // On Linux the reason names what set it.
            assert!(d.reason.contains("3/4 of"), "{}", d.reason);
        }
    }

    #[test]
    fn a_set_limit_wins_and_zero_restores_the_default() {
        set_limit(123 << 20);
        assert_eq!(limit(), 123 << 20);
        assert!(limit_origin().contains("--memory-limit"));
        set_limit(0);
        assert_eq!(limit(), default_limit().bytes);
    }
}
