//! Bond force accumulation (PMB, Silling 2000). Runs in
//! [`StepSystems::Forces`](crate::sim::StepSystems::Forces); it is the first writer of the step's
//! forces, so it overwrites them.

use std::ops::{AddAssign, SubAssign};
use std::sync::OnceLock;

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::stencil::SEGMENT;
use crate::components::{Bonds, Nodes, Precision, StencilBonds};
use crate::math::{Real, Vector};

/// Grid rows per rayon task: the sweep runs in blocks of this many rows (at least the stencil's
/// reach, so blocks two apart never write the same cell). Fixed, never derived from the thread
/// count: the order of every cell's additions, hence the bits, depends on it alone.
const BLOCK_ROWS: usize = 8;

/// Guards the division by a bond's length for ghost bonds (stiffness 0), whose two cells could
/// in principle coincide; real bonds are never that short.
const TINY_LENGTH: Real = 1e-300;
const TINY_LENGTH32: f32 = 1e-30;

/// The environment variable that picks the force loop's instruction set (see [`Simd::selected`]).
pub const SIMD_VAR: &str = "PERIGRAIN_SIMD";

/// The instruction set the force loop and the passes over the nodes (`multiversion!`) are
/// compiled for, chosen at run time. Every path gives the
/// same bits: each lane does the same IEEE operations in the same order as the scalar code (Rust
/// never fuses a multiply and an add, `sqrt` and division are correctly rounded, and the loop
/// has no reductions across lanes), so only the speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Simd {
    /// The target's baseline (SSE2 on x86-64: 4 lanes of `f32`, 2 of `f64`).
    Portable,
    /// AVX2: 8 lanes of `f32`, 4 of `f64`.
    Avx2,
    /// AVX-512 F, VL, BW and DQ (the x86-64-v4 set): 16 lanes of `f32`, 8 of `f64`.
    Avx512,
}

impl Simd {
    /// Every path, narrowest first.
    pub const ALL: [Simd; 3] = [Simd::Portable, Simd::Avx2, Simd::Avx512];

