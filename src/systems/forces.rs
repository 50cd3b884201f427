//! Bond force accumulation (PMB, Silling 2000). Runs in
//! [`StepSystems::Forces`](crate::sim::StepSystems::Forces); it is the first writer of the step's
//! forces, so it overwrites them.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::MIN_NODES_PER_TASK;
use crate::components::{Bonds, Nodes, Precision, StencilBonds};
use crate::math::{Real, Vector};

/// Grid rows per rayon task (a row of the reference disk is about 7 000 half-bonds).
const MIN_ROWS_PER_TASK: usize = 2;

/// Guards the division by a bond's length for ghost bonds (stiffness 0), whose two cells could
/// in principle coincide; real bonds are never that short.
const TINY_LENGTH: Real = 1e-300;
const TINY_LENGTH32: f32 = 1e-30;

/// Sets `force[i] = Σ_j k_ij · s_ij · (x_j − x_i)/|x_j − x_i|` over the intact bonds of `i`, with
/// `s_ij = |x_j − x_i| · (1/|ξ_ij|) − 1`, and `max_stretch[i]` to the largest `s_ij` (−∞ without
/// intact bonds). The stiffness is read as `f32` (relative error 6e-8, far below every tolerance).
///
/// The loop runs on the padded grid of [`StencilBonds`]: positions are copied into it, each grid
/// row is one task that sums, slot after slot, the contributions of every cell of the row (a
/// contiguous, vectorizable loop), and the forces are copied back. Each node's terms are added in
/// slot order, the order of its CSR row, so the result is the one [`bond_forces_csr`] gives (up to
/// the sign of zero), whatever the thread count.
pub fn bond_forces(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) {
    match grid.precision {
        Precision::F64 => bond_forces_f64(pos, grid, force, max_stretch),
        Precision::F32 => bond_forces_f32(pos, grid, force, max_stretch),
    }
}

/// [`bond_forces`] in `f64`.
pub fn bond_forces_f64(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) {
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
    x.par_chunks_mut(w)
        .zip(y.par_chunks_mut(w))
        .enumerate()
        .with_min_len(MIN_ROWS_PER_TASK)
        .for_each(|(r, (xr, yr))| {
            for n in row_nodes[r] as usize..row_nodes[r + 1] as usize {
                let q = cell_of_node[n] as usize - r * w;
                xr[q] = pos[n].x;
                yr[q] = pos[n].y;
            }
        });
    let cells = w * rows;
    let (x, y, k): (&[Real], &[Real], &[f32]) = (x, y, k);
    let wide = simd_available();
    fx.par_chunks_mut(w)
        .zip(fy.par_chunks_mut(w))
        .zip(smax.par_chunks_mut(w))
        .enumerate()
        .skip(pad)
        .take(rows.saturating_sub(2 * pad))
        .with_min_len(MIN_ROWS_PER_TASK)
        .for_each(|(r, ((fxr, fyr), smr))| {
            let (a, b) = (row_span[r].0 as usize, row_span[r].1 as usize);
            if a == b {
                return;
            }
            let row = Row {
                lo: r * w + a,
                len: b - a,
                cells,
                x,
                y,
                k,
                slot_offset,
                slot_inv_len,
            };
            row_forces(&row, &mut fxr[a..b], &mut fyr[a..b], &mut smr[a..b], wide);
        });
    let (fx, fy, smax): (&[Real], &[Real], &[Real]) = (fx, fy, smax);
    force
        .par_iter_mut()
        .zip(max_stretch.par_iter_mut())
        .zip(cell_of_node.par_iter())
        .with_min_len(MIN_NODES_PER_TASK)
        .for_each(|((f, s), &c)| {
            let c = c as usize;
            *f = Vector::new(fx[c], fy[c]);
            *s = smax[c];
        });
}

/// One grid row's inputs.
struct Row<'a> {
    lo: usize,
    len: usize,
    cells: usize,
    x: &'a [Real],
    y: &'a [Real],
    k: &'a [f32],
    slot_offset: &'a [isize],
    slot_inv_len: &'a [Real],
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

fn row_forces(row: &Row, fx: &mut [Real], fy: &mut [Real], smax: &mut [Real], wide: bool) {
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: `wide` is true only when the CPU reports AVX2 (`simd_available`), the one
        // precondition of calling a function compiled for it.
        unsafe { row_forces_avx2(row, fx, fy, smax) };
        return;
    }
    let _ = wide;
    row_forces_body(row, fx, fy, smax);
}

