//! Texel buffers: the size limit, zeroed allocation on huge pages, and the pool that hands
//! the buffers of dropped large maps to the next map of the same size.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec3A;

use crate::error::{EnvMapError, Result};

/// The most texels one map may hold, borders included: 2^29, 8 GiB of 16-byte texels (a
/// 16384x8192 panorama is 2^27, a cube of 8192² faces 3·2^27). A larger size is refused with
/// an error before anything is allocated, instead of exhausting memory.
pub const MAX_MAP_TEXELS: u64 = 1 << 29;

/// Refuses a map of `planes` planes of `w` x `h` texels that would exceed [`MAX_MAP_TEXELS`].
pub(crate) fn check_map_size(what: &str, w: u32, h: u32, planes: u32) -> Result<()> {
    let texels = (u64::from(w) + 2) * (u64::from(h) + 2) * u64::from(planes);
    if texels > MAX_MAP_TEXELS {
        let gib = |t: u64| (t * 16) as f64 / f64::from(1u32 << 30);
        return Err(EnvMapError::InvalidArgument(format!(
            "{what} of {w}x{h} texels{} would need {:.1} GiB; the limit is {:.0} GiB",
            if planes > 1 {
                format!(" x {planes}")
            } else {
                String::new()
            },
            gib(texels),
            gib(MAX_MAP_TEXELS)
        )));
    }
    budget::check(&format!("making {what} of {w}x{h} texels"), texels * 16)?;
    Ok(())
}

/// A stored texel type: all-zero bytes are a valid (black) texel, and dropped buffers of it
/// are kept in a pool of their own (a buffer is freed with the alignment it was made with,
/// so a pool holds one type).
///
/// # Safety
/// All-zero bytes must be a valid value of the type, and the type must not be zero-sized:
/// [`zeroed_texels`] makes buffers of it from zeroed memory.
pub(crate) unsafe trait PoolTexel: Copy + Send + 'static {
    /// The kept buffers of this type.
    fn pool() -> &'static Mutex<Vec<Vec<Self>>>;
}

// SAFETY: all-zero bytes are the Vec3A (0, 0, 0).
unsafe impl PoolTexel for Vec3A {
    fn pool() -> &'static Mutex<Vec<Vec<Self>>> {
        // Texel buffers of dropped large images, kept for the next image of the same size
        // made for overwriting. A fresh 100 MB cube map costs a third of a conversion's time
        // in page faults and the kernel zeroing its pages; converting again (a batch of
        // files, a dynamic environment rebuilt each frame) then reuses the pages instead.
        static POOL: Mutex<Vec<Vec<Vec3A>>> = Mutex::new(Vec::new());
        &POOL
    }
}

/// How many kept buffers were handed out again (see [`reused_texel_buffers`]).
static REUSED: AtomicU64 = AtomicU64::new(0);

/// Buffers below this many bytes (4 MiB) go back to the allocator: it serves them well.
const RECYCLE_MIN_BYTES: usize = 4 << 20;

/// At most this many bytes (256 MiB) are kept in each pool; the oldest buffers are freed
/// first.
const RECYCLE_MAX_BYTES: usize = 256 << 20;

/// How many times in this process a map took over the texel buffer of a dropped map of the
/// same size instead of allocating fresh memory (each cube face and each single image counts
/// once). For tests and diagnostics: a process that converts repeatedly should see it grow.
pub fn reused_texel_buffers() -> u64 {
    REUSED.load(Ordering::Relaxed)
}

/// Keeps a large buffer for reuse (or frees it).
pub(super) fn recycle<T: PoolTexel>(data: Vec<T>) {
    let bytes = |d: &Vec<T>| d.len() * size_of::<T>();
    if bytes(&data) < RECYCLE_MIN_BYTES || bytes(&data) > RECYCLE_MAX_BYTES {
        return;
    }
    let Ok(mut pool) = T::pool().lock() else {
        return;
    };
    pool.push(data);
    let mut total: usize = pool.iter().map(bytes).sum();
    while total > RECYCLE_MAX_BYTES {
        total -= bytes(&pool.remove(0));
    }
}

/// A kept buffer of exactly `n` texels, if there is one (its texels are whatever the
/// dropped image held).
pub(super) fn recycled_texels<T: PoolTexel>(n: usize) -> Option<Vec<T>> {
    if n * size_of::<T>() < RECYCLE_MIN_BYTES {
        return None;
    }
    let mut pool = T::pool().lock().ok()?;
    let k = pool.iter().rposition(|d| d.len() == n)?;
    REUSED.fetch_add(1, Ordering::Relaxed);
    Some(pool.swap_remove(k))
}

/// `n` zero texels from zeroed memory. `vec![Vec3A::ZERO; n]` would write every texel (Vec3A
/// is not one of the types `vec!` knows to be all-zero bytes), touching each page in one
/// thread before the parallel fill writes it again; fresh pages from the OS are already zero,
/// so here nothing is written until the fill, and the page faults of a large map (costly on a
/// virtual machine) happen in the parallel fill.
pub(super) fn zeroed_texels<T: PoolTexel>(n: usize) -> Vec<T> {
    if n == 0 {
        return Vec::new();
    }
    let layout = std::alloc::Layout::array::<T>(n).expect("texel count overflows");
    // SAFETY: the layout has a non-zero size (n > 0 and T is not zero-sized, the trait's
    // contract); all-zero bytes are a valid texel of every
    // `PoolTexel` type (its contract); the block comes from the global allocator with
    // exactly the layout a Vec<T> of capacity n uses, so the Vec may own and free it.
    unsafe {
        let p = std::alloc::alloc_zeroed(layout).cast::<T>();
        if p.is_null() {
            std::alloc::handle_alloc_error(layout);
        }
        advise_huge_pages(p.cast(), layout.size());
        Vec::from_raw_parts(p, n, n)
    }
}

/// Asks Linux to back a large fresh buffer with 2 MiB pages: a 1024² cube map is 100 MB,
/// and faulting it in 4 KiB pages costs more than filling it. Only a hint; elsewhere a no-op.
fn advise_huge_pages(p: *mut u8, len: usize) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        if len < 4 * HUGE {
            return;
        }
        let start = (p as usize).next_multiple_of(HUGE);
        let end = (p as usize + len) & !(HUGE - 1);
        if end > start {
            // SAFETY: the range lies inside the allocation just made; madvise only changes
            // how the kernel backs it, never its contents or validity.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (p, len);
}