    /// The name [`SIMD_VAR`] takes for this path.
    pub fn name(self) -> &'static str {
        match self {
            Simd::Portable => "portable",
            Simd::Avx2 => "avx2",
            Simd::Avx512 => "avx512",
        }
    }

    /// The path of that name (ASCII case ignored).
    pub fn from_name(name: &str) -> Option<Simd> {
        Simd::ALL
            .into_iter()
            .find(|s| s.name().eq_ignore_ascii_case(name.trim()))
    }

    /// Whether this CPU runs the path.
    pub fn available(self) -> bool {
        match self {
            Simd::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("avx512dq")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest path this CPU runs (each path's CPUs run the narrower ones).
    pub fn widest() -> Simd {
        Simd::ALL
            .into_iter()
            .rev()
            .find(|s| s.available())
            .unwrap_or(Simd::Portable)
    }

    /// The path for a value of [`SIMD_VAR`] (`None` or empty: unset), and the warning to print
    /// when the value is not honoured: an unknown name, or a path this CPU lacks, gives the
    /// widest path it has.
    pub fn choose(request: Option<&str>) -> (Simd, Option<String>) {
        let widest = Simd::widest();
        let Some(name) = request.filter(|r| !r.trim().is_empty()) else {
            return (widest, None);
        };
        match Simd::from_name(name) {
            Some(s) if s.available() => (s, None),
            Some(s) => (
                widest,
                Some(format!(
                    "{SIMD_VAR}={name}: this CPU lacks {}, the force loop runs on {}",
                    s.name(),
                    widest.name()
                )),
            ),
            None => (
                widest,
                Some(format!(
                    "{SIMD_VAR}={name:?} is not one of portable, avx2, avx512; the force loop runs on {}",
                    widest.name()
                )),
            ),
        }
    }

    /// The path [`bond_forces`] takes: the one [`SIMD_VAR`] names (`portable`, `avx2` or
    /// `avx512`, for tests and benchmarks), else the widest this CPU runs. Read once per process;
    /// a value not honoured is said once on stderr (see [`Simd::choose`]).
    pub fn selected() -> Simd {
        static SELECTED: OnceLock<Simd> = OnceLock::new();
        *SELECTED.get_or_init(|| {
            let request = std::env::var_os(SIMD_VAR).map(|v| v.to_string_lossy().into_owned());
            let (simd, warning) = Simd::choose(request.as_deref());
            if let Some(w) = warning {
                eprintln!("warning: {w}");
            }
            simd
        })
    }
}

/// Sets `force[i] = Σ_j k_ij · s_ij · (x_j − x_i)/|x_j − x_i|` over the intact bonds of `i`, with
/// `s_ij = |x_j − x_i| · (1/|ξ_ij|) − 1`, and `max_stretch[i]` to the largest `s_ij` of its bonds
/// to later nodes, `j > i` (−∞ without any intact): every bond counts at its lower end, which is
/// all that failure's scan needs ([`break_bonds`](super::failure::break_bonds)). The stiffness
/// is read as `f32` (relative error 6e-8, far below every tolerance).
///
/// The loop runs on the padded grid of [`StencilBonds`], which holds each bond once, at its lower
/// cell: positions are copied into the grid; for each cell and each of the (positive) stencil
/// slots, the bond's force is computed once, added to the cell and subtracted from its neighbour
/// (a row's slot is a contiguous, vectorizable loop over the row's cells); the forces are copied
/// back. A bond reaches `pad` rows ahead, so the grid is swept in blocks of [`BLOCK_ROWS`] rows,
/// the even blocks in parallel, then the odd ones: no two tasks write the same cell, and the
/// order of each cell's additions is fixed by the grid and `BLOCK_ROWS`, whatever the thread
/// count. That order is not the CSR row order, so the sums agree with [`bond_forces_csr`] to
/// rounding, not bit for bit (each bond's force is the same bits as there).
///
/// In `f64` the loop works from the positions; in `f32` (the default) from the displacements
/// relative to the reference grid, with the stretch from the displacement difference
/// (`|η|² − |ξ|² = 2ξ·Δu + Δu²` has no cancellation), one division per bond and `f32` sums:
/// deterministic like the `f64` loop, and within `f32` rounding of it (the tests bound the
/// difference). Runs on [`Simd::selected`], the same bits on every path.
///
/// Returns the largest of `max_stretch` (a maximum: the same whatever the thread count).
pub fn bond_forces(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    bond_forces_on(Simd::selected(), pos, grid, force, max_stretch)
}

/// [`bond_forces`] with its sweep on the path `simd`, which this CPU must run
/// ([`Simd::available`]; panics otherwise); the copies into and out of the grid run on
/// [`Simd::selected`], as every pass over the nodes does (the bits are the same either way).
pub fn bond_forces_on(
    simd: Simd,
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    assert!(simd.available(), "this CPU lacks {}", simd.name());
    let n = pos.len();
    assert_eq!(force.len(), n);
    assert_eq!(max_stretch.len(), n);
    assert_eq!(grid.cell_of_node.len(), n);
    let StencilBonds {
        precision,
        width,
        rows,
        pad,
        slot_offset,
        slot_inv_len,
        k,
        row_k,
        cell_of_node,
        row_span,
        row_nodes,
        slot_xi,
        slot_len,
        x0,
        y0,
        scratch32,
        x,
        y,
        fx,
        fy,
        smax,
        ..
    } = grid;
    let shape = Shape {
        width: *width,
        rows: *rows,
        pad: *pad,
        block: BLOCK_ROWS.max(*pad),
        row_span,
        row_nodes,
        cell_of_node,
        k,
        row_k,
        slot_offset,
    };
    let out = (force, max_stretch);
    match precision {
        Precision::F64 => sweep(
            simd,
            &shape,
            [x, y, fx, fy, smax],
            Coords {
                one: |n: usize, _| (pos[n].x, pos[n].y),
                run: |n0, _, xs: &mut [Real], ys: &mut [Real]| {
                    positions_in(&pos[n0..n0 + xs.len()], xs, ys);
                },
            },
            |s| slot_inv_len[s],
            out,
        ),
        Precision::F32 => {
            let [ux, uy, fx, fy, smax] = scratch32;
            sweep(
                simd,
                &shape,
                [ux, uy, fx, fy, smax],
                Coords {
                    one: |n: usize, c: usize| {
                        ((pos[n].x - x0[c]) as f32, (pos[n].y - y0[c]) as f32)
                    },
                    // The same arithmetic over slices taken once, so that the loop has no
                    // bounds checks and vectorizes.
                    run: |n0, c0, xs: &mut [f32], ys: &mut [f32]| {
                        let m = xs.len();
                        displacements_in(
                            &pos[n0..n0 + m],
                            &x0[c0..c0 + m],
                            &y0[c0..c0 + m],
                            xs,
                            ys,
                        );
                    },
                },
                |s| (slot_xi[s], slot_len[s]),
                out,
            )
        }
    }
}

multiversion! {
    /// A row's positions into the grid (`f64` loop).
    fn positions_in(pos: &[Vector], xs: &mut [Real], ys: &mut [Real]) {
        for ((xq, yq), p) in xs.iter_mut().zip(ys.iter_mut()).zip(pos) {
            (*xq, *yq) = (p.x, p.y);
        }
    }
}

multiversion! {
    /// A row's displacements from the reference cells `(x0, y0)` into the grid (`f32` loop).
    fn displacements_in(pos: &[Vector], x0: &[Real], y0: &[Real], xs: &mut [f32], ys: &mut [f32]) {
        for (((xq, yq), p), (a, b)) in xs.iter_mut().zip(ys.iter_mut()).zip(pos).zip(x0.iter().zip(y0)) {
            (*xq, *yq) = ((p.x - a) as f32, (p.y - b) as f32);
        }
    }
}

/// One precision's arithmetic: the sweep over the grid is written once, over this.
trait Lane: Copy + Send + Sync + PartialOrd + AddAssign + SubAssign + Into<Real> {
    const ZERO: Self;
    const NEG_INFINITY: Self;
    /// What a bond needs of its stencil slot.
    type Slot: Copy;
    /// The force on the lower cell `c` and the stretch of the bond from `c` to its neighbour
    /// `n` in slot `slot`, from the cells' coordinates (what the precision copies into the grid)
    /// and the bond's stiffness `k`: `[fx, fy, s]`, `s = −∞` for a broken or ghost bond.
    fn bond(slot: Self::Slot, xc: Self, yc: Self, xn: Self, yn: Self, k: f32) -> [Self; 3];
    /// [`gather_nodes`] in this precision, on [`Simd::selected`].
    fn gather(
        shape: &Shape<'_>,
        first: usize,
        sums: [&[Self]; 3],
        force: &mut [Vector],
        max_stretch: &mut [Real],
    ) -> Real;
}

multiversion! {
    fn gather_f64(shape: &Shape<'_>, first: usize, sums: [&[Real]; 3], force: &mut [Vector], max_stretch: &mut [Real]) -> Real {
        gather_nodes(shape, first, sums, force, max_stretch)
    }
}

multiversion! {
    fn gather_f32(shape: &Shape<'_>, first: usize, sums: [&[f32]; 3], force: &mut [Vector], max_stretch: &mut [Real]) -> Real {
        gather_nodes(shape, first, sums, force, max_stretch)
    }
}

/// Coordinates are positions; the slot gives `1/|ξ|`.
impl Lane for Real {
    const ZERO: Self = 0.0;
    const NEG_INFINITY: Self = Real::NEG_INFINITY;
    type Slot = Real;

    fn gather(
        g: &Shape<'_>,
        n: usize,
        sums: [&[Real]; 3],
        f: &mut [Vector],
        s: &mut [Real],
    ) -> Real {
        gather_f64(g, n, sums, f, s)
    }

    #[inline(always)]
    fn bond(il: Real, xc: Real, yc: Real, xn: Real, yn: Real, k: f32) -> [Real; 3] {
        let dx = xn - xc;
        let dy = yn - yc;
        let len = (dx * dx + dy * dy).sqrt();
        let st = len * il - 1.0;
        let kk = Real::from(k);
        let f = kk * st / if len > TINY_LENGTH { len } else { TINY_LENGTH };
        // Broken and ghost bonds (k = 0) have no say in the max stretch.
        let s = if kk > 0.0 { st } else { Real::NEG_INFINITY };
        [dx * f, dy * f, s]
    }
}

/// Coordinates are displacements from the reference grid; the slot gives `ξ` and `|ξ|`.
impl Lane for f32 {
    const ZERO: Self = 0.0;
    const NEG_INFINITY: Self = f32::NEG_INFINITY;
    type Slot = ([f32; 2], f32);

    fn gather(
        g: &Shape<'_>,
        n: usize,
        sums: [&[f32]; 3],
        f: &mut [Vector],
        s: &mut [Real],
    ) -> Real {
        gather_f32(g, n, sums, f, s)
    }

    #[inline(always)]
    fn bond(
        ([xx, xy], l): Self::Slot,
        uxc: f32,
        uyc: f32,
        uxn: f32,
        uyn: f32,
        kk: f32,
    ) -> [f32; 3] {
        let dux = uxn - uxc;
        let duy = uyn - uyc;
        let dx = xx + dux;
        let dy = xy + duy;
        let len = (dx * dx + dy * dy).sqrt();
        // |η|² − |ξ|², without cancellation.
        let num = 2.0 * (xx * dux + xy * duy) + (dux * dux + duy * duy);
        let lg = if len > TINY_LENGTH32 {
            len
        } else {
            TINY_LENGTH32
        };
        // The one division: s = num/(|ξ|(|η| + |ξ|)), f = k·s/|η| = k·num·r.
        let rcp = 1.0 / (l * (len + l) * lg);
        let st = num * rcp * lg;
        // Ghost and broken bonds (k = 0) carry no force (even where a ghost bond's `rcp`
        // overflows) and have no say in the max stretch.
        let f = if kk > 0.0 { kk * num * rcp } else { 0.0 };
        let s = if kk > 0.0 { st } else { f32::NEG_INFINITY };
        [dx * f, dy * f, s]
    }
}

/// The grid's layout, as both precisions read it.
struct Shape<'a> {
    width: usize,
    rows: usize,
    pad: usize,
    block: usize,
    row_span: &'a [(u32, u32)],
    row_nodes: &'a [u32],
    cell_of_node: &'a [u32],
    k: &'a [f32],
    row_k: &'a [usize],
    slot_offset: &'a [isize],
}

/// The loop's inputs: the layout, the cells' coordinates and each slot's constants.
struct Grid<'a, T, S> {
    shape: &'a Shape<'a>,
    x: &'a [T],
    y: &'a [T],
    slot: S,
}

