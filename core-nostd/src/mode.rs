//! Control modes, mode sets and the command hypercube `U^m` (paper §III-B,
//! SPEC §2).

use crate::{Command, MAX_DIMS, MAX_MODES, Real};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Why a control mode or a mode set is not valid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModeError {
    /// A mode must reach at least one dimension.
    EmptyMode,
    /// A dimension index is not below the space's dimension count.
    DimensionOutOfRange,
    /// The space has zero dimensions or more than [`MAX_DIMS`].
    BadDimensionCount,
    /// A mode set needs at least one mode.
    NoModes,
    /// More modes than [`MAX_MODES`].
    TooManyModes,
    /// The union of the modes is not every controllable dimension.
    DoesNotCover,
    /// A mode index is not below the number of modes.
    ModeOutOfRange,
}

impl fmt::Display for ModeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::EmptyMode => "a control mode must reach at least one dimension",
            Self::DimensionOutOfRange => "a control mode names a dimension the space does not have",
            Self::BadDimensionCount => "the number of controllable dimensions must be 1..=6",
            Self::NoModes => "a mode set needs at least one mode",
            Self::TooManyModes => "more control modes than the core's capacity (16)",
            Self::DoesNotCover => "the union of the control modes does not cover every dimension",
            Self::ModeOutOfRange => "mode index is not in the mode set",
        })
    }
}

impl core::error::Error for ModeError {}

/// A control mode `m`: a non-empty subset of the controllable dimensions,
/// stored as a bit set (bit `k` is dimension `k`, zero-based).
///
/// ```
/// use intent_core::ControlMode;
/// let m = ControlMode::from_dims(&[0, 2]).unwrap();
/// assert_eq!(m.len(), 2);
/// assert!(m.contains(2) && !m.contains(1));
/// assert_eq!(m.vertex_count(), 4);
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub struct ControlMode(u8);

impl TryFrom<u8> for ControlMode {
    type Error = ModeError;
    fn try_from(bits: u8) -> Result<Self, ModeError> {
        Self::from_bits(bits)
    }
}

impl From<ControlMode> for u8 {
    fn from(m: ControlMode) -> u8 {
        m.0
    }
}

impl fmt::Debug for ControlMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// Prints one-based dimensions, as the paper's Table II does: `[1,2]`.
impl fmt::Display for ControlMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        for (i, k) in self.dims().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            write!(f, "{}", k + 1)?;
        }
        f.write_str("]")
    }
}

impl ControlMode {
    /// A mode from zero-based dimension indices (repeats are harmless).
    pub fn from_dims(dims: &[usize]) -> Result<Self, ModeError> {
        let mut bits = 0u8;
        for &k in dims {
            if k >= MAX_DIMS {
                return Err(ModeError::DimensionOutOfRange);
            }
            bits |= 1 << k;
        }
        Self::from_bits(bits)
    }

    /// A mode from its bit set; bits at or above [`MAX_DIMS`] are rejected.
    pub fn from_bits(bits: u8) -> Result<Self, ModeError> {
        if bits == 0 {
            Err(ModeError::EmptyMode)
        } else if u32::from(bits) >> MAX_DIMS != 0 {
            Err(ModeError::DimensionOutOfRange)
        } else {
            Ok(Self(bits))
        }
    }

    /// The mode reaching dimension `k` alone.
    pub fn single(k: usize) -> Result<Self, ModeError> {
        Self::from_dims(&[k])
    }

    /// The bit set.
    #[inline]
    pub fn bits(self) -> u8 {
        self.0
    }

    /// `|m|`, the number of dimensions the mode reaches.
    #[inline]
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Always false: a mode reaches at least one dimension.
    #[inline]
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether the mode reaches dimension `k`.
    #[inline]
    pub fn contains(self, k: usize) -> bool {
        k < MAX_DIMS && self.0 & (1 << k) != 0
    }

    /// The dimensions, ascending.
    pub fn dims(self) -> impl Iterator<Item = usize> {
        (0..MAX_DIMS).filter(move |&k| self.0 & (1 << k) != 0)
    }

    /// `|Vert(U^m)| = 2^|m|`.
    #[inline]
    pub fn vertex_count(self) -> usize {
        1 << self.len()
    }

