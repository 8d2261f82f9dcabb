//! Modal updating (being built).
