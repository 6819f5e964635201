//! [`Store`]: expensive artefacts shared by several figures of one `reproduce-figures` run (the
//! trained Chapter 5 networks, a simulation set that several figures plot), computed once on
//! first request and kept for the run. No process-wide statics: whoever runs the figures owns the
//! store (xtask creates one per run; [`run_one`](super::run_one) a fresh one), so a
//! figure run alone computes what it needs.

use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use crate::FigureError;

/// The key of one stored artefact: what it is, with every setting it depends on (e.g.
/// `"ch5/learned quick=true thesis_size=false"`).
pub type StoreKey = String;

/// A keyed, type-checked store of shared artefacts.
#[derive(Default)]
pub struct Store {
    items: Mutex<HashMap<StoreKey, Arc<dyn Any + Send + Sync>>>,
}

impl std::fmt::Debug for Store {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let keys: Vec<StoreKey> = self
            .items
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .keys()
            .cloned()
            .collect();
        f.debug_struct("Store").field("keys", &keys).finish()
    }
}

impl Store {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// The artefact stored under `key`, computing it with `compute` (outside the lock, so
    /// `compute` may itself ask the store) and storing it if absent. A failed computation stores
    /// nothing.
    ///
    /// # Errors
    /// `compute`'s error; [`FigureError::Store`] when `key` holds a value of another type.
    pub fn get_or_compute<T: Any + Send + Sync>(
        &self,
        key: impl Into<StoreKey>,
        compute: impl FnOnce() -> Result<T, FigureError>,
    ) -> Result<Arc<T>, FigureError> {
        let key = key.into();
        let found = self.lock().get(&key).cloned();
        let item = match found {
            Some(item) => item,
            None => {
                let value: Arc<dyn Any + Send + Sync> = Arc::new(compute()?);
                Arc::clone(self.lock().entry(key.clone()).or_insert(value))
            }
        };
        item.downcast::<T>().map_err(|_| FigureError::Store { key })
    }

    /// Number of stored artefacts.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether nothing is stored yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<StoreKey, Arc<dyn Any + Send + Sync>>> {
        self.items.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn computes_once_per_key_and_checks_types() {
        let store = Store::new();
        let calls = std::cell::Cell::new(0);
        let get = |k: &str| {
            store.get_or_compute(k, || {
                calls.set(calls.get() + 1);
                Ok(vec![1.0_f64, 2.0])
            })
        };
        let a = get("a").expect("computed");
        let b = get("a").expect("stored");
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(calls.get(), 1);
        get("b").expect("second key");
        assert_eq!((calls.get(), store.len()), (2, 2));
        let wrong = store.get_or_compute("a", || Ok(0_u8));
        assert!(matches!(wrong, Err(FigureError::Store { .. })));
        let failed = store.get_or_compute::<u8>("c", || {
            Err(FigureError::Store {
                key: "inner".into(),
            })
        });
        assert!(failed.is_err());
        assert_eq!(store.len(), 2, "a failed computation stores nothing");
    }
}
