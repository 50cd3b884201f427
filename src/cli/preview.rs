//! `perigrain preview FIELD.png` or `perigrain preview DIR --point P --sample S` (or
//! `--reference R`): a study's damage field (a 16-bit grey + alpha PNG that an image viewer
//! shows blank, `src/study/damage.rs`) as an 8-bit RGB picture to look at: the damage in the
//! colours of a run's `damage.png` with its colour bar, the fragments beside it, and a scale bar
//! with the particle's diameter (from the study's scene), and a Brazilian test's plates where
//! they stood at its peak force.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::analysis::flood_fill;
use crate::components::{Lattice, LatticeKind, Plate};
use crate::output::{self, Scale};
use crate::scene::{Body, Scene};
use crate::sim::Sim;
use crate::study::damage::DamageField;
use crate::study::runner::{DAMAGE_DIR, damage_path, read_folder_study};
use crate::study::table::{self, REFERENCES_CSV, TESTS_CSV};
use crate::study::{Plan, TestKey};

/// The lattice of a field outside its study folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LatticeArg {
    /// The square grid.
    Square,
    /// The triangular lattice.
    Triangular,
}

/// Arguments of `perigrain preview`.
#[derive(Debug, clap::Args)]
pub struct PreviewArgs {
    /// A damage field (`DIR/damage/p000_s00000.png` of a study folder), or a study folder with
    /// `--point` and `--sample` (or `--reference`).
    pub path: PathBuf,
    /// The point (the `point` column of `tests.csv`), with a study folder.
    #[arg(long, requires = "sample")]
    pub point: Option<usize>,
    /// The sample (the `sample` column of `tests.csv`).
    #[arg(long, requires = "point")]
    pub sample: Option<u32>,
    /// A defect-free reference test instead (its index in `references.csv`).
    #[arg(long, conflicts_with_all = ["point", "sample"])]
    pub reference: Option<usize>,
    /// Where to write the picture (default: `DIR/preview/<field's name>` for a field of a study
    /// folder, `<FIELD>_preview.png` beside any other).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The lattice of a field outside a study folder (the study's scene says for its own).
    #[arg(long, value_enum)]
    pub lattice: Option<LatticeArg>,
    /// Damage threshold of the fragments (default: the study scene's `output.damage_threshold`,
    /// 0.3 without a study).
    #[arg(long)]
    pub threshold: Option<f64>,
}

/// The study a field belongs to, and which of its tests it is.
struct Owner {
    dir: PathBuf,
    plan: Plan,
    key: TestKey,
}

impl Owner {
    fn scene(&self) -> Scene {
        self.plan.scene(self.key)
    }
}

/// The plates of a study's Brazilian test where they stood at its peak force, and the body's
/// lattice they are placed against. The test's scene is spawned (its plates touching the disk,
/// as the run starts) and each plate moved along its normal by half the closing at the peak
/// (`peak_displacement` of the test's row: the plates close symmetrically). A study keeps the
/// damage at the end of the test but not the plates' final positions; at the peak they stand a
/// few micrometres short of where they end, about a pixel. The PNG numbers its cells from its
/// corner, so its lattice is the body's translated by whole cells: the body's own (same cells
/// in the same order, its spacing and rotation) replaces it. `None` for another loading, a test
/// without a row, or a field that is not this body's.
fn plates_at_peak(owner: &Owner, scene: &Scene, field: &Lattice) -> Option<(Vec<Plate>, Lattice)> {
    if scene.loading.spec().kind() != "brazilian" {
        return None;
    }
    let file = match owner.key {
        TestKey::Reference(_) => REFERENCES_CSV,
        TestKey::Sample { .. } => TESTS_CSV,
    };
    let rows = table::read_rows(&owner.dir.join(file)).ok()?.rows;
    let row = rows.iter().find(|r| r.key() == owner.key && r.ok())?;
    let sim = Sim::from_scene(scene).ok()?;
    let body = sim.world.get::<Lattice>(sim.body_entity())?;
    let same = body.cell.len() == field.cell.len()
        && body.cell.iter().zip(&field.cell).all(|(b, f)| {
            b[0] - body.min[0] == f[0] - field.min[0] && b[1] - body.min[1] == f[1] - field.min[1]
        });
    if !same {
        return None;
    }
    let half = 0.5 * row.peak_displacement;
    let plates = sim
        .plates()
        .into_iter()
        .map(|mut p| {
            p.point += p.normal * half;
            p
        })
        .collect();
    Some((plates, body.clone()))
}

