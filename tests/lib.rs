//! Workspace-level reproduction tests (see `table_2_3.rs`, `peaks.rs`).
