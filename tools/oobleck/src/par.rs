//! Data parallelism that changes no bit: the parallel loops of the force balance run in
//! the rayon pool they are called from (the caller builds it; this crate holds no process
//! state), and give the same result whatever its size.
//!
//! The rules that make them so:
//! - every output element is written by one task, from the same arithmetic in the same
//!   order as the serial loop (element-wise updates, per-item maps collected in order);
//! - a quantity that several items add into (a particle's block) is summed in the serial
//!   loop's order, by one task gathering the items in that order;
//! - a sum over all items (a dot product, a stresslet sum) is taken in fixed blocks: each
//!   block summed in item order, then the blocks' sums in block order ([`dot`],
//!   [`map_chunks`]); the blocks are the same in the serial loop, so the grouping, and
//!   with it every bit, does not depend on the thread count;
//! - in a pool of one thread the loops run serially, as before there were threads, with
//!   no scheduling overhead.

use rayon::prelude::*;

/// Elements of a vector per task of the element-wise loops (far more work than a task's
/// scheduling, few enough tasks to balance two to a hundred threads at large N).
pub const ELEMENTS_PER_TASK: usize = 4096;

/// Items (pairs, particles, subdomains' worth of work) per task of the per-item loops.
pub const ITEMS_PER_TASK: usize = 256;

/// True when the calling pool has one thread: the loops then run serially.
#[inline]
pub fn serial() -> bool {
    rayon::current_num_threads() == 1
}

/// `f(a_i, b_i)` for the elements of `a` (written) and `b` (read), in tasks of
/// [`ELEMENTS_PER_TASK`] elements.
pub fn zip_mut<A: Send, B: Sync>(a: &mut [A], b: &[B], f: impl Fn(&mut A, &B) + Sync) {
    assert_eq!(a.len(), b.len());
    if serial() || a.len() <= ELEMENTS_PER_TASK {
        a.iter_mut().zip(b).for_each(|(x, y)| f(x, y));
    } else {
        a.par_chunks_mut(ELEMENTS_PER_TASK).zip(b.par_chunks(ELEMENTS_PER_TASK)).for_each(|(ca, cb)| {
            ca.iter_mut().zip(cb).for_each(|(x, y)| f(x, y));
        });
    }
}

/// `f(i, chunk)` for the consecutive chunks of `chunk` elements of `a` (the last may be
/// shorter), `i` the chunk's index, in parallel unless the pool is serial.
pub fn chunks_mut<A: Send>(a: &mut [A], chunk: usize, f: impl Fn(usize, &mut [A]) + Sync) {
    if serial() || a.len() <= chunk {
        a.chunks_mut(chunk).enumerate().for_each(|(i, c)| f(i, c));
    } else {
        a.par_chunks_mut(chunk).enumerate().for_each(|(i, c)| f(i, c));
    }
}

/// Empty `v`, dropping its items in parallel in blocks of [`ELEMENTS_PER_TASK`] unless the
/// pool is serial (for large vectors of items that own heap memory: a serial drop visits
/// every item, and frees its allocations, on one thread); its capacity is kept.
pub fn clear<T: Send>(v: &mut Vec<T>) {
    if serial() || !std::mem::needs_drop::<T>() || v.len() <= ELEMENTS_PER_TASK {
        v.clear();
        return;
    }
    let len = v.len();
    // SAFETY: the vector holds no items from here on, so a panic in a drop below leaks the
    // items not yet dropped instead of dropping any twice
    unsafe { v.set_len(0) };
    chunks_mut(&mut v.spare_capacity_mut()[..len], ELEMENTS_PER_TASK, |_, items| {
        for item in items {
            // SAFETY: the first `len` slots held the vector's initialised items, and each
            // slot is in one block, dropped once
            unsafe { item.assume_init_drop() };
        }
    });
}

/// `f(item)` for every item of `items`, in parallel unless the pool is serial; the
/// results in the items' order.
pub fn map_mut<A: Send, R: Send>(items: &mut [A], f: impl Fn(&mut A) -> R + Sync) -> Vec<R> {
    if serial() {
        items.iter_mut().map(f).collect()
    } else {
        items.par_iter_mut().with_max_len(1).map(&f).collect()
    }
}

/// Elements per block of the fixed-order sums of [`dot`].
pub const DOT_BLOCK: usize = 4096;

/// `a . b`, summed in blocks of [`DOT_BLOCK`] elements (each in four interleaved lanes,
/// which the compiler keeps in one vector register), then the blocks' sums in order: the
/// same bits whatever the thread count, the blocks in parallel unless the pool is serial.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    if serial() || a.len() <= DOT_BLOCK {
        return a.chunks(DOT_BLOCK).zip(b.chunks(DOT_BLOCK)).map(|(x, y)| block_dot(x, y)).fold(0.0, |s, v| s + v);
    }
    let blocks: Vec<f64> = a.par_chunks(DOT_BLOCK).zip(b.par_chunks(DOT_BLOCK)).map(|(x, y)| block_dot(x, y)).collect();
    blocks.into_iter().fold(0.0, |s, v| s + v)
}

/// `a . b` of one block: four lanes over the elements `4 k + l`, the rest after them.
#[inline]
fn block_dot(a: &[f64], b: &[f64]) -> f64 {
    let mut lane = [0.0f64; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (a4.remainder(), b4.remainder());
    for (x, y) in a4.zip(b4) {
        for l in 0..4 {
            lane[l] += x[l] * y[l];
        }
    }
    let rest: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).fold(0.0, |s, v| s + v);
    (lane[0] + lane[1]) + (lane[2] + lane[3]) + rest
}

