//! Element access to one buffer from parallel workers that touch disjoint
//! elements (each contact's own history and j slot, each particle's j sums).
//! The access is bound to the borrow it came from; every access is an
//! `unsafe fn` whose caller states why no other worker touches the element.

use std::marker::PhantomData;

/// A mutable slice shared by the contact stage's tasks, each of which owns
/// some of its elements (see the callers' `// SAFETY:` comments).
pub(super) struct Disjoint<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: the elements are only reached through the unsafe accessors, whose
// callers guarantee that no two workers touch one element at the same time;
// the values themselves may move between threads (`T: Send`).
unsafe impl<T: Send> Send for Disjoint<'_, T> {}
// SAFETY: as for `Send`: shared references only hand out element access
// under the accessors' contracts.
unsafe impl<T: Send> Sync for Disjoint<'_, T> {}

impl<'a, T> Disjoint<'a, T> {
    /// Share `v` for the lifetime of its borrow.
    pub(super) fn new(v: &'a mut [T]) -> Self {
        Disjoint {
            ptr: v.as_mut_ptr(),
            len: v.len(),
            _borrow: PhantomData,
        }
    }

    /// Element `k`, exclusively.
    ///
    /// # Safety
    /// No other worker may access element `k` while the reference lives.
    #[inline]
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn get_mut(&self, k: usize) -> &mut T {
        assert!(k < self.len);
        // SAFETY: in bounds (checked) and inside the borrow `'a`; exclusive by
        // the caller's contract
        unsafe { &mut *self.ptr.add(k) }
    }

    /// Overwrite element `k`.
    ///
    /// # Safety
    /// No other worker may access element `k` meanwhile.
    #[inline]
    pub(super) unsafe fn write(&self, k: usize, value: T) {
        assert!(k < self.len);
        // SAFETY: in bounds (checked) and inside the borrow `'a`; exclusive by
        // the caller's contract
        unsafe { self.ptr.add(k).write(value) }
    }

    /// Hint the cache to fetch element `k` (its first and last byte) for
    /// writing (a no-op past the end or off x86-64).
    #[inline(always)]
    pub(super) fn prefetch_write(&self, k: usize) {
        #[cfg(target_arch = "x86_64")]
        if k < self.len {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_ET0};
            // SAFETY: a prefetch has no effect on memory; both bytes are
            // inside element k, which is in bounds
            unsafe {
                let p = self.ptr.add(k).cast::<i8>();
                _mm_prefetch(p, _MM_HINT_ET0);
                _mm_prefetch(p.add(size_of::<T>() - 1), _MM_HINT_ET0);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = k;
    }
}
