//! Helpers for the crate's own unit tests.

/// How many random cases a property test runs: `default`, or `RPL_PROPTEST_CASES` when set
/// (the slow suites scale up with it, never by default).
pub(crate) fn cases(default: usize) -> usize {
    std::env::var("RPL_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