/// `f(block)` for the consecutive blocks of `chunk` items of `items` (the last may be
/// shorter), in parallel unless the pool is serial; the results in the blocks' order.
/// With a fixed `chunk` the blocks, and so a sum of their results taken in order, are the
/// same whatever the thread count.
pub fn map_chunks<A: Sync, R: Send>(items: &[A], chunk: usize, f: impl Fn(&[A]) -> R + Sync) -> Vec<R> {
    if serial() || items.len() <= chunk {
        items.chunks(chunk).map(f).collect()
    } else {
        items.par_chunks(chunk).with_max_len(1).map(&f).collect()
    }
}

/// `f(item)` for every item of `items`, in parallel unless the pool is serial; the
/// results in the items' order.
pub fn map<A: Sync, R: Send>(items: &[A], f: impl Fn(&A) -> R + Sync) -> Vec<R> {
    if serial() {
        items.iter().map(f).collect()
    } else {
        items.par_iter().with_max_len(1).map(&f).collect()
    }
}

/// The slots of a slice written by parallel tasks, each slot by one task at most once
/// (for example one slot per pair, written by the task that owns the pair's first
/// particle): the tasks cannot each hold a `&mut` of the whole slice, and the slots they
/// write are not contiguous.
pub struct DisjointSlots<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: the slots are only written through `write`, whose contract makes the writes of
// different threads go to different slots; `T: Send` lets a value move to another thread.
unsafe impl<T: Send> Sync for DisjointSlots<'_, T> {}

impl<'a, T> DisjointSlots<'a, T> {
    /// The slots of `slice`, borrowed for as long as the slots live.
    pub fn new(slice: &'a mut [T]) -> Self {
        DisjointSlots { ptr: slice.as_mut_ptr(), len: slice.len(), _slice: std::marker::PhantomData }
    }

    /// Write `value` into slot `i` (panics out of range).
    ///
    /// # Safety
    /// No other call may write slot `i` while the slots live (from any thread).
    pub unsafe fn write(&self, i: usize, value: T) {
        assert!(i < self.len, "slot {i} of {}", self.len);
        // SAFETY: in range (checked), within the borrowed slice, and no other write to this
        // slot (the caller's contract), so no data race and no aliasing `&mut`.
        unsafe { *self.ptr.add(i) = value };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
    }

    /// Integer-valued vectors: every partial sum is an exact integer in f64, so the blocked
    /// dot product must equal the sum computed in integers, at every length around the
    /// block and lane boundaries.
    #[test]
    fn dot_of_integers_is_exact() {
        for n in [0, 1, 3, 4, 5, DOT_BLOCK - 1, DOT_BLOCK, DOT_BLOCK + 7, 5 * DOT_BLOCK + 3] {
            let a: Vec<f64> = (0..n).map(|i| (i % 7) as f64 - 3.0).collect();
            let b: Vec<f64> = (0..n).map(|i| (i % 5) as f64 + 1.0).collect();
            let exact: i64 = (0..n as i64).map(|i| (i % 7 - 3) * (i % 5 + 1)).sum();
            for t in [1, 2] {
                assert_eq!(pool(t).install(|| dot(&a, &b)), exact as f64, "n {n}, {t} threads");
            }
        }
    }

    /// A parallel clear drops every item exactly once (counted by their drops) and keeps
    /// the capacity, in pools of 1, 2 and 3 threads.
    #[test]
    fn clear_drops_every_item_once() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static DROPS: AtomicUsize = AtomicUsize::new(0);
        struct Counted(#[allow(dead_code)] Box<u32>);
        impl Drop for Counted {
            fn drop(&mut self) {
                DROPS.fetch_add(1, Ordering::Relaxed);
            }
        }
        let n = 3 * ELEMENTS_PER_TASK + 17;
        for t in [1, 2, 3] {
            DROPS.store(0, Ordering::Relaxed);
            let mut v: Vec<Counted> = (0..n as u32).map(|i| Counted(Box::new(i))).collect();
            let cap = v.capacity();
            pool(t).install(|| clear(&mut v));
            assert!(v.is_empty() && v.capacity() == cap, "{t} threads");
            assert_eq!(DROPS.load(Ordering::Relaxed), n, "{t} threads");
        }
    }

    /// Non-integer values, where the grouping of the sum shows in the last bits: the dot
    /// product and a sum over [`map_chunks`] blocks are the same bits in pools of 1, 2 and 3
    /// threads, and within round-off of the sum in index order.
    #[test]
    fn blocked_sums_are_the_same_bits_at_every_thread_count() {
        let n = 7 * DOT_BLOCK + 11;
        let a: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.618).sin()).collect();
        let b: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.414).cos() * 1e3).collect();
        let serial: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let sums = |t: usize| {
            pool(t).install(|| {
                let d = dot(&a, &b);
                let blocks = map_chunks(&a, 1000, |c| c.iter().sum::<f64>());
                (d, blocks.iter().fold(0.0, |s, v| s + v))
            })
        };
        let one = sums(1);
        for t in [2, 3] {
            let other = sums(t);
            assert_eq!(one.0.to_bits(), other.0.to_bits(), "dot, {t} threads");
            assert_eq!(one.1.to_bits(), other.1.to_bits(), "map_chunks sum, {t} threads");
        }
        let scale: f64 = a.iter().zip(&b).map(|(x, y)| (x * y).abs()).sum();
        assert!((one.0 - serial).abs() < 1e-13 * scale, "{} against {serial}", one.0);
        assert!((one.1 - a.iter().sum::<f64>()).abs() < 1e-12 * n as f64);
    }
}
