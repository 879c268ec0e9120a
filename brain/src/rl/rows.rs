//! The one loop the Q-network's passes are made of: `out += Σ x·row` over a
//! list of `(row, x)`, each element of `out` summed in the list's order.
//!
//! Why a kernel of its own: written as one `axpy` per row, every row reads
//! and writes all of `out` in memory, so the passes were bound by loads and
//! stores rather than arithmetic. Here `out` is taken a block of up to 64
//! floats at a time (eight AVX2 registers) and the rows stream past it. The
//! arithmetic is the same — one multiply and one add per element and row,
//! in the same order, no fused multiply-add — so the bits are too (the
//! tests compare it with the `axpy` loop, and `dqn`'s tests a whole
//! training run with the bits it had before).

/// `out += Σ_k x_k · m[r_k·w .. r_k·w + w]` over `terms = (r_k, x_k)` in
/// order, where `w = out.len()` is `m`'s row width.
#[inline(always)]
pub fn add_rows<I>(out: &mut [f32], m: &[f32], terms: I)
where
    I: Iterator<Item = (usize, f32)> + Clone,
{
    let w = out.len();
    let mut at = 0;
    while w - at >= 64 {
        block::<64, I>(&mut out[at..at + 64], m, w, at, terms.clone());
        at += 64;
    }
    if w - at >= 32 {
        block::<32, I>(&mut out[at..at + 32], m, w, at, terms.clone());
        at += 32;
    }
    if w - at >= 16 {
        block::<16, I>(&mut out[at..at + 16], m, w, at, terms.clone());
        at += 16;
    }
    if w - at >= 8 {
        block::<8, I>(&mut out[at..at + 8], m, w, at, terms.clone());
        at += 8;
    }
    if at < w {
        tail(&mut out[at..], m, w, at, terms);
    }
}

/// The last `t < 8` columns (the Q-values of a handful of actions), in
/// eight lanes: a row's `t` values are read with the next row's first
/// `8 − t`, whose lanes are computed and thrown away, except where that
/// would read past `m` (its last row).
#[inline(always)]
fn tail<I>(out: &mut [f32], m: &[f32], w: usize, at: usize, terms: I)
where
    I: Iterator<Item = (usize, f32)>,
{
    let t = out.len();
    let mut acc = [0.0f32; 8];
    acc[..t].copy_from_slice(out);
    for (r, x) in terms {
        let start = r * w + at;
        match m.get(start..start + 8) {
            Some(row) => {
                let row: &[f32; 8] = row.try_into().expect("eight");
                for k in 0..8 {
                    acc[k] += x * row[k];
                }
            }
            None => {
                for k in 0..t {
                    acc[k] += x * m[start + k];
                }
            }
        }
    }
    out.copy_from_slice(&acc[..t]);
}

/// Columns `at .. at + N` of [`add_rows`], held in a local array the
/// compiler keeps in registers.
#[inline(always)]
fn block<const N: usize, I>(out: &mut [f32], m: &[f32], w: usize, at: usize, terms: I)
where
    I: Iterator<Item = (usize, f32)>,
{
    let mut acc = [0.0f32; N];
    acc.copy_from_slice(out);
    for (r, x) in terms {
        let row: &[f32; N] = m[r * w + at..r * w + at + N].try_into().expect("a block of N");
        for k in 0..N {
            acc[k] += x * row[k];
        }
    }
    out.copy_from_slice(&acc);
}

/// `m` (`rows × cols`, row-major) transposed into `t` (`cols × rows`).
pub fn transpose_into(m: &[f32], rows: usize, cols: usize, t: &mut Vec<f32>) {
    t.resize(rows * cols, 0.0);
    for r in 0..rows {
        for c in 0..cols {
            t[c * rows + r] = m[r * cols + c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference: one `axpy` per term, in memory.
    fn axpys(out: &mut [f32], m: &[f32], terms: &[(usize, f32)]) {
        let w = out.len();
        for &(r, x) in terms {
            for (o, v) in out.iter_mut().zip(&m[r * w..(r + 1) * w]) {
                *o += x * v;
            }
        }
    }

    #[test]
    fn every_width_sums_the_same_bits_as_one_axpy_per_row() {
        // Values of every magnitude and sign, zeros of both signs, so that
        // any reordering or fusing of the arithmetic would show.
        let value = |k: usize| {
            let v = ((k * 2_654_435_761) % 1_000_003) as f32 / 7919.0 - 60.0;
            match k % 11 {
                0 => 0.0,
                1 => -0.0,
                2 => v * 1e-20,
                _ => v,
            }
        };
        for w in [1, 5, 8, 13, 16, 31, 32, 47, 64, 75, 100, 128, 133] {
            let rows = 9;
            let m: Vec<f32> = (0..rows * w).map(value).collect();
            let terms: Vec<(usize, f32)> = [3, 0, 8, 3, 5, 1, 7].iter().map(|&r| (r, value(r * 31 + 4))).collect();
            let start: Vec<f32> = (0..w).map(|k| value(k + 500)).collect();
            let (mut fast, mut slow) = (start.clone(), start);
            add_rows(&mut fast, &m, terms.iter().copied());
            axpys(&mut slow, &m, &terms);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fast), bits(&slow), "width {w}");
        }
    }

    #[test]
    fn a_transpose_swaps_rows_and_columns() {
        let m = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let mut t = Vec::new();
        transpose_into(&m, 2, 3, &mut t);
        assert_eq!(t, [1.0, 4.0, 2.0, 5.0, 3.0, 6.0]);
    }
}
