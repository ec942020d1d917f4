//! Four-lane AVX2 helpers shared by the vectorised loops (`interactions::avx`, `integration::avx`):
//! building a vector from four scalars or four 2D vectors, and reading its lanes back. They
//! move values only, so the loops' arithmetic stays lane-for-lane the scalar arithmetic.

use glam::DVec2;
use std::arch::x86_64::*;

/// A vector whose lane `k` is `$e` (evaluated for k = 0..3, written out, so that nothing
/// is left to a closure call).
macro_rules! lanes4 {
    (|$k:ident| $e:expr) => {{
        let a0 = {
            let $k = 0usize;
            $e
        };
        let a1 = {
            let $k = 1usize;
            $e
        };
        let a2 = {
            let $k = 2usize;
            $e
        };
        let a3 = {
            let $k = 3usize;
            $e
        };
        _mm256_set_pd(a3, a2, a1, a0)
    }};
}

pub(crate) use lanes4;

/// The x and the y components of four vectors, each as one vector (lane k from the k-th).
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn xy4(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> (__m256d, __m256d) {
    // [a.x a.y c.x c.y] and [b.x b.y d.x d.y], then interleaved within each 128-bit half.
    let ac = _mm256_set_m128d(_mm_set_pd(c.y, c.x), _mm_set_pd(a.y, a.x));
    let bd = _mm256_set_m128d(_mm_set_pd(d.y, d.x), _mm_set_pd(b.y, b.x));
    (_mm256_unpacklo_pd(ac, bd), _mm256_unpackhi_pd(ac, bd))
}

/// The four lanes of a vector.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn lanes(v: __m256d) -> [f64; 4] {
    let lo = _mm256_castpd256_pd128(v);
    let hi = _mm256_extractf128_pd::<1>(v);
    [
        _mm_cvtsd_f64(lo),
        _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)),
        _mm_cvtsd_f64(hi),
        _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)),
    ]
}