/// What the grid holds of the nodes: `one(node, cell)` for one node, `run(n0, c0, xs, ys)` for
/// the nodes `n0..` in the cells `c0..` (as many as `xs` holds), the same values.
struct Coords<One, Run> {
    one: One,
    run: Run,
}

/// [`bond_forces_on`] in precision `T`: `coord` is what the grid holds of the nodes, `slot(s)`
/// what a bond needs of slot `s`; `scratch` is `[x, y, fx, fy, smax]` over the cells.
fn sweep<T: Lane, S: Fn(usize) -> T::Slot + Sync>(
    simd: Simd,
    shape: &Shape,
    scratch: [&mut Vec<T>; 5],
    coord: Coords<
        impl Fn(usize, usize) -> (T, T) + Sync,
        impl Fn(usize, usize, &mut [T], &mut [T]) + Sync,
    >,
    slot: S,
    (force, max_stretch): (&mut [Vector], &mut [Real]),
) -> Real {
    let [x, y, fx, fy, sm] = scratch;
    let w = shape.width;
    // Coordinates in, and the sums of the cells that hold nodes cleared, in one pass by rows.
    // The other cells' sums are never read (their bonds have k = 0 and add only zeros to them).
    x.par_chunks_mut(w)
        .zip(y.par_chunks_mut(w))
        .zip(fx.par_chunks_mut(w))
        .zip(fy.par_chunks_mut(w).zip(sm.par_chunks_mut(w)))
        .enumerate()
        .for_each(|(r, (((xr, yr), fxr), (fyr, smr)))| {
            let (a, b) = (shape.row_span[r].0 as usize, shape.row_span[r].1 as usize);
            let (n0, n1) = (shape.row_nodes[r] as usize, shape.row_nodes[r + 1] as usize);
            if n1 - n0 == b - a {
                // The row's nodes fill its span (a convex body's rows do): node `n0 + k` is in
                // cell `a + k`, a contiguous copy the compiler vectorizes.
                (coord.run)(n0, r * w + a, &mut xr[a..b], &mut yr[a..b]);
            } else {
                for n in n0..n1 {
                    let c = shape.cell_of_node[n] as usize;
                    let q = c - r * w;
                    (xr[q], yr[q]) = (coord.one)(n, c);
                }
            }
            fxr[a..b].fill(T::ZERO);
            fyr[a..b].fill(T::ZERO);
            smr[a..b].fill(T::NEG_INFINITY);
        });
    let grid = Grid { shape, x, y, slot };
    two_phase(w, shape.block, [fx, fy, sm], |r0, base, acc| {
        block_forces(simd, &grid, r0, base, acc);
    });
    gather(shape, [fx, fy, sm], force, max_stretch)
}

