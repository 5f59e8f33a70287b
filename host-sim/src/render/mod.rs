//! What a run writes: files written whole or not at all ([`output`],
//! under a directory lock, with a checksum manifest), the records as CSV
//! ([`table`]), the report and summary ([`report`]) and the figures
//! ([`figure`]), each stamped with the build that made it ([`provenance`]).

pub mod figure;
pub mod lock;
pub mod manifest;
pub mod output;
pub mod provenance;
pub mod report;
pub mod table;
