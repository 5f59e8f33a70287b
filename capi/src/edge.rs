//! The checks every pointer from C passes before it is used: not NULL,
//! aligned for its type, and (for arrays) not longer than the core's
//! capacity. All of this crate's `unsafe` is here and in the functions that
//! call these helpers, each dereference justified by these checks and the
//! contract documented on the exported function.

#![allow(unsafe_code)]

use crate::status::IntentStatus;

/// A shared reference to a caller's value.
///
/// # Safety
/// `p`, when not NULL and aligned, must point to a readable, initialised
/// `T` that outlives `'a` and is not written during it. Every `T` used here
/// is a plain C struct of integers and floats, for which any bit pattern is
/// a valid value.
pub unsafe fn input<'a, T>(p: *const T) -> Result<&'a T, IntentStatus> {
    if p.is_null() {
        return Err(IntentStatus::NullPointer);
    }
    if !p.is_aligned() {
        return Err(IntentStatus::Misaligned);
    }
    // SAFETY: non-NULL and aligned (checked above); readable, initialised
    // and unaliased by writes for `'a` by the caller's contract.
    Ok(unsafe { &*p })
}

/// A caller's array of `n` values; NULL is accepted when `n` is 0.
///
/// # Safety
/// As [`input`], for `n` consecutive values.
pub unsafe fn array<'a, T>(p: *const T, n: usize) -> Result<&'a [T], IntentStatus> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(IntentStatus::NullPointer);
    }
    if !p.is_aligned() {
        return Err(IntentStatus::Misaligned);
    }
    // SAFETY: non-NULL, aligned, and `n` readable values by the contract;
    // callers bound `n` by the core's capacity before calling, so the
    // slice's size cannot exceed `isize::MAX`.
    Ok(unsafe { core::slice::from_raw_parts(p, n) })
}

/// Checks that `p` may receive a `T`, before any work whose result it is
/// to receive.
pub fn output<T>(p: *mut T) -> Result<*mut T, IntentStatus> {
    if p.is_null() {
        Err(IntentStatus::NullPointer)
    } else if !p.is_aligned() {
        Err(IntentStatus::Misaligned)
    } else {
        Ok(p)
    }
}

/// Writes `value` through a pointer that [`output`] accepted.
///
/// # Safety
/// `p` must have passed [`output`] and point to writable memory for a `T`
/// (the caller's contract). `T` has no destructor, so overwriting whatever
/// the memory held leaks nothing.
pub unsafe fn write<T: Copy>(p: *mut T, value: T) {
    // SAFETY: non-NULL and aligned (by `output`), writable (by contract).
    unsafe { p.write(value) }
}

/// A caller's byte buffer of `len` bytes, writable; NULL only when `len`
/// is 0.
///
/// # Safety
/// `p` must point to `len` writable bytes that nothing else touches during
/// `'a`.
pub unsafe fn bytes_mut<'a>(p: *mut u8, len: usize) -> Result<&'a mut [u8], IntentStatus> {
    if len == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(IntentStatus::NullPointer);
    }
    if len > isize::MAX as usize {
        return Err(IntentStatus::BufferTooSmall);
    }
    // SAFETY: non-NULL, `len` writable bytes by contract, no larger than
    // `isize::MAX` (checked), bytes need no alignment.
    Ok(unsafe { core::slice::from_raw_parts_mut(p, len) })
}