/// Runs `block(first_row, cell_offset, [fx, fy, smax])` on every block of `block_rows` grid rows,
/// where the three slices start at the block's first cell (`cell_offset`) and span up to two
/// blocks: the even blocks in parallel, then the odd ones. A block may write its own rows and
/// up to `block_rows` rows past them.
fn two_phase<T: Send>(
    width: usize,
    block_rows: usize,
    acc: [&mut [T]; 3],
    block: impl Fn(usize, usize, [&mut [T]; 3]) + Sync,
) {
    let [fx, fy, sm] = acc;
    let chunk = 2 * block_rows * width;
    for phase in 0..2 {
        let skip = (phase * block_rows * width).min(fx.len());
        fx[skip..]
            .par_chunks_mut(chunk)
            .zip(fy[skip..].par_chunks_mut(chunk))
            .zip(sm[skip..].par_chunks_mut(chunk))
            .enumerate()
            .for_each(|(i, ((a, b), c))| {
                let r0 = phase * block_rows + 2 * i * block_rows;
                block(r0, r0 * width, [a, b, c]);
            });
    }
}

/// Grid rows `[first, last)` of the block starting at row `r0` that hold cells of the body.
fn block_rows(r0: usize, block: usize, rows: usize, pad: usize) -> std::ops::Range<usize> {
    r0.max(pad)..(r0 + block).min(rows.saturating_sub(pad))
}

