//! Cross-crate tests live in `tests/tests/`: pack -> carve -> lab test pipelines that no
//! single crate can check alone.
