//! The tie rule (SPEC §4 ties): two scores are equal when they differ by at
//! most `tol * max(|a|, |b|)`.

use crate::Real;

/// Whether every (non-NaN) score ties with the best, so that no mode is
/// better than another; true for no scores.
pub fn all_tie<R: Real>(scores: &[R], tol: R) -> bool {
    let mut it = scores.iter().copied().filter(|s| !s.r_is_nan());
    let Some(first) = it.next() else {
        return true;
    };
    let (lo, hi) = it.fold((first, first), |(lo, hi), s| (lo.r_min(s), hi.r_max(s)));
    ties(lo, hi, tol)
}

/// Whether `a` and `b` are equal within relative tolerance `tol`.
#[inline]
pub fn ties<R: Real>(a: R, b: R, tol: R) -> bool {
    (a - b).r_abs() <= tol * a.r_abs().r_max(b.r_abs())
}

/// The tie rule (module docs). NaN scores never win; with no usable score
/// the current mode is kept.
pub fn choose<R: Real>(scores: &[R], current: usize, maximise: bool, tol: R) -> usize {
    let better = |a: R, b: R| if maximise { a > b } else { a < b };
    let mut best: Option<R> = None;
    for &s in scores {
        if s.r_is_nan() {
            continue;
        }
        best = Some(match best {
            Some(b) if !better(s, b) => b,
            _ => s,
        });
    }
    let Some(best) = best else {
        return current;
    };
    if let Some(&c) = scores.get(current)
        && ties(c, best, tol)
    {
        return current;
    }
    scores
        .iter()
        .position(|&s| ties(s, best, tol))
        .unwrap_or(current)
}
