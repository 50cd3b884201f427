//! What this core's vector units do per second, for the force loop's roofline
//! (docs/PERFORMANCE.md § Roofline): the reciprocal throughput of the `f32` square root,
//! division, addition and multiplication on the widest vectors the CPU has (AVX-512: 16 lanes,
//! else AVX2: 8), and the latency of one addition (which gives the clock):
//!
//!     cargo run --release --example roofline_units -- --rounds R
//!
//! Twelve independent chains per loop, so that a unit's throughput, not an instruction's
//! latency, bounds it; every chain's result is used. Prints one line per unit with the medians
//! over the rounds, in nanoseconds per instruction and lanes per nanosecond:
//!
//!     roofline_units width=16 op=sqrt ns_per_instruction=... lanes_per_ns=...

use std::hint::black_box;
use std::time::Instant;

use anyhow::{Context, Result, bail};

const CHAINS: usize = 12;
const ITERATIONS: usize = 2_000_000;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The units measured: each step of a chain is one instruction of the named kind (the square
/// root's and the division's chains add a constant too, so that their values stay in range; the
/// addition costs a fraction of either).
#[derive(Clone, Copy)]
enum Op {
    Sqrt,
    Div,
    Add,
    Mul,
}

impl Op {
    const ALL: [Op; 4] = [Op::Sqrt, Op::Div, Op::Add, Op::Mul];
    fn name(self) -> &'static str {
        match self {
            Op::Sqrt => "sqrt",
            Op::Div => "div",
            Op::Add => "add",
            Op::Mul => "mul",
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    use super::{CHAINS, Op};

    macro_rules! chains {
        ($set:expr, $width:literal, $ty:ty, $load:ident, $store:ident, $step:expr) => {{
            let mut a: [$ty; CHAINS] = std::array::from_fn(|k| unsafe {
                $load(&[1.0 + 0.1 * k as f32; $width] as *const f32)
            });
            for _ in 0..$set {
                for x in &mut a {
                    *x = $step(*x);
                }
            }
            let mut sum = 0.0f32;
            for x in a {
                let mut out = [0.0f32; $width];
                unsafe { $store(out.as_mut_ptr(), x) };
                sum += out.iter().sum::<f32>();
            }
            sum
        }};
    }

    /// Runs `iterations` steps of every chain on 512-bit vectors; returns the chains' sum.
    #[target_feature(enable = "avx512f")]
    pub fn run512(op: Op, iterations: usize, c: f32) -> f32 {
        let c = _mm512_set1_ps(c);
        let two = _mm512_set1_ps(2.0 * 1.7);
        match op {
            Op::Sqrt => chains!(
                iterations,
                16,
                __m512,
                _mm512_loadu_ps,
                _mm512_storeu_ps,
                |x| { _mm512_add_ps(_mm512_sqrt_ps(x), c) }
            ),
            Op::Div => chains!(
                iterations,
                16,
                __m512,
                _mm512_loadu_ps,
                _mm512_storeu_ps,
                |x| { _mm512_add_ps(_mm512_div_ps(two, x), c) }
            ),
            Op::Add => chains!(
                iterations,
                16,
                __m512,
                _mm512_loadu_ps,
                _mm512_storeu_ps,
                |x| { _mm512_add_ps(x, c) }
            ),
            Op::Mul => chains!(
                iterations,
                16,
                __m512,
                _mm512_loadu_ps,
                _mm512_storeu_ps,
                |x| { _mm512_mul_ps(x, _mm512_set1_ps(0.999_999)) }
            ),
        }
    }

    /// [`run512`] on 256-bit vectors.
    #[target_feature(enable = "avx2")]
    pub fn run256(op: Op, iterations: usize, c: f32) -> f32 {
        let c = _mm256_set1_ps(c);
        let two = _mm256_set1_ps(2.0 * 1.7);
        match op {
            Op::Sqrt => chains!(
                iterations,
                8,
                __m256,
                _mm256_loadu_ps,
                _mm256_storeu_ps,
                |x| { _mm256_add_ps(_mm256_sqrt_ps(x), c) }
            ),
            Op::Div => chains!(
                iterations,
                8,
                __m256,
                _mm256_loadu_ps,
                _mm256_storeu_ps,
                |x| { _mm256_add_ps(_mm256_div_ps(two, x), c) }
            ),
            Op::Add => chains!(
                iterations,
                8,
                __m256,
                _mm256_loadu_ps,
                _mm256_storeu_ps,
                |x| { _mm256_add_ps(x, c) }
            ),
            Op::Mul => chains!(
                iterations,
                8,
                __m256,
                _mm256_loadu_ps,
                _mm256_storeu_ps,
                |x| { _mm256_mul_ps(x, _mm256_set1_ps(0.999_999)) }
            ),
        }
    }
}

/// One chain of dependent scalar additions: its time per step is the addition's latency.
fn add_latency_ns(iterations: usize) -> f64 {
    let c = black_box(1.7f32);
    let mut x = 1.0f32;
    let t = Instant::now();
    for _ in 0..iterations {
        x += c;
    }
    black_box(x);
    t.elapsed().as_secs_f64() * 1e9 / iterations as f64
}

fn main() -> Result<()> {
    let mut rounds = 5usize;
    let mut it = std::env::args().skip(1);
    while let Some(key) = it.next() {
        match key.as_str() {
            "--rounds" => {
                rounds = it
                    .next()
                    .context("--rounds needs a value")?
                    .parse()
                    .context("--rounds must be a positive integer")?;
            }
            other => bail!("unknown argument {other:?}; usage: roofline_units [--rounds R]"),
        }
    }
    if rounds == 0 {
        bail!("--rounds must be at least 1");
    }
    #[cfg(target_arch = "x86_64")]
    {
        let width = if std::arch::is_x86_feature_detected!("avx512f") {
            16
        } else if std::arch::is_x86_feature_detected!("avx2") {
            8
        } else {
            bail!("this CPU has neither AVX-512 nor AVX2");
        };
        for op in Op::ALL {
            let mut ns = Vec::new();
            for _ in 0..rounds {
                let c = black_box(1.7f32);
                let t = Instant::now();
                // SAFETY: the feature each function is compiled for was detected above.
                let sum = unsafe {
                    if width == 16 {
                        x86::run512(op, ITERATIONS, c)
                    } else {
                        x86::run256(op, ITERATIONS, c)
                    }
                };
                black_box(sum);
                ns.push(t.elapsed().as_secs_f64() * 1e9 / (ITERATIONS * CHAINS) as f64);
            }
            let ns = median(ns);
            println!(
                "roofline_units width={width} op={} ns_per_instruction={ns:.3} lanes_per_ns={:.2}",
                op.name(),
                width as f64 / ns
            );
        }
        let lat = median(
            (0..rounds)
                .map(|_| add_latency_ns(ITERATIONS * 4))
                .collect(),
        );
        println!("roofline_units op=scalar_add_latency ns={lat:.3}");
    }
    #[cfg(not(target_arch = "x86_64"))]
    bail!("the units are measured on x86-64 only");
    Ok(())
}
