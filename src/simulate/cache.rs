//! Results a sweep's runs share (a bridge's modes, a wind speed's field and modal block), built
//! once per process while they are in use: the same numbers as building them again, so a run's
//! bytes do not depend on which runs came before it in the process.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

/// A process-wide cache of shared results keyed by everything they are built from; it keeps
/// the `keep` most recently built (first in, first out).
pub(super) struct ProcessCache<K, V> {
    entries: Mutex<VecDeque<(K, Arc<V>)>>,
    keep: usize,
}

impl<K: PartialEq, V> ProcessCache<K, V> {
    pub const fn new(keep: usize) -> ProcessCache<K, V> {
        ProcessCache {
            entries: Mutex::new(VecDeque::new()),
            keep,
        }
    }

    /// The result for `key`, built by `build` when the cache does not hold it. Two workers that
    /// miss at once both build it (the same result); the lock is not held while building.
    pub fn get_or_build<E>(
        &self,
        key: K,
        build: impl FnOnce() -> Result<V, E>,
    ) -> Result<Arc<V>, E> {
        if let Some(value) = self.lookup(&key) {
            return Ok(value);
        }
        let value = Arc::new(build()?);
        let mut entries = self.entries.lock().expect("not poisoned");
        if !entries.iter().any(|(k, _)| *k == key) {
            if entries.len() >= self.keep {
                entries.pop_front();
            }
            entries.push_back((key, value.clone()));
        }
        Ok(value)
    }

    fn lookup(&self, key: &K) -> Option<Arc<V>> {
        let entries = self.entries.lock().expect("not poisoned");
        entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_once_per_key_and_keeps_the_latest() {
        let cache: ProcessCache<u32, String> = ProcessCache::new(2);
        let mut builds = 0;
        let mut get = |key: u32| {
            cache
                .get_or_build(key, || {
                    builds += 1;
                    Ok::<_, ()>(format!("v{key}"))
                })
                .unwrap()
        };
        let first = get(1);
        assert!(Arc::ptr_eq(&first, &get(1)));
        get(2);
        get(3); // evicts 1
        get(1);
        assert_eq!(builds, 4);
        let failed = cache.get_or_build(9, || Err::<String, _>("no"));
        assert_eq!(failed, Err("no"));
        assert!(cache.lookup(&9).is_none());
    }
}
