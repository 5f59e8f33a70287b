//! Cross-crate tests: the host recorder, the firmware's replayer and the core
//! agree; see `tests/`.
