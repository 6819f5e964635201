//! Workspace-level reproduction tests (see `table_2_3.rs`, `peaks.rs`, `sweep_hulls.rs`).
//!
//! The README is included below so that its Rust example is compiled and run as a doc-test.
#![doc = include_str!("../README.md")]
