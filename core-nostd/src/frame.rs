//! Frames on a byte stream: postcard messages with a CRC-32, COBS-encoded so
//! that every frame ends in the only zero byte it contains. Golden traces
//! ([`crate::trace`]) and the control-loop link ([`crate::link`]) are both
//! sequences of such frames.
//!
//! A frame is the COBS encoding of the postcard encoding of a [`Checked`]:
//! the message, then `crc32(postcard(message))` as a varint. A receiver
//! finds a frame's end by its zero byte, so a corrupt frame costs only
//! itself: the next zero starts the next one.

use serde::{Deserialize, Serialize, de::DeserializeOwned};

/// A message with the CRC-32 (IEEE 802.3) of its postcard encoding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checked<T> {
    /// The message.
    pub frame: T,
    /// `crc32(postcard(frame))`.
    pub crc: u32,
}

/// Why a frame was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameError {
    /// COBS or postcard decoding failed (corrupt or truncated).
    Decode,
    /// The frame decoded but its CRC does not match.
    Checksum,
    /// A buffer is too small for the frame.
    TooLarge,
}

impl core::fmt::Display for FrameError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Decode => "a frame is corrupt or truncated",
            Self::Checksum => "a frame fails its CRC check",
            Self::TooLarge => "a frame is larger than its buffer",
        })
    }
}

impl core::error::Error for FrameError {}

/// CRC-32 (IEEE 802.3, reflected, polynomial `0xEDB88320`), bitwise: no
/// table, so no flash spent on one.
///
/// ```
/// assert_eq!(intent_core::frame::crc32(b"123456789"), 0xCBF4_3926);
/// ```
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// Encodes `message` as one frame (ending in its zero byte) into `out`,
/// using `scratch` for the plain encoding whose CRC the frame carries.
/// Returns the frame: the first bytes of `out`.
///
/// ```
/// use intent_core::frame::{decode_frame, encode_frame};
/// let (mut plain, mut out) = ([0u8; 32], [0u8; 32]);
/// let frame = encode_frame(&(7u8, -1i32), &mut plain, &mut out).unwrap();
/// assert_eq!(frame.last(), Some(&0));
/// let n = frame.len();
/// assert_eq!(decode_frame::<(u8, i32)>(&mut out[..n]), Ok((7, -1)));
/// ```
pub fn encode_frame<'o, T: Serialize>(
    message: &T,
    scratch: &mut [u8],
    out: &'o mut [u8],
) -> Result<&'o mut [u8], FrameError> {
    let plain = postcard::to_slice(message, scratch).map_err(|_| FrameError::TooLarge)?;
    let checked = Checked {
        frame: message,
        crc: crc32(plain),
    };
    postcard::to_slice_cobs(&checked, out).map_err(|_| FrameError::TooLarge)
}

/// Decodes one frame (ending in its zero byte, or at the end of `frame`) in
/// place, and checks its CRC over the bytes received. A message whose type
/// validates on deserialisation (a distribution, a mode set) is checked by
/// that too.
pub fn decode_frame<T: DeserializeOwned>(frame: &mut [u8]) -> Result<T, FrameError> {
    let n = cobs::decode_in_place(frame).map_err(|_| FrameError::Decode)?;
    let plain = frame.get(..n).ok_or(FrameError::Decode)?;
    let (message, rest) = postcard::take_from_bytes::<T>(plain).map_err(|_| FrameError::Decode)?;
    let body = &plain[..n - rest.len()];
    let (crc, tail) = postcard::take_from_bytes::<u32>(rest).map_err(|_| FrameError::Decode)?;
    if !tail.is_empty() {
        return Err(FrameError::Decode);
    }
    if crc32(body) != crc {
        return Err(FrameError::Checksum);
    }
    Ok(message)
}

/// Collects a byte stream into frames: bytes go in one at a time, and each
/// zero byte completes a frame (the bytes before it, the zero included).
/// Fixed capacity `N`; a frame longer than that is dropped whole and
/// reported as [`FrameError::TooLarge`] when its zero arrives, so the stream
/// stays in step.
///
/// ```
/// use intent_core::frame::{FrameBuffer, FrameError};
/// let mut b = FrameBuffer::<4>::new();
/// assert_eq!(b.push(1), None);
/// assert_eq!(b.push(2), None);
/// assert_eq!(b.push(0).map(|f| f.map(|f| f.len())), Some(Ok(3)));
/// for x in [1, 2, 3, 4, 5] {
///     assert_eq!(b.push(x), None);
/// }
/// assert_eq!(b.push(0).map(|f| f.map(|f| f.len())), Some(Err(FrameError::TooLarge)));
/// assert_eq!(b.push(9), None); // the next frame starts clean
/// ```
#[derive(Debug, Clone)]
pub struct FrameBuffer<const N: usize> {
    bytes: [u8; N],
    len: usize,
    overflowed: bool,
}

impl<const N: usize> Default for FrameBuffer<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> FrameBuffer<N> {
    /// An empty buffer.
    pub const fn new() -> Self {
        Self {
            bytes: [0; N],
            len: 0,
            overflowed: false,
        }
    }

    /// Adds one byte. On a zero byte, returns the completed frame (or
    /// `TooLarge` when it did not fit) and starts the next one.
    pub fn push(&mut self, byte: u8) -> Option<Result<&mut [u8], FrameError>> {
        if self.len < N {
            self.bytes[self.len] = byte;
            self.len += 1;
        } else {
            self.overflowed = true;
        }
        if byte != 0 {
            return None;
        }
        let (len, overflowed) = (self.len, self.overflowed);
        self.len = 0;
        self.overflowed = false;
        Some(if overflowed {
            Err(FrameError::TooLarge)
        } else {
            Ok(&mut self.bytes[..len])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_longer_than_the_buffer_is_dropped_whole() {
        // N = 3: "1 2 0" fits exactly; "1 2 3 0" does not, and the bytes
        // after its zero form the next frame unharmed.
        let mut b = FrameBuffer::<3>::new();
        assert_eq!(b.push(1), None);
        assert_eq!(b.push(2), None);
        assert_eq!(b.push(0).unwrap().unwrap(), &[1, 2, 0]);
        for x in [1, 2, 3] {
            assert_eq!(b.push(x), None);
        }
        assert_eq!(b.push(0).unwrap(), Err(FrameError::TooLarge));
        assert_eq!(b.push(5), None);
        assert_eq!(b.push(0).unwrap().unwrap(), &[5, 0]);
    }

    #[test]
    fn small_buffers_are_refused_not_overrun() {
        let (mut plain, mut out) = ([0u8; 2], [0u8; 64]);
        assert_eq!(
            encode_frame(&[1u32, 2, 3, 4], &mut plain, &mut out),
            Err(FrameError::TooLarge)
        );
        let (mut plain, mut out) = ([0u8; 64], [0u8; 3]);
        assert_eq!(
            encode_frame(&[1u32, 2, 3, 4], &mut plain, &mut out),
            Err(FrameError::TooLarge)
        );
    }
}