    /// Vertex `i` of `U^m` (SPEC §2): component `j` of the mode (in ascending
    /// dimension order) is `+v_lim` when bit `j` of `i` is clear and `-v_lim`
    /// when it is set; dimensions outside the mode are zero. `None` when `i`
    /// is not below [`vertex_count`](Self::vertex_count).
    ///
    /// ```
    /// use intent_core::ControlMode;
    /// let m = ControlMode::from_dims(&[1, 2]).unwrap();
    /// let v = m.vertex::<f64>(2, 0.5).unwrap();
    /// assert_eq!(v.as_slice(), &[0.0, 0.5, -0.5, 0.0, 0.0, 0.0]);
    /// assert!(m.vertex::<f64>(4, 0.5).is_none());
    /// ```
    pub fn vertex<R: Real>(self, i: usize, v_lim: R) -> Option<Command<R>> {
        if i >= self.vertex_count() {
            return None;
        }
        let mut u = Command::<R>::zeros();
        for (j, k) in self.dims().enumerate() {
            u[k] = if i & (1 << j) == 0 { v_lim } else { -v_lim };
        }
        Some(u)
    }

    /// All vertices of `U^m`, without allocation.
    pub fn vertices<R: Real>(self, v_lim: R) -> impl Iterator<Item = Command<R>> {
        (0..self.vertex_count()).filter_map(move |i| self.vertex(i, v_lim))
    }

    /// Zeroes the components of `u` outside the mode: what an interface that
    /// reaches only this mode can send.
    pub fn restrict<R: Real>(self, u: &Command<R>) -> Command<R> {
        let mut out = *u;
        for k in 0..MAX_DIMS {
            if !self.contains(k) {
                out[k] = R::zero();
            }
        }
        out
    }
}

/// A valid mode set `M` over `n_k` dimensions: 1..=16 non-empty modes whose
/// union is every dimension. A dimension may be in several modes.
///
/// ```
/// use intent_core::{ControlMode, ModeSet, ModeError};
/// let m = |d: &[usize]| ControlMode::from_dims(d).unwrap();
/// let set = ModeSet::new(3, &[m(&[0, 1]), m(&[2])]).unwrap();
/// assert_eq!(set.len(), 2);
/// assert_eq!(ModeSet::new(3, &[m(&[0, 1])]), Err(ModeError::DoesNotCover));
/// assert_eq!(ModeSet::singles(2).unwrap().get(1), Some(m(&[1])));
/// ```
#[derive(Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "ModeSetWire", into = "ModeSetWire")]
pub struct ModeSet {
    modes: heapless::Vec<ControlMode, MAX_MODES>,
    n_dims: u8,
}

#[derive(Serialize, Deserialize)]
struct ModeSetWire {
    n_dims: u8,
    modes: heapless::Vec<ControlMode, MAX_MODES>,
}

impl TryFrom<ModeSetWire> for ModeSet {
    type Error = ModeError;
    fn try_from(w: ModeSetWire) -> Result<Self, ModeError> {
        Self::new(usize::from(w.n_dims), &w.modes)
    }
}

impl From<ModeSet> for ModeSetWire {
    fn from(s: ModeSet) -> Self {
        Self {
            n_dims: s.n_dims,
            modes: s.modes,
        }
    }
}

impl fmt::Debug for ModeSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// Prints as the paper's Table II does: `{[1,2],[3]}`.
impl fmt::Display for ModeSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("{")?;
        for (i, m) in self.modes.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            write!(f, "{m}")?;
        }
        f.write_str("}")
    }
}

impl ModeSet {
    /// Validates and builds a mode set over `n_dims` dimensions.
    pub fn new(n_dims: usize, modes: &[ControlMode]) -> Result<Self, ModeError> {
        if n_dims == 0 || n_dims > MAX_DIMS {
            return Err(ModeError::BadDimensionCount);
        }
        if modes.is_empty() {
            return Err(ModeError::NoModes);
        }
        if modes.len() > MAX_MODES {
            return Err(ModeError::TooManyModes);
        }
        let all = (1u8 << n_dims) - 1;
        let mut union = 0u8;
        let mut list = heapless::Vec::new();
        for &m in modes {
            if m.is_empty() {
                return Err(ModeError::EmptyMode);
            }
            if m.bits() & !all != 0 {
                return Err(ModeError::DimensionOutOfRange);
            }
            union |= m.bits();
            list.push(m).map_err(|_| ModeError::TooManyModes)?;
        }
        if union != all {
            return Err(ModeError::DoesNotCover);
        }
        Ok(Self {
            modes: list,
            n_dims: n_dims as u8,
        })
    }

