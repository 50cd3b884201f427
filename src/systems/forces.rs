//! Bond force accumulation (PMB, Silling 2000). Runs in
//! [`StepSystems::Forces`](crate::sim::StepSystems::Forces); it is the first writer of the step's
//! forces, so it overwrites them.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::{Bonds, Nodes, Precision, StencilBonds};
use crate::math::{Real, Vector};

/// Grid rows per rayon task: the sweep runs in blocks of this many rows (at least the stencil's
/// reach, so blocks two apart never write the same cell). Fixed, never derived from the thread
/// count: the order of every cell's additions, hence the bits, depends on it alone.
const BLOCK_ROWS: usize = 8;

/// Columns per segment of a row: the per-bond forces of one slot over a segment are held in
/// row-local buffers (`SEGMENT` values each, L1-resident) between computing and scattering them.
const SEGMENT: usize = 256;

/// Guards the division by a bond's length for ghost bonds (stiffness 0), whose two cells could
/// in principle coincide; real bonds are never that short.
const TINY_LENGTH: Real = 1e-300;
const TINY_LENGTH32: f32 = 1e-30;

/// Sets `force[i] = Σ_j k_ij · s_ij · (x_j − x_i)/|x_j − x_i|` over the intact bonds of `i`, with
/// `s_ij = |x_j − x_i| · (1/|ξ_ij|) − 1`, and `max_stretch[i]` to the largest `s_ij` (−∞ without
/// intact bonds). The stiffness is read as `f32` (relative error 6e-8, far below every tolerance).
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
/// Returns the largest of `max_stretch` (a maximum: the same whatever the thread count).
pub fn bond_forces(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    match grid.precision {
        Precision::F64 => bond_forces_f64(pos, grid, force, max_stretch),
        Precision::F32 => bond_forces_f32(pos, grid, force, max_stretch),
    }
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

/// Subtracts a segment's bond forces from the neighbours' sums, and raises their max stretches:
/// one contiguous loop each, apart from the loop that computed them, so that the compiler sees no
/// loop-carried dependence (a slot's neighbour may lie in the same row).
#[inline(always)]
fn sub_from<T: Copy + std::ops::SubAssign>(dst: &mut [T], src: &[T]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d -= s;
    }
}
#[inline(always)]
fn max_into<T: Copy + PartialOrd>(dst: &mut [T], src: &[T]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = if s > *d { s } else { *d };
    }
}

fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`bond_forces`] in `f64`.
pub fn bond_forces_f64(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    let n = pos.len();
    assert_eq!(force.len(), n);
    assert_eq!(max_stretch.len(), n);
    assert_eq!(grid.cell_of_node.len(), n);
    let StencilBonds {
        width,
        rows,
        pad,
        slot_offset,
        slot_inv_len,
        k,
        cell_of_node,
        row_span,
        row_nodes,
        x,
        y,
        fx,
        fy,
        smax,
        ..
    } = grid;
    let (w, rows, pad) = (*width, *rows, *pad);
    // Positions in, and the sums of the cells that hold nodes cleared, in one pass by rows. The
    // other cells' sums are never read (their bonds have k = 0 and add only zeros to them).
    x.par_chunks_mut(w)
        .zip(y.par_chunks_mut(w))
        .zip(fx.par_chunks_mut(w))
        .zip(fy.par_chunks_mut(w).zip(smax.par_chunks_mut(w)))
        .enumerate()
        .for_each(|(r, (((xr, yr), fxr), (fyr, smr)))| {
            for n in row_nodes[r] as usize..row_nodes[r + 1] as usize {
                let q = cell_of_node[n] as usize - r * w;
                xr[q] = pos[n].x;
                yr[q] = pos[n].y;
            }
            let (a, b) = (row_span[r].0 as usize, row_span[r].1 as usize);
            fxr[a..b].fill(0.0);
            fyr[a..b].fill(0.0);
            smr[a..b].fill(Real::NEG_INFINITY);
        });
    let grid = Grid64 {
        width: w,
        rows,
        pad,
        block: BLOCK_ROWS.max(pad),
        cells: w * rows,
        row_span,
        x,
        y,
        k,
        slot_offset,
        slot_inv_len,
    };
    let wide = simd_available();
    two_phase(w, grid.block, [fx, fy, smax], |r0, base, acc| {
        block_forces(&grid, r0, base, acc, wide);
    });
    gather(cell_of_node, [fx, fy, smax], force, max_stretch)
}

/// Copies each node's cell sums back (`force`, `max_stretch`) and returns the largest stretch.
fn gather<T: Copy + Sync + Into<Real>>(
    cell_of_node: &[u32],
    [fx, fy, smax]: [&[T]; 3],
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    force
        .par_iter_mut()
        .zip(max_stretch.par_iter_mut())
        .zip(cell_of_node.par_iter())
        .with_min_len(MIN_NODES_PER_TASK)
        .fold(
            || Real::NEG_INFINITY,
            |top, ((f, s), &c)| {
                let c = c as usize;
                *f = Vector::new(fx[c].into(), fy[c].into());
                *s = smax[c].into();
                top.max(*s)
            },
        )
        .reduce(|| Real::NEG_INFINITY, Real::max)
}

