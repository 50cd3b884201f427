//! The damage field of every test, kept so threshold analyses rerun without the tests: one
//! 16-bit grey + alpha PNG per test, one pixel per grid cell of the body's bounding box (pixel
//! `(x, y)` is grid cell `(min_i + x, min_j + y)`, so the image is upside down on screen). Grey
//! holds the node's broken bonds, alpha its initial bonds plus one (0: no node). The damage
//! `broken/initial` is therefore exact, and nodes come back in the engine's order (row by row, `j`
//! then `i` ascending, as [`crate::discretize::disk_lattice`] numbers them). Mostly-zero fields
//! compress to a few kB.

use std::path::Path;

use image::{ImageBuffer, LumaA};

use super::StudyError;
use crate::components::{Bonds, Lattice, LatticeKind};
use crate::discretize::lattice_from_cells;

/// A decoded damage field.
#[derive(Debug, Clone)]
pub struct DamageField {
    /// The grid of its nodes (spacing 1: the PNG does not hold it).
    pub lattice: Lattice,
    /// Broken bonds per node.
    pub broken: Vec<u16>,
    /// Initial bonds per node.
    pub initial: Vec<u16>,
}

impl DamageField {
    /// The field of a body.
    pub fn of(lattice: &Lattice, bonds: &Bonds) -> DamageField {
        let n = lattice.cell.len();
        DamageField {
            lattice: lattice.clone(),
            broken: (0..n)
                .map(|i| bonds.broken[i].min(u32::from(u16::MAX - 1)) as u16)
                .collect(),
            initial: (0..n)
                .map(|i| bonds.initial(i).min(u32::from(u16::MAX - 1)) as u16)
                .collect(),
        }
    }

    /// Damage per node, `broken/initial` (0 for a node without bonds), exactly as
    /// [`Bonds::damage`] gives it.
    pub fn damage(&self) -> Vec<f64> {
        self.broken
            .iter()
            .zip(&self.initial)
            .map(|(&b, &n)| {
                if n == 0 {
                    0.0
                } else {
                    f64::from(b) / f64::from(n)
                }
            })
            .collect()
    }

    /// Writes the field as a PNG (atomically).
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_png(&self, path: &Path) -> Result<(), StudyError> {
        let l = &self.lattice;
        let (w, h) = (l.size[0] as u32, l.size[1] as u32);
        let mut img: ImageBuffer<LumaA<u16>, Vec<u16>> = ImageBuffer::new(w, h);
        for (k, c) in l.cell.iter().enumerate() {
            let (x, y) = ((c[0] - l.min[0]) as u32, (c[1] - l.min[1]) as u32);
            img.put_pixel(x, y, LumaA([self.broken[k], self.initial[k] + 1]));
        }
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| StudyError::io(path, std::io::Error::other(e)))?;
        super::table::write_atomic(path, &bytes)
    }

    /// Reads a field written by [`DamageField::write_png`] for a body on the lattice `kind` (the
    /// PNG holds the grid cells, not which lattice they are of: the study's scene says).
    ///
    /// # Errors
    /// I/O and decoding errors.
    pub fn read_png(path: &Path, kind: LatticeKind) -> Result<DamageField, StudyError> {
        let img = image::open(path)
            .map_err(|e| StudyError::io(path, std::io::Error::other(e)))?
            .into_luma_alpha16();
        let (w, h) = img.dimensions();
        let mut cell = Vec::new();
        let mut broken = Vec::new();
        let mut initial = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let LumaA([b, a]) = *img.get_pixel(x, y);
                if a > 0 {
                    cell.push([x as i32, y as i32]);
                    broken.push(b);
                    initial.push(a - 1);
                }
            }
        }
        Ok(DamageField {
            lattice: lattice_from_cells(kind, cell, 1.0),
            broken,
            initial,
        })
    }
}