/// The same loop compiled for AVX2 (4 lanes of f64). Without fused multiply-add, which Rust never
/// introduces on its own, every operation rounds as in the baseline build: the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn row_forces_avx2(row: &Row, fx: &mut [Real], fy: &mut [Real], smax: &mut [Real]) {
    row_forces_body(row, fx, fy, smax);
}

#[inline(always)]
fn row_forces_body(row: &Row, fx: &mut [Real], fy: &mut [Real], smax: &mut [Real]) {
    let (lo, m) = (row.lo, row.len);
    fx.fill(0.0);
    fy.fill(0.0);
    smax.fill(Real::NEG_INFINITY);
    let xc = &row.x[lo..lo + m];
    let yc = &row.y[lo..lo + m];
    for (s, (&o, &il)) in row.slot_offset.iter().zip(row.slot_inv_len).enumerate() {
        let j0 = (lo as isize + o) as usize;
        let xn = &row.x[j0..j0 + m];
        let yn = &row.y[j0..j0 + m];
        let ks = &row.k[s * row.cells + lo..s * row.cells + lo + m];
        for q in 0..m {
            let dx = xn[q] - xc[q];
            let dy = yn[q] - yc[q];
            let len = (dx * dx + dy * dy).sqrt();
            let st = len * il - 1.0;
            let kk = Real::from(ks[q]);
            let f = kk * st / if len > TINY_LENGTH { len } else { TINY_LENGTH };
            fx[q] += dx * f;
            fy[q] += dy * f;
            // Broken and ghost bonds (k = 0) have no say in the max stretch.
            let cand = if kk > 0.0 { st } else { Real::NEG_INFINITY };
            smax[q] = if cand > smax[q] { cand } else { smax[q] };
        }
    }
}

/// [`bond_forces`] in `f32`: displacements relative to the reference grid, the stretch from the
/// displacement difference (`|η|² − |ξ|² = 2ξ·Δu + Δu²` has no cancellation), `f32` sums per
/// node in slot order, 8 lanes with AVX2. Deterministic like the `f64` loop; within `f32`
/// rounding of it (the tests bound the difference).
pub fn bond_forces_f32(
    pos: &[Vector],
    grid: &mut StencilBonds,
    force: &mut [Vector],
    max_stretch: &mut [Real],
) {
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
    ux.par_chunks_mut(w)
        .zip(uy.par_chunks_mut(w))
        .enumerate()
        .with_min_len(MIN_ROWS_PER_TASK)
        .for_each(|(r, (uxr, uyr))| {
            for n in row_nodes[r] as usize..row_nodes[r + 1] as usize {
                let c = cell_of_node[n] as usize;
                let q = c - r * w;
                uxr[q] = (pos[n].x - x0[c]) as f32;
                uyr[q] = (pos[n].y - y0[c]) as f32;
            }
        });
    let cells = w * rows;
    let (ux, uy, k): (&[f32], &[f32], &[f32]) = (ux, uy, k);
    let wide = simd_available();
    fx.par_chunks_mut(w)
        .zip(fy.par_chunks_mut(w))
        .zip(smax.par_chunks_mut(w))
        .enumerate()
        .skip(pad)
        .take(rows.saturating_sub(2 * pad))
        .with_min_len(MIN_ROWS_PER_TASK)
        .for_each(|(r, ((fxr, fyr), smr))| {
            let (a, b) = (row_span[r].0 as usize, row_span[r].1 as usize);
            if a == b {
                return;
            }
            let row = Row32 {
                lo: r * w + a,
                len: b - a,
                cells,
                ux,
                uy,
                k,
                slot_offset,
                slot_xi,
                slot_len,
            };
            row_forces32(&row, &mut fxr[a..b], &mut fyr[a..b], &mut smr[a..b], wide);
        });
    let (fx, fy, smax): (&[f32], &[f32], &[f32]) = (fx, fy, smax);
    force
        .par_iter_mut()
        .zip(max_stretch.par_iter_mut())
        .zip(cell_of_node.par_iter())
        .with_min_len(MIN_NODES_PER_TASK)
        .for_each(|((f, s), &c)| {
            let c = c as usize;
            *f = Vector::new(Real::from(fx[c]), Real::from(fy[c]));
            *s = Real::from(smax[c]);
        });
}

