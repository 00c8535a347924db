//! Values of several cases side by side, one lane per case (`[f64; W]`), for the kernels
//! that run W cases of one structure in lockstep (issue 18; docs/LOCKSTEP.md): lane
//! buffers that start on a cache line.
//!
//! Each kernel picks its AVX2 build at run time with its own `#[target_feature(enable =
//! "avx2")]` method over an `#[inline(always)]` body. A shared `with_avx2(|| body)`
//! helper was tried: the closure was not compiled inside the AVX2 function, and the
//! go/no-go set took 39.6 µs instead of 27.8.

/// W values, one per lane.
pub type Lanes<const W: usize> = [f64; W];

/// A value with an all-zero constant, for [`array_of`]: f64 and arrays of them.
pub trait Zeroed: Copy {
    const ZERO: Self;
}

impl Zeroed for f64 {
    const ZERO: f64 = 0.0;
}

impl<T: Zeroed, const N: usize> Zeroed for [T; N] {
    const ZERO: Self = [T::ZERO; N];
}

/// `[f(0), f(1), …]`, as `std::array::from_fn`, but always inlined with `f` into its
/// caller: the lane kernels' AVX2 builds called `from_fn`'s out-of-line baseline-x86
/// instances (5.5 % of the paper study's time under perf, each call a `vzeroupper`
/// and a stalled reload of its result). The same values in the same order.
#[inline(always)]
pub fn array_of<T: Zeroed, const N: usize>(mut f: impl FnMut(usize) -> T) -> [T; N] {
    let mut out = [T::ZERO; N];
    for (i, v) in out.iter_mut().enumerate() {
        *v = f(i);
    }
    out
}

/// `array.map(f)` with each element's lane: `[f(0, a₀), f(1, a₁), …]` (for arrays of
/// borrows, `each_mut().map`, which `from_fn` cannot take apart).
pub fn map_lanes<T, U, const W: usize>(array: [T; W], mut f: impl FnMut(usize, T) -> U) -> [U; W] {
    let mut l = 0;
    array.map(|a| {
        let u = f(l, a);
        l += 1;
        u
    })
}

/// A cache line of f64s.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Line([f64; 8]);

/// A zeroed buffer of lanes that starts on a cache line, so that with W·8 bytes dividing
/// 64 no lane straddles two lines (an unaligned buffer made the same factorisation take
/// 16 or 23 µs from one allocation to the next).
#[derive(Debug, Clone)]
pub struct LaneVec<const W: usize> {
    lines: Vec<Line>,
    len: usize,
}

impl<const W: usize> LaneVec<W> {
    pub fn zeros(len: usize) -> Self {
        LaneVec {
            lines: vec![Line([0.0; 8]); (len * W).div_ceil(8)],
            len,
        }
    }
}

impl<const W: usize> std::ops::Deref for LaneVec<W> {
    type Target = [Lanes<W>];
    fn deref(&self) -> &[Lanes<W>] {
        // SAFETY: `lines` holds at least len·W f64s, contiguous (Line is 8 f64s, no
        // padding), and [f64; W] has the alignment and layout of f64s.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr().cast::<Lanes<W>>(), self.len) }
    }
}

impl<const W: usize> std::ops::DerefMut for LaneVec<W> {
    fn deref_mut(&mut self) -> &mut [Lanes<W>] {
        // SAFETY: as in `deref`, and the borrow is unique.
        unsafe {
            std::slice::from_raw_parts_mut(self.lines.as_mut_ptr().cast::<Lanes<W>>(), self.len)
        }
    }
}
