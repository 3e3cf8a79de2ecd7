//! `keep_freed_memory`: a large buffer freed and allocated again reuses the pages it had,
//! where by default glibc maps each such buffer afresh and unmaps it when freed, and every
//! page of the next one faults in again (the kernel zeroing it); and a worker thread's
//! second heap, which glibc unmaps once it is empty, stays. Counted with the thread's minor
//! page faults.

/// Minor page faults of the calling thread so far.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn faults() -> i64 {
    // SAFETY: getrusage writes the struct it is given, which is zeroed and ours.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let ok = unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut usage) } == 0;
    assert!(ok, "getrusage");
    usage.ru_minflt
}

/// Faults taken while allocating, writing and freeing `bytes` once.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn round(bytes: usize) -> i64 {
    let before = faults();
    let mut v: Vec<u8> = Vec::with_capacity(bytes);
    v.resize(bytes, 1);
    std::hint::black_box(&v);
    drop(v);
    faults() - before
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn a_freed_buffer_is_reused_without_faulting_its_pages_again() {
    // 48 MiB: above glibc's largest default mapping threshold (32 MiB), within its heaps'
    // size (64 MiB).
    const BYTES: usize = 48 << 20; // 12,288 pages
    let unkept = (round(BYTES), round(BYTES));
    budget::keep_freed_memory();
    let kept = (round(BYTES), round(BYTES));
    println!("page faults for 48 MiB twice: {unkept:?} by default, {kept:?} kept");
    // By default every page faults each time: the buffer is a fresh mapping.
    assert!(unkept.1 > 12_000, "{unkept:?}");
    // Kept: the second round finds its pages in the heap. Measured 0.
    assert!(kept.1 < 200, "{kept:?}");

    // A worker's second heap: with 40 MiB held, the next 40 MiB cannot fit the thread's
    // first heap (at most 64 MiB) and gets a heap of its own, which glibc deletes once it is
    // wholly free unless the top pad is a heap's size. Kept, it stays for the next round.
    const HALF: usize = 40 << 20; // 10,240 pages
    let worker = std::thread::spawn(|| {
        let mut held: Vec<u8> = Vec::with_capacity(HALF);
        held.resize(HALF, 1);
        let rounds = (round(HALF), round(HALF));
        std::hint::black_box(&held);
        rounds
    })
    .join()
    .expect("the worker thread");
    println!("page faults for a second heap's 40 MiB twice, kept: {worker:?}");
    // Measured 0 (10,241 without the pad: the heap unmapped and mapped again).
    assert!(worker.1 < 200, "{worker:?}");
}