/// One grid row's inputs for the `f32` loop.
struct Row32<'a> {
    lo: usize,
    len: usize,
    cells: usize,
    ux: &'a [f32],
    uy: &'a [f32],
    k: &'a [f32],
    slot_offset: &'a [isize],
    slot_xi: &'a [[f32; 2]],
    slot_len: &'a [f32],
}

fn row_forces32(row: &Row32, fx: &mut [f32], fy: &mut [f32], smax: &mut [f32], wide: bool) {
    #[cfg(target_arch = "x86_64")]
    if wide {
        // SAFETY: `wide` is true only when the CPU reports AVX2 (`simd_available`), the one
        // precondition of calling a function compiled for it.
        unsafe { row_forces32_avx2(row, fx, fy, smax) };
        return;
    }
    let _ = wide;
    row_forces32_body(row, fx, fy, smax);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn row_forces32_avx2(row: &Row32, fx: &mut [f32], fy: &mut [f32], smax: &mut [f32]) {
    row_forces32_body(row, fx, fy, smax);
}

#[inline(always)]
fn row_forces32_body(row: &Row32, fx: &mut [f32], fy: &mut [f32], smax: &mut [f32]) {
    let (lo, m) = (row.lo, row.len);
    fx.fill(0.0);
    fy.fill(0.0);
    smax.fill(f32::NEG_INFINITY);
    let uxc = &row.ux[lo..lo + m];
    let uyc = &row.uy[lo..lo + m];
    for (s, ((&o, &[xx, xy]), &l)) in row
        .slot_offset
        .iter()
        .zip(row.slot_xi)
        .zip(row.slot_len)
        .enumerate()
    {
        let j0 = (lo as isize + o) as usize;
        let uxn = &row.ux[j0..j0 + m];
        let uyn = &row.uy[j0..j0 + m];
        let ks = &row.k[s * row.cells + lo..s * row.cells + lo + m];
        for q in 0..m {
            let dux = uxn[q] - uxc[q];
            let duy = uyn[q] - uyc[q];
            let dx = xx + dux;
            let dy = xy + duy;
            let len = (dx * dx + dy * dy).sqrt();
            let st = (2.0 * (xx * dux + xy * duy) + (dux * dux + duy * duy)) / (l * (len + l));
            let kk = ks[q];
            let f = kk * st
                / if len > TINY_LENGTH32 {
                    len
                } else {
                    TINY_LENGTH32
                };
            fx[q] += dx * f;
            fy[q] += dy * f;
            let cand = if kk > 0.0 { st } else { f32::NEG_INFINITY };
            smax[q] = if cand > smax[q] { cand } else { smax[q] };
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
            grid, max_stretch, ..
        } = &mut *bonds;
        bond_forces(pos, grid, force, max_stretch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::{build_bonds, disk_lattice};
    use crate::scene::stencil;

    #[test]
    fn grid_kernel_gives_the_csr_sums_bit_for_bit() {
        let lattice = disk_lattice(24, 0.1);
        let mut bonds = build_bonds(&lattice, &stencil(3.015), 1.5);
        // Distort the body and break and weaken some bonds.
        let pos: Vec<Vector> = lattice
            .cell
            .iter()
            .map(|c| {
                let (i, j) = (f64::from(c[0]), f64::from(c[1]));
                Vector::new(
                    0.1 * i * (1.0 + 1e-3 * (0.3 * j).sin()),
                    0.1 * j * (1.0 - 2e-3 * (0.2 * i).cos()),
                )
            })
            .collect();
        for b in (0..bonds.neighbor.len()).step_by(7) {
            bonds.set_stiffness(b, 0.3);
        }
        for i in (0..bonds.node_count()).step_by(5) {
            let b = bonds.row(i).start;
            bonds.break_half(i, b);
        }
        let n = pos.len();
        let (mut f1, mut s1) = (vec![Vector::ZERO; n], vec![0.0; n]);
        let (mut f2, mut s2) = (vec![Vector::ZERO; n], vec![0.0; n]);
        bond_forces_csr(&pos, &bonds, &mut f1, &mut s1);
        bond_forces(&pos, &mut bonds.grid, &mut f2, &mut s2);
        assert!(f1.iter().any(|f| f.length() > 0.0));
        bonds.grid.precision = Precision::F64;
        bond_forces(&pos, &mut bonds.grid, &mut f2, &mut s2);
        assert_eq!(f1, f2);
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
}