/// Subtracts a segment's bond forces from the neighbours' sums: one contiguous loop each, apart
/// from the loop that computed them, so that the compiler sees no loop-carried dependence (a
/// slot's neighbour may lie in the same row).
#[inline(always)]
fn sub_from<T: Copy + SubAssign>(dst: &mut [T], src: &[T]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d -= s;
    }
}

/// Copies each node's cell sums back (`force`, `max_stretch`) and returns the largest stretch
/// (`f64::max` over the nodes: NaN stretches are passed over).
fn gather<T: Lane>(
    shape: &Shape,
    [fx, fy, smax]: [&[T]; 3],
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    force
        .par_chunks_mut(MIN_NODES_PER_TASK)
        .zip(max_stretch.par_chunks_mut(MIN_NODES_PER_TASK))
        .enumerate()
        .map(|(i, (f, s))| T::gather(shape, i * MIN_NODES_PER_TASK, [fx, fy, smax], f, s))
        .reduce(|| Real::NEG_INFINITY, Real::max)
}

/// [`gather`] on the nodes from `first` on (as many as `force` holds).
#[inline(always)]
fn gather_nodes<T: Copy + Into<Real>>(
    shape: &Shape,
    first: usize,
    [fx, fy, smax]: [&[T]; 3],
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    /// Running maxima: independent chains, so the loop is not one long dependence.
    const LANES: usize = 8;
    let (w, end) = (shape.width, first + force.len());
    let mut n = first;
    // Row by row: where a row's nodes fill its span (every row of a convex body), its nodes'
    // cells are consecutive and the copy is a contiguous loop.
    while n < end {
        let r = shape.cell_of_node[n] as usize / w;
        let (n0, n1) = (shape.row_nodes[r] as usize, shape.row_nodes[r + 1] as usize);
        let (a, b) = (shape.row_span[r].0 as usize, shape.row_span[r].1 as usize);
        let stop = n1.min(end);
        let (f, s) = (
            &mut force[n - first..stop - first],
            &mut max_stretch[n - first..stop - first],
        );
        if n1 - n0 == b - a {
            let c = r * w + a + (n - n0);
            let m = stop - n;
            let (x, y, z) = (&fx[c..c + m], &fy[c..c + m], &smax[c..c + m]);
            for ((f, s), ((&x, &y), &z)) in
                f.iter_mut().zip(s.iter_mut()).zip(x.iter().zip(y).zip(z))
            {
                *f = Vector::new(x.into(), y.into());
                *s = z.into();
            }
        } else {
            for ((f, s), &c) in f
                .iter_mut()
                .zip(s.iter_mut())
                .zip(&shape.cell_of_node[n..stop])
            {
                let c = c as usize;
                *f = Vector::new(fx[c].into(), fy[c].into());
                *s = smax[c].into();
            }
        }
        n = stop;
    }
    // A maximum does not depend on the order it is taken in, but for which of two equal zeros
    // it keeps; failure compares it with a positive threshold only.
    let mut top = [Real::NEG_INFINITY; LANES];
    let blocks = max_stretch.chunks_exact(LANES);
    let tail = blocks.remainder();
    for b in blocks {
        for (t, &v) in top.iter_mut().zip(b) {
            *t = t.max(v);
        }
    }
    tail.iter()
        .chain(&top)
        .fold(Real::NEG_INFINITY, |a, &v| a.max(v))
}

/// Runs the block's sweep compiled for `simd`, which the caller has checked this CPU runs.
fn block_forces<T: Lane, S: Fn(usize) -> T::Slot>(
    simd: Simd,
    g: &Grid<T, S>,
    r0: usize,
    base: usize,
    acc: [&mut [T]; 3],
) {
    match simd {
        // SAFETY: `bond_forces_on` asserts `simd.available()`, i.e. the CPU reports every
        // feature the function is compiled for, the one precondition of calling it.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { block_forces_avx512(g, r0, base, acc) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { block_forces_avx2(g, r0, base, acc) },
        _ => block_forces_body(g, r0, base, acc),
    }
}

/// The sweep compiled for AVX2: the compiler vectorizes it 8 lanes of `f32` (4 of `f64`) wide.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn block_forces_avx2<T: Lane, S: Fn(usize) -> T::Slot>(
    g: &Grid<T, S>,
    r0: usize,
    base: usize,
    acc: [&mut [T]; 3],
) {
    block_forces_body(g, r0, base, acc);
}

/// The sweep compiled for AVX-512: 16 lanes of `f32` (8 of `f64`) in `zmm` registers, since the
/// generic x86-64 tuning does not hold LLVM to 256-bit vectors. The feature set also enables FMA,
/// which changes no bits: Rust never contracts a multiply and an add.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
fn block_forces_avx512<T: Lane, S: Fn(usize) -> T::Slot>(
    g: &Grid<T, S>,
    r0: usize,
    base: usize,
    acc: [&mut [T]; 3],
) {
    block_forces_body(g, r0, base, acc);
}