/// The test a damage field's file name names (`p001_s00002.png`, `ref00.png`).
fn key_of_name(name: &str) -> Option<TestKey> {
    let stem = name.strip_suffix(".png")?;
    if let Some(r) = stem.strip_prefix("ref") {
        return r.parse().ok().map(TestKey::Reference);
    }
    let (p, s) = stem.strip_prefix('p')?.split_once("_s")?;
    Some(TestKey::Sample {
        point: p.parse().ok()?,
        sample: s.parse().ok()?,
    })
}

/// The study folder holding `file` (as `DIR/damage/NAME.png`) and its test, if both are there.
fn owner_of_file(file: &Path) -> Option<Owner> {
    let damage = file.parent()?;
    if damage.file_name()? != DAMAGE_DIR {
        return None;
    }
    let dir = damage.parent()?.to_path_buf();
    let key = key_of_name(file.file_name()?.to_str()?)?;
    let plan = read_folder_study(&dir).ok()?.plan().ok()?;
    let known = match key {
        TestKey::Reference(r) => r < plan.references.len(),
        TestKey::Sample { point, sample } => {
            point < plan.points.len() && sample < plan.study.samples
        }
    };
    known.then_some(Owner { dir, plan, key })
}

/// Runs `perigrain preview`.
pub fn preview(args: &PreviewArgs) -> anyhow::Result<i32> {
    let bad = |message: String| {
        eprintln!("error: {message}");
        Ok(super::EXIT_BAD_INPUT)
    };
    if !args.path.exists() {
        return bad(format!("{}: no such file or folder", args.path.display()));
    }
    let (file, owner) = if args.path.is_dir() {
        let dir = &args.path;
        let plan = match read_folder_study(dir).and_then(|s| s.plan()) {
            Ok(p) => p,
            Err(e) => return bad(e.to_string()),
        };
        let key = match super::extract::test_key(&plan, args.reference, args.point, args.sample) {
            Ok(k) => k,
            Err(m) => return bad(m),
        };
        let file = dir.join(damage_path(key));
        if !file.is_file() {
            return bad(format!(
                "{}: no damage field ({} not done yet, or failed)",
                file.display(),
                super::extract::describe(&plan, key)
            ));
        }
        let owner = Owner {
            dir: dir.clone(),
            plan,
            key,
        };
        (file, Some(owner))
    } else {
        if args.point.is_some() || args.reference.is_some() {
            return bad(format!(
                "{}: --point, --sample and --reference name a test of a study folder, not of a file",
                args.path.display()
            ));
        }
        (args.path.clone(), owner_of_file(&args.path))
    };
    let scene = owner.as_ref().map(Owner::scene);
    let kind = match (args.lattice, &scene) {
        (Some(LatticeArg::Square), _) => LatticeKind::Square,
        (Some(LatticeArg::Triangular), _) => LatticeKind::Triangular,
        (None, Some(s)) => s.body.lattice(),
        (None, None) => {
            return bad(format!(
                "{}: not in a study folder's `{DAMAGE_DIR}/` (no study.ron two levels up naming this test), so its lattice is unknown: give --lattice square or --lattice triangular",
                file.display()
            ));
        }
    };
    match image::open(&file) {
        Ok(img) if img.color() == image::ColorType::La16 => {}
        Ok(img) => {
            return bad(format!(
                "{}: a {:?} image, not a study's damage field (16-bit grey + alpha)",
                file.display(),
                img.color()
            ));
        }
        Err(e) => return bad(format!("cannot read {}: {e}", file.display())),
    }
    let mut field = match DamageField::read_png(&file, kind) {
        Ok(f) => f,
        Err(e) => return bad(e.to_string()),
    };
    let threshold = args
        .threshold
        .or(scene.as_ref().map(|s| s.output.damage_threshold))
        .unwrap_or(0.3);
    if !(threshold > 0.0 && threshold < 1.0) {
        return bad(format!(
            "--threshold: expected a value in (0, 1), got {threshold}"
        ));
    }
    let min_nodes = scene.as_ref().map_or(1, |s| s.output.min_fragment_nodes);
    // The PNG holds grid cells: the spacing comes from the scene.
    let scale = scene.as_ref().map(|s| {
        field.lattice.spacing = s.body.spacing();
        Scale {
            spacing: s.body.spacing(),
            diameter: match s.body {
                Body::Disk { diameter, .. } => Some(diameter),
                Body::Rect { .. } => None,
            },
        }
    });
    let damage = field.damage();
    let fragments = flood_fill(&field.lattice, &damage, threshold).at_least(min_nodes);
    let theta = scene.as_ref().map_or(0.0, |s| s.body.grid_rotation());
    let plates = match (&owner, &scene) {
        (Some(o), Some(s)) => plates_at_peak(o, s, &field.lattice),
        _ => None,
    };
    let plates = match plates {
        Some((plates, lattice)) => {
            field.lattice = lattice;
            plates
        }
        None => Vec::new(),
    };
    let left = output::damage_figure(&field.lattice, &damage, scale, &plates);
    let right = output::fragments_figure(
        &field.lattice,
        &fragments,
        threshold,
        scale.map(|s| Scale {
            diameter: None,
            ..s
        }),
        &plates,
    );
    let broken: u64 = field.broken.iter().map(|&b| u64::from(b)).sum::<u64>() / 2;
    // The pictures are in the grid's frame: a turned grid shows its loaded diameter turned.
    let turned = if theta == 0.0 {
        String::new()
    } else {
        format!(
            ", grid turned {:.1}° (the loaded diameter {:.1}° clockwise from vertical here)",
            theta.to_degrees(),
            theta.to_degrees().rem_euclid(180.0)
        )
    };
    let title = match &owner {
        Some(o) => format!(
            "{}: {}, {} nodes, {broken} broken bonds{turned}",
            file.file_name().unwrap_or_default().to_string_lossy(),
            super::extract::describe(&o.plan, o.key),
            damage.len()
        ),
        None => format!(
            "{}: {} nodes, {broken} broken bonds (no study: no scale)",
            file.display(),
            damage.len()
        ),
    };
    let picture = output::side_by_side(&left, &right, &title);
    let out = match (&args.out, &owner) {
        (Some(o), _) => o.clone(),
        (None, Some(o)) => o
            .dir
            .join("preview")
            .join(file.file_name().unwrap_or_default()),
        (None, None) => {
            let stem = file.file_stem().unwrap_or_default().to_string_lossy();
            file.with_file_name(format!("{stem}_preview.png"))
        }
    };
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    output::save_png(&picture, &out).with_context(|| format!("cannot write {}", out.display()))?;
    println!(
        "preview           {} ({} × {} pixels; {} fragment(s) at T = {threshold})",
        out.display(),
        picture.width(),
        picture.height(),
        fragments.count()
    );
    let crack = scene
        .as_ref()
        .filter(|s| matches!(s.body, Body::Disk { .. }))
        .and_then(|s| {
            crate::analysis::crack_pattern(crate::analysis::CrackInput {
                lattice: &field.lattice,
                damage: &damage,
                threshold,
                rotation: (theta.cos(), theta.sin()),
                horizon_over_dx: s.body.horizon_factor(),
            })
        });
    if let Some(c) = crack {
        println!(
            "crack pattern     {}, tortuosity {:.3}, deviation {:.3} R (largest {:.3} R), angle {:.1}°, {} branch(es), {} secondary crack(s)",
            if c.joins_plates {
                "plate to plate"
            } else {
                "not plate to plate"
            },
            c.tortuosity,
            c.deviation_over_r,
            c.max_deviation_over_r,
            c.angle_deg,
            c.branches,
            c.secondary_cracks
        );
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_names_give_their_tests() {
        assert_eq!(
            key_of_name("p003_s00012.png"),
            Some(TestKey::Sample {
                point: 3,
                sample: 12
            })
        );
        assert_eq!(key_of_name("ref01.png"), Some(TestKey::Reference(1)));
        for name in ["p003.png", "damage.png", "p1_s2.vtu", "refx.png"] {
            assert_eq!(key_of_name(name), None, "{name}");
        }
        for key in [
            TestKey::Reference(2),
            TestKey::Sample {
                point: 12,
                sample: 345,
            },
        ] {
            let path = damage_path(key);
            let name = path.file_name().unwrap().to_str().unwrap();
            assert_eq!(key_of_name(name), Some(key));
        }
    }
}
