//! Reserved module; see ARCHITECTURE.md.