#[inline(always)]
fn block_forces_body<T: Lane, S: Fn(usize) -> T::Slot>(
    g: &Grid<T, S>,
    r0: usize,
    base: usize,
    acc: [&mut [T]; 3],
) {
    let [fx, fy, sm] = acc;
    let sh = g.shape;
    let mut tx = [[T::ZERO; SEGMENT]; 2];
    let mut ty = [[T::ZERO; SEGMENT]; 2];
    let slots = sh.slot_offset.len();
    for r in block_rows(r0, sh.block, sh.rows, sh.pad) {
        let (a, b) = (sh.row_span[r].0 as usize, sh.row_span[r].1 as usize);
        let mut lo = r * sh.width + a;
        let end = r * sh.width + b;
        // The segment's stiffnesses, slot after slot (`StencilBonds::k_at`).
        let mut kp = sh.row_k[r];
        while lo < end {
            let m = (end - lo).min(SEGMENT);
            let [tx0, tx1] = &mut tx;
            let [ty0, ty1] = &mut ty;
            let (tx0, tx1, ty0, ty1) = (&mut tx0[..m], &mut tx1[..m], &mut ty0[..m], &mut ty1[..m]);
            let xc = &g.x[lo..lo + m];
            let yc = &g.y[lo..lo + m];
            let own = lo - base;
            let mut s = 0;
            while s < slots {
                let o = sh.slot_offset[s];
                let j0 = (lo as isize + o) as usize;
                let xn = &g.x[j0..j0 + m];
                let yn = &g.y[j0..j0 + m];
                let ks = &sh.k[kp + s * m..kp + (s + 1) * m];
                let slot = (g.slot)(s);
                let (fxo, fyo, smo) = (
                    &mut fx[own..own + m],
                    &mut fy[own..own + m],
                    &mut sm[own..own + m],
                );
                // A slot into a later row (offset past the row's own reach) scatters nothing
                // into this row, so the next slot's additions to this row's cells may come before
                // its scatter: the two slots share one pass over the row's sums, and every cell
                // still takes its additions in the same order (own slot s, own slot s + 1, then
                // the scatters in slot order), the same bits as one slot at a time.
                if o as usize > sh.pad && s + 1 < slots {
                    let o1 = sh.slot_offset[s + 1];
                    let j1 = (lo as isize + o1) as usize;
                    let xn1 = &g.x[j1..j1 + m];
                    let yn1 = &g.y[j1..j1 + m];
                    let ks1 = &sh.k[kp + (s + 1) * m..kp + (s + 2) * m];
                    let slot1 = (g.slot)(s + 1);
                    for q in 0..m {
                        let [bx, by, bs] = T::bond(slot, xc[q], yc[q], xn[q], yn[q], ks[q]);
                        let [cx, cy, cs] = T::bond(slot1, xc[q], yc[q], xn1[q], yn1[q], ks1[q]);
                        tx0[q] = bx;
                        ty0[q] = by;
                        tx1[q] = cx;
                        ty1[q] = cy;
                        let (mut ax, mut ay, mut am) = (fxo[q], fyo[q], smo[q]);
                        ax += bx;
                        ay += by;
                        am = if bs > am { bs } else { am };
                        ax += cx;
                        ay += cy;
                        am = if cs > am { cs } else { am };
                        (fxo[q], fyo[q], smo[q]) = (ax, ay, am);
                    }
                    let (nb, nb1) = (j0 - base, j1 - base);
                    sub_from(&mut fx[nb..nb + m], tx0);
                    sub_from(&mut fy[nb..nb + m], ty0);
                    sub_from(&mut fx[nb1..nb1 + m], tx1);
                    sub_from(&mut fy[nb1..nb1 + m], ty1);
                    s += 2;
                    continue;
                }
                for q in 0..m {
                    let [bx, by, bs] = T::bond(slot, xc[q], yc[q], xn[q], yn[q], ks[q]);
                    tx0[q] = bx;
                    ty0[q] = by;
                    fxo[q] += bx;
                    fyo[q] += by;
                    smo[q] = if bs > smo[q] { bs } else { smo[q] };
                }
                let nb = j0 - base;
                sub_from(&mut fx[nb..nb + m], tx0);
                sub_from(&mut fy[nb..nb + m], ty0);
                s += 1;
            }
            lo += m;
            kp += slots * m;
        }
    }
}

