//! Data parallelism that changes no bit: the parallel loops of the force balance run in
//! the rayon pool they are called from (the caller builds it; this crate holds no process
//! state), and give the same result whatever its size.
//!
//! The rules that make them so:
//! - every output element is written by one task, from the same arithmetic in the same
//!   order as the serial loop (element-wise updates, per-item maps collected in order);
//! - a quantity that several items add into (a particle's block, a stresslet sum, a dot
//!   product) is summed in the serial loop's order, either by one task gathering the
//!   items in that order or by a serial pass over per-item results computed in parallel;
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

/// `f(item)` for every item of `items`, in parallel unless the pool is serial; the
/// results in the items' order.
pub fn map_mut<A: Send, R: Send>(items: &mut [A], f: impl Fn(&mut A) -> R + Sync) -> Vec<R> {
    if serial() {
        items.iter_mut().map(f).collect()
    } else {
        items.par_iter_mut().with_max_len(1).map(&f).collect()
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
