//! Small shared utilities: a seeded PRNG (determinism: no unseeded randomness
//! anywhere in grasplab) and atomic file writing.

use std::io::Write;
use std::path::Path;

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, fast, seeded generator used for
/// joggling, test-set generation and benchmarks. Same seed, same sequence, on
/// every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 bits of precision.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A standard normal sample (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.next_f64().max(1e-300);
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A uniformly distributed unit vector in 3-D.
    pub fn unit3(&mut self) -> [f64; 3] {
        loop {
            let v = [self.normal(), self.normal(), self.normal()];
            let n = crate::geom::norm(v);
            if n > 1e-9 {
                return [v[0] / n, v[1] / n, v[2] / n];
            }
        }
    }
}

/// A temporary file name beside `name` (`.NAME.tmpPID-SERIAL-NANOS`), unique
/// per writer: two threads of one process, or two Slurm tasks on different
/// nodes that share a file system (and perhaps a pid), may write the same
/// file at once (measured: the pid alone let one thread's rename take the
/// other's temporary file).
pub fn temp_name(name: &str) -> String {
    static SERIAL: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let serial = SERIAL.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!(".{name}.tmp{}-{serial}-{nanos}", std::process::id())
}

/// Writes `bytes` to `path` atomically: a temporary file ([`temp_name`]) in
/// the same folder, flushed, then renamed over the target, so a reader never
/// sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(temp_name(&name));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// The default number of worker threads: every core the operating system
/// gives this process (1 when it cannot tell). The one place this default is
/// chosen; results never depend on it.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// An ordered parallel map over `0..n` on `threads` threads (at least 1).
///
/// Each thread builds its own state once with `init`, then takes the next
/// index from a shared counter and computes `work(&mut state, k)`. Before each
/// index it asks `go_on()` (e.g. a time budget): once that says no, threads
/// stop taking indices. An error from `init` or `work` stops every thread and
/// is returned (the first one recorded). Otherwise the results come back in
/// index order, cut to the prefix `0..m` that finished without a gap (all of
/// `0..n` unless `go_on` stopped the run), so the output depends only on the
/// inputs and on how far the run got, never on the thread count or timing.
pub fn ordered_map<S, R, E>(
    n: usize,
    threads: usize,
    init: impl Fn() -> Result<S, E> + Sync,
    work: impl Fn(&mut S, usize) -> Result<R, E> + Sync,
    go_on: impl Fn() -> bool + Sync,
) -> Result<Vec<R>, E>
where
    R: Send,
    E: Send,
{
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::new());
    let first_error: Mutex<Option<E>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                let mut state = match init() {
                    Ok(s) => s,
                    Err(e) => {
                        first_error.lock().unwrap().get_or_insert(e);
                        return;
                    }
                };
                loop {
                    if !go_on() || first_error.lock().unwrap().is_some() {
                        break;
                    }
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= n {
                        break;
                    }
                    match work(&mut state, k) {
                        Ok(r) => results.lock().unwrap().push((k, r)),
                        Err(e) => {
                            first_error.lock().unwrap().get_or_insert(e);
                            break;
                        }
                    }
                }
            });
        }
    });
    if let Some(e) = first_error.into_inner().unwrap() {
        return Err(e);
    }
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|(k, _)| *k);
    let done = results
        .iter()
        .enumerate()
        .take_while(|(i, (k, _))| i == k)
        .count();
    results.truncate(done);
    Ok(results.into_iter().map(|(_, r)| r).collect())
}

/// [`ordered_map`] without per-thread state, errors or a stop: `f(k)` for
/// every `k` in `0..n`, in index order.
pub fn par_map<R: Send>(n: usize, threads: usize, f: impl Fn(usize) -> R + Sync) -> Vec<R> {
    match ordered_map::<(), R, std::convert::Infallible>(
        n,
        threads,
        || Ok(()),
        |_, k| Ok(f(k)),
        || true,
    ) {
        Ok(v) => v,
        Err(e) => match e {},
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_map_keeps_index_order_for_any_thread_count() {
        let want: Vec<u64> = (0..200u64).map(|k| k * k).collect();
        for t in [1, 2, 7] {
            assert_eq!(par_map(200, t, |k| (k as u64) * (k as u64)), want);
        }
    }

    #[test]
    fn ordered_map_returns_an_error_and_a_finished_prefix() {
        let r: Result<Vec<usize>, String> = ordered_map(
            50,
            3,
            || Ok(()),
            |_, k| {
                if k == 17 {
                    Err(format!("bad {k}"))
                } else {
                    Ok(k)
                }
            },
            || true,
        );
        assert_eq!(r, Err("bad 17".to_string()));
        // A stop after 10 indices were handed out: the prefix 0..10.
        let taken = std::sync::atomic::AtomicUsize::new(0);
        let r: Result<Vec<usize>, ()> = ordered_map(
            50,
            2,
            || Ok(()),
            |_, k| Ok(k),
            || taken.fetch_add(1, std::sync::atomic::Ordering::SeqCst) < 10,
        );
        let r = r.unwrap();
        assert!(
            r.len() <= 10 && r.iter().enumerate().all(|(i, k)| i == *k),
            "{r:?}"
        );
    }
}

/// An optional number written as a plain number in RON (`length_unit: 100.0`,
/// not `Some(100.0)`); for `#[serde(default, with = "crate::util::plain_some")]`.
pub(crate) mod plain_some {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// A present value is `Some`.
    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        d: D,
    ) -> Result<Option<T>, D::Error> {
        T::deserialize(d).map(Some)
    }

    /// `Some(v)` is written as `v`, `None` as none.
    pub fn serialize<S: Serializer, T: Serialize>(u: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match u {
            Some(v) => v.serialize(s),
            None => s.serialize_none(),
        }
    }
}