/// The reference kernel on the CSR bonds: the same sums, node by node. Used by the tests to
/// check [`bond_forces`], and by bodies that are not on a grid.
pub fn bond_forces_csr(
    pos: &[Vector],
    bonds: &Bonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) {
    force
        .par_iter_mut()
        .zip(max_stretch.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_NODES_PER_TASK)
        .for_each(|(i, (f, smax))| {
            let xi = pos[i];
            let mut acc = Vector::ZERO;
            let mut top = Real::NEG_INFINITY;
            for b in bonds.row(i) {
                if !bonds.intact[b] {
                    continue;
                }
                let d = pos[bonds.neighbor[b] as usize] - xi;
                let len = d.length();
                let s = len * bonds.class_inv_len[bonds.len_class[b] as usize] - 1.0;
                if bonds.neighbor[b] as usize > i {
                    top = top.max(s);
                }
                acc += d * (Real::from(bonds.stiffness[b] as f32) * s / len);
            }
            *f = acc;
            *smax = top;
        });
}

/// Overwrites every body's forces with its bond forces.
pub fn accumulate_bond_forces(mut bodies: Query<(&mut Nodes, &mut Bonds)>) {
    for (mut nodes, mut bonds) in &mut bodies {
        let Nodes { pos, force, .. } = &mut *nodes;
        let Bonds {
            grid,
            max_stretch,
            top_stretch,
            ..
        } = &mut *bonds;
        *top_stretch = bond_forces(pos, grid, force, max_stretch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::LatticeKind;
    use crate::discretize::{build_bonds, disk_lattice};
    use crate::scene::stencil;

    #[test]
    fn grid_kernel_gives_the_csr_sums() {
        kernel_matches_csr(LatticeKind::Square);
    }

    #[test]
    fn grid_kernel_gives_the_csr_sums_on_the_triangular_lattice() {
        kernel_matches_csr(LatticeKind::Triangular);
    }

    /// A disk of `across` nodes per diameter, distorted, with some bonds weakened and some
    /// broken.
    fn distorted(kind: LatticeKind, across: u32) -> (Vec<Vector>, Bonds) {
        let lattice = disk_lattice(kind, across, 0.1);
        let mut bonds = build_bonds(&lattice, &stencil(kind, 3.015), 1.5);
        // Distort the body and break and weaken some bonds.
        let pos: Vec<Vector> = lattice
            .cell
            .iter()
            .map(|&c| {
                let p = lattice.position(c);
                let (i, j) = (p.x / 0.1, p.y / 0.1);
                Vector::new(
                    0.1 * i * (1.0 + 1e-3 * (0.3 * j).sin()),
                    0.1 * j * (1.0 - 2e-3 * (0.2 * i).cos()),
                )
            })
            .collect();
        // Both halves of a bond alike, as defects, edge weights and failure treat them (the grid
        // holds one stiffness per bond).
        let twin = |bonds: &Bonds, i: usize, b: usize| {
            let j = bonds.neighbor[b] as usize;
            let c = bonds
                .row(j)
                .find(|&c| bonds.neighbor[c] as usize == i)
                .unwrap();
            (j, c)
        };
        for i in 0..bonds.node_count() {
            for b in bonds.row(i).step_by(7) {
                let (_, c) = twin(&bonds, i, b);
                bonds.set_stiffness(b, 0.3);
                bonds.set_stiffness(c, 0.3);
            }
        }
        for i in (0..bonds.node_count()).step_by(5) {
            let b = bonds.row(i).start;
            let (j, c) = twin(&bonds, i, b);
            bonds.break_half(i, b);
            bonds.break_half(j, c);
        }
        assert!(bonds.stiffness_is_symmetric());
        (pos, bonds)
    }

    fn kernel_matches_csr(kind: LatticeKind) {
        let (pos, mut bonds) = distorted(kind, 24);
        let n = pos.len();
        let (mut f1, mut s1) = (vec![Vector::ZERO; n], vec![0.0; n]);
        let (mut f2, mut s2) = (vec![Vector::ZERO; n], vec![0.0; n]);
        bond_forces_csr(&pos, &bonds, &mut f1, &mut s1);
        bond_forces(&pos, &mut bonds.grid, &mut f2, &mut s2);
        assert!(f1.iter().any(|f| f.length() > 0.0));
        bonds.grid.precision = Precision::F64;
        bond_forces(&pos, &mut bonds.grid, &mut f2, &mut s2);
        // The grid computes each bond once and adds it to both ends, in an order of its own, so
        // its f64 sums differ from the CSR row sums by summation rounding alone (each bond's
        // force and stretch are the same bits): force within 1e-12 of the largest bond force,
        // max stretch exactly.
        let fmax = 1.5
            * s1.iter()
                .copied()
                .filter(|s| s.is_finite())
                .fold(0.0, f64::max);
        for i in 0..n {
            assert!(
                (f1[i] - f2[i]).length() <= 1e-12 * fmax,
                "node {i}: {} vs {}",
                f1[i],
                f2[i]
            );
        }
        assert_eq!(s1, s2);

        // The f32 loop: within f32 rounding of the f64 sums. Scale: the largest single bond
        // force, k·|s|max; 28 terms of relative error ~1e-7 each.
        bonds.grid.precision = Precision::F32;
        let (mut f3, mut s3) = (vec![Vector::ZERO; n], vec![0.0; n]);
        bond_forces(&pos, &mut bonds.grid, &mut f3, &mut s3);
        let smax = s1
            .iter()
            .copied()
            .filter(|s| s.is_finite())
            .fold(0.0, f64::max);
        let scale = 1.5 * smax;
        for i in 0..n {
            assert!(
                (f1[i] - f3[i]).length() <= 1e-5 * scale,
                "node {i}: {} vs {}",
                f1[i],
                f3[i]
            );
            if s1[i].is_finite() {
                assert!(
                    (s1[i] - s3[i]).abs() <= 1e-6 * smax.max(s1[i].abs()),
                    "node {i}: {} vs {}",
                    s1[i],
                    s3[i]
                );
            } else {
                assert_eq!(s1[i], s3[i]);
            }
        }
    }

    #[test]
    fn every_simd_path_gives_the_same_bits() {
        let paths: Vec<Simd> = Simd::ALL.into_iter().filter(|s| s.available()).collect();
        // Rows longer than a segment and than the widest unrolled vector loop (64 lanes), and
        // rows shorter than both, so that every path runs its vector loop and its remainder.
        for (kind, across) in [
            (LatticeKind::Square, 24),
            (LatticeKind::Square, 300),
            (LatticeKind::Triangular, 300),
        ] {
            let (pos, mut bonds) = distorted(kind, across);
            let n = pos.len();
            for precision in [Precision::F32, Precision::F64] {
                bonds.grid.precision = precision;
                let run = |simd: Simd, grid: &mut StencilBonds| {
                    let (mut f, mut s) = (vec![Vector::ZERO; n], vec![0.0; n]);
                    let top = bond_forces_on(simd, &pos, grid, &mut f, &mut s);
                    let bits: Vec<[u64; 3]> = f
                        .iter()
                        .zip(&s)
                        .map(|(f, s)| [f.x.to_bits(), f.y.to_bits(), s.to_bits()])
                        .collect();
                    (bits, top.to_bits())
                };
                let portable = run(Simd::Portable, &mut bonds.grid);
                assert!(portable.0.iter().any(|b| f64::from_bits(b[0]) != 0.0));
                // The returned maximum is the largest of the nodes' stretches.
                let top = portable
                    .0
                    .iter()
                    .map(|b| f64::from_bits(b[2]))
                    .fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(f64::from_bits(portable.1), top);
                for &simd in &paths {
                    assert!(
                        run(simd, &mut bonds.grid) == portable,
                        "{kind:?} {across} {precision:?}: {} differs from portable",
                        simd.name()
                    );
                }
            }
        }
    }

    #[test]
    fn simd_requests_are_honoured_or_said_to_be_not() {
        let widest = Simd::widest();
        assert!(widest.available() && Simd::Portable.available());
        assert_eq!(Simd::choose(None), (widest, None));
        assert_eq!(Simd::choose(Some("")), (widest, None));
        assert_eq!(Simd::choose(Some("portable")), (Simd::Portable, None));
        assert_eq!(Simd::choose(Some(" AVX2 ")).0, Simd::Avx2.min(widest));
        for simd in Simd::ALL {
            let (chosen, warning) = Simd::choose(Some(simd.name()));
            assert_eq!(Simd::from_name(simd.name()), Some(simd));
            if simd.available() {
                assert_eq!((chosen, warning), (simd, None));
            } else {
                assert_eq!(chosen, widest);
                assert!(warning.unwrap().contains("lacks"));
            }
        }
        let (chosen, warning) = Simd::choose(Some("sse9"));
        assert_eq!(chosen, widest);
        assert!(
            warning
                .unwrap()
                .contains("\"sse9\" is not one of portable, avx2, avx512")
        );
    }

    #[test]
    fn defects_and_edge_weights_give_both_halves_of_a_bond_one_stiffness() {
        // The grid holds one stiffness per bond, written by both halves' `set_stiffness`.
        let mut scene = crate::scene::from_str(crate::cli::DEFAULT_SCENE).unwrap();
        if let crate::scene::Body::Disk {
            nodes_per_diameter, ..
        } = &mut scene.body
        {
            *nodes_per_diameter = 64;
        }
        scene.material.edge_weights = Some(crate::scene::EdgeWeights::Linear);
        let sim = crate::sim::Sim::from_scene(&scene).unwrap();
        let bonds = sim.body().1;
        assert!(bonds.stiffness.iter().any(|&k| k != bonds.stiffness[0]));
        assert!(bonds.stiffness_is_symmetric());
    }
}