/// The grid's inputs to the `f64` loop.
struct Grid64<'a> {
    width: usize,
    rows: usize,
    pad: usize,
    block: usize,
    cells: usize,
    row_span: &'a [(u32, u32)],
    x: &'a [Real],
    y: &'a [Real],
    k: &'a [f32],
    slot_offset: &'a [isize],
    slot_inv_len: &'a [Real],
}

fn block_forces(g: &Grid64, r0: usize, base: usize, acc: [&mut [Real]; 3], wide: bool) {
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: `wide` is true only when the CPU reports AVX2 (`simd_available`), the one
        // precondition of calling a function compiled for it.
        unsafe { block_forces_avx2(g, r0, base, acc) };
        return;
    }
    let _ = wide;
    block_forces_body(g, r0, base, acc);
}

/// The same loop compiled for AVX2 (4 lanes of f64). Without fused multiply-add, which Rust never
/// introduces on its own, every operation rounds as in the baseline build: the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn block_forces_avx2(g: &Grid64, r0: usize, base: usize, acc: [&mut [Real]; 3]) {
    block_forces_body(g, r0, base, acc);
}

#[inline(always)]
fn block_forces_body(g: &Grid64, r0: usize, base: usize, acc: [&mut [Real]; 3]) {
    let [fx, fy, sm] = acc;
    let mut tx = [0.0; SEGMENT];
    let mut ty = [0.0; SEGMENT];
    let mut ts = [0.0; SEGMENT];
    for r in block_rows(r0, g.block, g.rows, g.pad) {
        let (a, b) = (g.row_span[r].0 as usize, g.row_span[r].1 as usize);
        let mut lo = r * g.width + a;
        let end = r * g.width + b;
        while lo < end {
            let m = (end - lo).min(SEGMENT);
            let (tx, ty, ts) = (&mut tx[..m], &mut ty[..m], &mut ts[..m]);
            let xc = &g.x[lo..lo + m];
            let yc = &g.y[lo..lo + m];
            let own = lo - base;
            for (s, (&o, &il)) in g.slot_offset.iter().zip(g.slot_inv_len).enumerate() {
                let j0 = (lo as isize + o) as usize;
                let xn = &g.x[j0..j0 + m];
                let yn = &g.y[j0..j0 + m];
                let ks = &g.k[s * g.cells + lo..s * g.cells + lo + m];
                let (fxo, fyo, smo) = (
                    &mut fx[own..own + m],
                    &mut fy[own..own + m],
                    &mut sm[own..own + m],
                );
                for q in 0..m {
                    let dx = xn[q] - xc[q];
                    let dy = yn[q] - yc[q];
                    let len = (dx * dx + dy * dy).sqrt();
                    let st = len * il - 1.0;
                    let kk = Real::from(ks[q]);
                    let f = kk * st / if len > TINY_LENGTH { len } else { TINY_LENGTH };
                    tx[q] = dx * f;
                    ty[q] = dy * f;
                    // Broken and ghost bonds (k = 0) have no say in the max stretch.
                    ts[q] = if kk > 0.0 { st } else { Real::NEG_INFINITY };
                    fxo[q] += tx[q];
                    fyo[q] += ty[q];
                    smo[q] = if ts[q] > smo[q] { ts[q] } else { smo[q] };
                }
                let nb = j0 - base;
                sub_from(&mut fx[nb..nb + m], tx);
                sub_from(&mut fy[nb..nb + m], ty);
                max_into(&mut sm[nb..nb + m], ts);
            }
            lo += m;
        }
    }
}

