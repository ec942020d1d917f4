//! Deterministic parallel helpers: every parallel loop works on chunks of a fixed size
//! ([`CHUNK`]) that never depends on the pool size, and reductions combine chunk results in
//! chunk order, so results are bit-identical for any number of rayon threads.

use rayon::prelude::*;

/// Fixed work-chunk length of every parallel loop in the engine.
pub const CHUNK: usize = 2048;

/// Sum of `f(k)` for `k in 0..n`, summed within fixed chunks and then across chunks in order.
pub fn ordered_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let nchunks = n.div_ceil(CHUNK);
    let parts: Vec<f64> = (0..nchunks)
        .into_par_iter()
        .map(|c| {
            let mut s = 0.0;
            for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                s += f(k);
            }
            s
        })
        .collect();
    parts.iter().sum()
}