    /// One mode per dimension, `{[1], [2], ..., [n]}`: what a 1-D interface
    /// gives.
    pub fn singles(n_dims: usize) -> Result<Self, ModeError> {
        if n_dims == 0 || n_dims > MAX_DIMS {
            return Err(ModeError::BadDimensionCount);
        }
        let mut modes = [ControlMode(1); MAX_DIMS];
        for (k, m) in modes.iter_mut().enumerate() {
            *m = ControlMode(1 << k);
        }
        Self::new(n_dims, modes.get(..n_dims).unwrap_or(&[]))
    }

    /// Number of modes `n_m`.
    #[inline]
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Always false: a valid set has at least one mode.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// Number of controllable dimensions `n_k`.
    #[inline]
    pub fn n_dims(&self) -> usize {
        usize::from(self.n_dims)
    }

    /// Mode `i`.
    #[inline]
    pub fn get(&self, i: usize) -> Option<ControlMode> {
        self.modes.get(i).copied()
    }

    /// The modes in order.
    #[inline]
    pub fn modes(&self) -> &[ControlMode] {
        &self.modes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::format;

    #[test]
    fn vertex_count_is_two_to_the_mode_size() {
        for bits in 1u8..64 {
            let m = ControlMode::from_bits(bits).unwrap();
            let n = m.vertices::<f64>(1.0).count();
            assert_eq!(n, 1 << bits.count_ones());
            // Every vertex has |m| components at +-1 and the rest zero.
            for v in m.vertices::<f64>(1.0) {
                for k in 0..MAX_DIMS {
                    let expect_abs = if m.contains(k) { 1.0 } else { 0.0 };
                    assert_eq!(v[k].abs(), expect_abs);
                }
            }
        }
    }

    #[test]
    fn vertices_are_distinct() {
        let m = ControlMode::from_dims(&[0, 1, 2]).unwrap();
        let vs: heapless::Vec<Command<f64>, 8> = m.vertices(1.0).collect();
        for i in 0..vs.len() {
            for j in 0..i {
                assert_ne!(vs[i], vs[j]);
            }
        }
    }

    #[test]
    fn mode_set_validation() {
        let m = |d: &[usize]| ControlMode::from_dims(d).unwrap();
        assert_eq!(
            ModeSet::new(0, &[m(&[0])]),
            Err(ModeError::BadDimensionCount)
        );
        assert_eq!(
            ModeSet::new(7, &[m(&[0])]),
            Err(ModeError::BadDimensionCount)
        );
        assert_eq!(ModeSet::new(2, &[]), Err(ModeError::NoModes));
        assert_eq!(
            ModeSet::new(2, &[m(&[0, 2])]),
            Err(ModeError::DimensionOutOfRange)
        );
        assert_eq!(
            ModeSet::new(2, &[m(&[0]); 17]),
            Err(ModeError::TooManyModes)
        );
        assert_eq!(ControlMode::from_bits(0), Err(ModeError::EmptyMode));
        assert_eq!(
            ControlMode::from_bits(64),
            Err(ModeError::DimensionOutOfRange)
        );
        // Overlapping modes are allowed (Table II, SE(3) row 3).
        let s = ModeSet::new(6, &[m(&[0, 1]), m(&[0, 2]), m(&[3, 4]), m(&[5])]).unwrap();
        assert_eq!(format!("{s}"), "{[1,2],[1,3],[4,5],[6]}");
    }

    #[test]
    fn restrict_zeroes_other_dims() {
        let m = ControlMode::from_dims(&[1]).unwrap();
        let u = Command::<f64>::from_column_slice(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(m.restrict(&u).as_slice(), &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0]);
    }
}