/// [`bond_forces`] in `f32`: displacements relative to the reference grid, the stretch from the
/// displacement difference (`|η|² − |ξ|² = 2ξ·Δu + Δu²` has no cancellation), one division per
/// bond, `f32` sums, 8 lanes with AVX2. Deterministic like the `f64` loop; within `f32` rounding
/// of it (the tests bound the difference).
pub fn bond_forces_f32(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) -> Real {
    let n = pos.len();
    assert_eq!(force.len(), n);
    assert_eq!(max_stretch.len(), n);
    assert_eq!(grid.cell_of_node.len(), n);
    let StencilBonds {
        width,
        rows,
        pad,
        slot_offset,
        slot_xi,
        slot_len,
        k,
        cell_of_node,
        row_span,
        row_nodes,
        x0,
        y0,
        scratch32,
        ..
    } = grid;
    let (w, rows, pad) = (*width, *rows, *pad);
    let [ux, uy, fx, fy, smax] = scratch32;
    // As in the f64 loop: displacements in and node cells' sums cleared, in one pass by rows.
    ux.par_chunks_mut(w)
        .zip(uy.par_chunks_mut(w))
        .zip(fx.par_chunks_mut(w))
        .zip(fy.par_chunks_mut(w).zip(smax.par_chunks_mut(w)))
        .enumerate()
        .for_each(|(r, (((uxr, uyr), fxr), (fyr, smr)))| {
            for n in row_nodes[r] as usize..row_nodes[r + 1] as usize {
                let c = cell_of_node[n] as usize;
                let q = c - r * w;
                uxr[q] = (pos[n].x - x0[c]) as f32;
                uyr[q] = (pos[n].y - y0[c]) as f32;
            }
            let (a, b) = (row_span[r].0 as usize, row_span[r].1 as usize);
            fxr[a..b].fill(0.0);
            fyr[a..b].fill(0.0);
            smr[a..b].fill(f32::NEG_INFINITY);
        });
    let grid = Grid32 {
        width: w,
        rows,
        pad,
        block: BLOCK_ROWS.max(pad),
        cells: w * rows,
        row_span,
        ux,
        uy,
        k,
        slot_offset,
        slot_xi,
        slot_len,
    };
    let wide = simd_available();
    two_phase(w, grid.block, [fx, fy, smax], |r0, base, acc| {
        block_forces32(&grid, r0, base, acc, wide);
    });
    gather(cell_of_node, [fx, fy, smax], force, max_stretch)
}

/// The grid's inputs to the `f32` loop.
struct Grid32<'a> {
    width: usize,
    rows: usize,
    pad: usize,
    block: usize,
    cells: usize,
    row_span: &'a [(u32, u32)],
    ux: &'a [f32],
    uy: &'a [f32],
    k: &'a [f32],
    slot_offset: &'a [isize],
    slot_xi: &'a [[f32; 2]],
    slot_len: &'a [f32],
}

fn block_forces32(g: &Grid32, r0: usize, base: usize, acc: [&mut [f32]; 3], wide: bool) {
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: `wide` is true only when the CPU reports AVX2 (`simd_available`), the one
        // precondition of calling a function compiled for it.
        unsafe { block_forces32_avx2(g, r0, base, acc) };
        return;
    }
    let _ = wide;
    block_forces32_body(g, r0, base, acc);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn block_forces32_avx2(g: &Grid32, r0: usize, base: usize, acc: [&mut [f32]; 3]) {
    block_forces32_body(g, r0, base, acc);
}

#[inline(always)]
fn block_forces32_body(g: &Grid32, r0: usize, base: usize, acc: [&mut [f32]; 3]) {
    let [fx, fy, sm] = acc;
    let mut tx = [0.0f32; SEGMENT];
    let mut ty = [0.0f32; SEGMENT];
    let mut ts = [0.0f32; SEGMENT];
    for r in block_rows(r0, g.block, g.rows, g.pad) {
        let (a, b) = (g.row_span[r].0 as usize, g.row_span[r].1 as usize);
        let mut lo = r * g.width + a;
        let end = r * g.width + b;
        while lo < end {
            let m = (end - lo).min(SEGMENT);
            let (tx, ty, ts) = (&mut tx[..m], &mut ty[..m], &mut ts[..m]);
            let uxc = &g.ux[lo..lo + m];
            let uyc = &g.uy[lo..lo + m];
            let own = lo - base;
            for (s, ((&o, &[xx, xy]), &l)) in g
                .slot_offset
                .iter()
                .zip(g.slot_xi)
                .zip(g.slot_len)
                .enumerate()
            {
                let j0 = (lo as isize + o) as usize;
                let uxn = &g.ux[j0..j0 + m];
                let uyn = &g.uy[j0..j0 + m];
                let ks = &g.k[s * g.cells + lo..s * g.cells + lo + m];
                let (fxo, fyo, smo) = (
                    &mut fx[own..own + m],
                    &mut fy[own..own + m],
                    &mut sm[own..own + m],
                );
                for q in 0..m {
                    let dux = uxn[q] - uxc[q];
                    let duy = uyn[q] - uyc[q];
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
                    let kk = ks[q];
                    let st = num * rcp * lg;
                    // Ghost and broken bonds (k = 0) carry no force (even where a ghost bond's
                    // `rcp` overflows) and have no say in the max stretch.
                    let f = if kk > 0.0 { kk * num * rcp } else { 0.0 };
                    tx[q] = dx * f;
                    ty[q] = dy * f;
                    ts[q] = if kk > 0.0 { st } else { f32::NEG_INFINITY };
                    fxo[q] += tx[q];
                    fyo[q] += ty[q];
                    smo[q] = if ts[q] > smo[q] { ts[q] } else { smo[q] };
                }
                let nb = j0 - base;
                sub_from(&mut fx[nb..nb + m], tx);
                sub_from(&mut fy[nb..nb + m], ty);
                max_into(&mut sm[nb..nb + m], ts);
            }
            lo += m;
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
                top = top.max(s);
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

    fn kernel_matches_csr(kind: LatticeKind) {
        let lattice = disk_lattice(kind, 24, 0.1);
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
