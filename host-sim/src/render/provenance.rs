//! Where a result came from: the exact build (version, source digest,
//! commit) and the format of the records, written into every
//! `summary.json`, `sweep.json` and `shard.json` and compared by `merge`.

use serde::{Deserialize, Serialize};

/// The layout of the records a run stores (the shard's `records.bin`, the
/// columns of `trials.csv`). Raised whenever either changes, so that a
/// merge never reads one layout as another.
///
/// 2: a shard record names its condition by an index into the shard's own
/// table of condition names (1 stored its position in the first cell's
/// list).
pub const RECORD_FORMAT: u32 = 2;

/// The build that made a result.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Build {
    /// The crate version.
    pub version: String,
    /// SHA-256 over every source file of the binary (host-sim's and the
    /// core's sources, manifests and assets, the lock file), made at build
    /// time: two builds with the same digest compute the same results.
    pub source_sha256: String,
    /// The git commit of the tree it was built from (`unknown` when built
    /// outside a git checkout). Informational: the digest decides.
    pub commit: String,
}

impl Build {
    /// This binary's build.
    pub fn current() -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").into(),
            source_sha256: env!("HOST_SIM_SOURCE_SHA256").into(),
            commit: env!("HOST_SIM_COMMIT").into(),
        }
    }

    /// Whether `other` computes the same results (same version and
    /// sources; the commit may differ, say, by a README change).
    pub fn same_code(&self, other: &Build) -> bool {
        self.version == other.version && self.source_sha256 == other.source_sha256
    }

    /// `version (sources abcdef012345, commit 0123456789ab)`, for messages.
    pub fn short(&self) -> String {
        let cut = |s: &str| s.chars().take(12).collect::<String>();
        format!(
            "{} (sources {}, commit {})",
            self.version,
            cut(&self.source_sha256),
            cut(&self.commit)
        )
    }
}

/// The JSON every output document carries: `build` and `record_format`.
pub fn json() -> serde_json::Value {
    serde_json::json!({
        "build": Build::current(),
        "record_format": RECORD_FORMAT,
    })
}

/// Lower-case hex of `bytes`' SHA-256.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest as _;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_build_is_embedded() {
        let b = Build::current();
        // A SHA-256 in hex: 64 characters, made by build.rs.
        assert_eq!(b.source_sha256.len(), 64, "{b:?}");
        assert!(b.source_sha256.bytes().all(|c| c.is_ascii_hexdigit()));
        assert!(!b.commit.is_empty());
        assert!(b.same_code(&b.clone()));
        let other = Build {
            source_sha256: "0".repeat(64),
            ..b.clone()
        };
        assert!(!b.same_code(&other));
    }

    #[test]
    fn sha256_of_abc_is_the_standard_vector() {
        // FIPS 180-2's example "abc".
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
