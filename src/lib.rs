//! Workspace-level integration tests and benchmarks of ce150; no code of its own.
