//! Studies of 3D scenes: `perigrain study` with a `Scene3D` base. The study file, the sweep
//! expansion, the sample seeds, shards, resume and the results files are the 2D study's
//! ([`crate::study`]); what differs is the test each key runs (a sphere between plates or on a
//! wall), the axes a sphere takes, and the damage field each test keeps, one byte per node
//! ([`Damage3`]).
//!
//! A row of `tests.csv` reads as in 2D with these meanings: `peak_force` in N, `sigma_t` the
//! sphere's `2.8·F/(π·D²)`, `defects_*` the pennies (drawn in the circumscribing cube, meeting
//! the sphere, crossed by a broken bond), `mean_fragment_area_ratio` the mean fragment's volume
//! over the sphere's, `grid_rotation` the angle of the lattice's rotation (degrees, about its
//! axis), and the energy and `t_n` columns unmeasured (NaN).

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::runner::{DAMAGE_DIR, StudyTest, panic_message};
use super::spec::{AxisValue, Orientation, Plan3, StudyScene, TestKey};
use super::table::TestRow;
use super::{Study, StudyError};
use crate::dim3::penny::segment_crosses_penny;
use crate::dim3::scene::{Body3, Defects3, Loading3, Orientation3, Scene3D};
use crate::dim3::{End3, Sim3, flood_fill3, node_damage};

fn random(
    scene: &mut Scene3D,
) -> Result<
    (
        &mut f64,
        &mut f64,
        &mut crate::discretize::LengthLaw,
        &mut crate::discretize::Normal,
    ),
    String,
> {
    match &mut scene.defects {
        Defects3::Random {
            d_over_d0,
            count_at_d0,
            length_over_d0,
            modulus_ratio,
        } => Ok((d_over_d0, count_at_d0, length_over_d0, modulus_ratio)),
        _ => Err("needs a base scene with `defects: Random(..)`".to_string()),
    }
}

/// Why a 3D study cannot sweep the axis `name`.
fn only_2d(name: &str) -> String {
    format!(
        "`{name}` is an axis of 2D studies only; a 3D study sweeps DOverD0, DefectCount, \
         DefectLength, DefectModulus, NodesPerDiameter, HorizonFactor, PlateSpeed, ImpactSpeed, \
         DampingRatio, Friction or StopFraction"
    )
}

impl StudyScene for Scene3D {
    fn apply(&mut self, value: &AxisValue) -> Result<(), String> {
        let Body3::Sphere {
            nodes_per_diameter,
            horizon_factor,
            ..
        } = &mut self.body;
        match *value {
            AxisValue::DOverD0(x) => *random(self)?.0 = x,
            AxisValue::DefectCount(x) => *random(self)?.1 = x,
            AxisValue::DefectLength(n) => *random(self)?.2 = n,
            AxisValue::DefectModulus(n) => *random(self)?.3 = n,
            AxisValue::NodesPerDiameter(n) => *nodes_per_diameter = n,
            AxisValue::HorizonFactor(x) => *horizon_factor = x,
            AxisValue::PlateSpeed(v) => match &mut self.loading {
                Loading3::Plates { plate_speed } => *plate_speed = v,
                Loading3::Impact { .. } => {
                    return Err("needs a base scene with a `Plates` loading".into());
                }
            },
            AxisValue::ImpactSpeed(v) => match &mut self.loading {
                Loading3::Impact { speed } => *speed = v,
                Loading3::Plates { .. } => {
                    return Err("needs a base scene with an `Impact` loading".into());
                }
            },
            AxisValue::DampingRatio(r) => self.damping.ratio = r,
            AxisValue::Friction(x) => self.contact.friction = x,
            AxisValue::StopFraction(x) => self.stop.force_below_peak_fraction = Some(x),
            AxisValue::GridRotation(_) => return Err(only_2d("GridRotation")),
            AxisValue::LoadingAngle(_) => return Err(only_2d("LoadingAngle")),
            AxisValue::Lattice(_) => return Err(only_2d("Lattice")),
            AxisValue::Horizon(_) => return Err(only_2d("Horizon")),
            AxisValue::Diameter(_) => return Err(only_2d("Diameter")),
            AxisValue::DefectTipRamp(_) => return Err(only_2d("DefectTipRamp")),
        }
        Ok(())
    }
    fn check(&self) -> Result<(), String> {
        self.validate().map_err(|e| e.to_string())
    }
    fn defect_free(&self) -> Self {
        let mut r = self.clone();
        r.defects = Defects3::None;
        r.seed = 0;
        r.name = String::new();
        r
    }
    fn set_name(&mut self, name: String) {
        self.name = name;
    }
    fn name(&self) -> &str {
        &self.name
    }
    fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
    }
    fn seed(&self) -> u64 {
        self.seed
    }
    fn turn_degrees(&self) -> f64 {
        self.rotation().to_axis_angle().1.to_degrees()
    }
    fn turned(mut self, i: u32, _n: u32) -> Self {
        // A defect-free sphere draws nothing but its rotation from its seed, so turn 0 is the
        // `DefectFree` reference of a base whose orientation is `Random`.
        let Body3::Sphere { orientation, .. } = &mut self.body;
        *orientation = Orientation3::Random;
        self.seed = u64::from(i);
        self
    }
    fn d_over_d0(&self) -> Option<f64> {
        match self.defects {
            Defects3::Random { d_over_d0, .. } => Some(d_over_d0),
            _ => None,
        }
    }
    fn orient_sample(&mut self, _loading_angle: f64) {
        // The lattice's rotation is drawn from the sample's seed.
        let Body3::Sphere { orientation, .. } = &mut self.body;
        *orientation = Orientation3::Random;
    }
}

/// A 3D test's damage field: each node's damage as a byte, `round(255·d)`, in the node order of
/// the sphere its scene builds (the scene and seed in `study.ron` and `tests.csv` rebuild the
/// nodes). The file is a one-line header, `perigrain damage3 v1 nodes=N\n`, then the `N` bytes;
/// numpy reads it as `np.fromfile(path, np.uint8, offset=len(header))`.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage3 {
    /// One byte per node.
    pub bytes: Vec<u8>,
}

/// The header's first words.
const DAMAGE3_MAGIC: &str = "perigrain damage3 v1 nodes=";

impl Damage3 {
    /// Quantizes a damage field.
    pub fn of(damage: &[f64]) -> Damage3 {
        Damage3 {
            bytes: damage
                .iter()
                .map(|d| (d.clamp(0.0, 1.0) * 255.0).round() as u8)
                .collect(),
        }
    }

    /// Each node's damage, to 1/510.
    pub fn damage(&self) -> Vec<f64> {
        self.bytes.iter().map(|&b| f64::from(b) / 255.0).collect()
    }

    /// Writes the file, atomically.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write(&self, path: &Path) -> Result<(), StudyError> {
        let mut out = format!("{DAMAGE3_MAGIC}{}\n", self.bytes.len()).into_bytes();
        out.extend_from_slice(&self.bytes);
        super::table::write_atomic(path, &out)
    }

    /// Reads a file written by [`Damage3::write`].
    ///
    /// # Errors
    /// I/O errors, or [`StudyError::Table`] for a file of another kind or length.
    pub fn read(path: &Path) -> Result<Damage3, StudyError> {
        let bytes = std::fs::read(path).map_err(|e| StudyError::io(path, e))?;
        let bad = |message: String| StudyError::Table {
            path: path.into(),
            message,
        };
        let end = bytes
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| bad("no header line".into()))?;
        let head = std::str::from_utf8(&bytes[..end]).map_err(|_| bad("no header".into()))?;
        let n: usize = head
            .strip_prefix(DAMAGE3_MAGIC)
            .and_then(|n| n.parse().ok())
            .ok_or_else(|| bad(format!("expected `{DAMAGE3_MAGIC}N`, got `{head}`")))?;
        let body = &bytes[end + 1..];
        if body.len() != n {
            return Err(bad(format!(
                "{} bytes of damage, the header says {n}",
                body.len()
            )));
        }
        Ok(Damage3 {
            bytes: body.to_vec(),
        })
    }
}

/// The damage file of a 3D test, relative to the study folder.
pub fn damage3_path(key: TestKey) -> PathBuf {
    let name = match key {
        TestKey::Reference(r) => format!("ref{r:02}.damage3"),
        TestKey::Sample { point, sample } => format!("p{point:03}_s{sample:05}.damage3"),
    };
    Path::new(DAMAGE_DIR).join(name)
}

fn end_name(end: End3) -> &'static str {
    match end {
        End3::ForceDrop => "force_drop",
        End3::MaxTravel => "max_travel",
        End3::Rebound => "rebound",
        End3::MaxSteps => "max_steps",
        End3::BlowUp => "numerical_failure",
    }
}

/// Pennies meeting the sphere that at least one broken bond crosses.
fn pennies_cracked(sim: &Sim3) -> usize {
    let body = sim.body();
    let bonds = &body.bonds;
    let r = 0.5 * sim.scene.diameter();
    let broken: Vec<(glam::DVec3, glam::DVec3)> = (0..body.nodes.len())
        .flat_map(|i| bonds.row(i).map(move |b| (i, b)))
        .filter(|&(i, b)| bonds.broken[b] && (bonds.neighbour[b] as usize) > i)
        .map(|(i, b)| {
            let x = body.nodes.reference[i];
            (x, x + bonds.reference_vector(b))
        })
        .collect();
    sim.scene
        .pennies()
        .iter()
        .filter(|p| crate::dim3::scene::penny_meets_ball(p, r))
        .filter(|p| {
            let reach = p.radius + 2.0 * body.horizon;
            broken.iter().any(|&(a, b)| {
                (a - p.centre).length_squared() <= reach * reach && segment_crosses_penny(a, b, p)
            })
        })
        .count()
}

impl StudyTest for Scene3D {
    type Field = Damage3;

    fn run_test(
        plan: &Plan3,
        key: TestKey,
        sigma_th: f64,
        threads: usize,
    ) -> (TestRow, Option<Damage3>) {
        let scene = plan.scene(key);
        let (kind, point, sample) = match key {
            TestKey::Reference(r) => ("reference", r, 0),
            TestKey::Sample { point, sample } => ("sample", point, sample),
        };
        let Body3::Sphere {
            nodes_per_diameter, ..
        } = scene.body;
        let speed = match scene.loading {
            Loading3::Plates { plate_speed } => plate_speed,
            Loading3::Impact { speed } => speed,
        };
        let mut row = TestRow {
            kind: kind.into(),
            point,
            d_over_d0: scene.d_over_d0(),
            nodes_per_diameter,
            plate_speed: speed,
            sample,
            seed: plan.seed(key),
            sigma_th,
            status: "failed".into(),
            threads,
            ..TestRow::unmeasured()
        };
        let start = Instant::now();
        let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| {
            let mut sim = Sim3::new(&scene);
            let end = sim.run_with(u64::MAX, |_| {});
            (end, sim)
        }));
        row.wall_seconds = start.elapsed().as_secs_f64();
        let (end, sim) = match outcome {
            Ok(v) => v,
            Err(panic) => {
                row.failure = format!("the engine panicked: {}", panic_message(&*panic));
                return (row, None);
            }
        };
        let body = sim.body();
        let damage = node_damage(body);
        let o = &scene.output;
        let fragments = flood_fill3(body, &damage, o.damage_threshold, o.min_fragment_nodes);
        let t = sim.test();
        row.grid_rotation = scene.turn_degrees();
        row.defects_total = sim.built.pennies;
        row.defects_in_disk = sim.built.pennies_inside;
        row.defects_cracked = pennies_cracked(&sim);
        row.peak_force = t.peak;
        row.peak_displacement = t.peak_travel;
        row.sigma_t = if t.impact { f64::NAN } else { sim.strength() };
        if matches!(key, TestKey::Reference(_)) {
            row.sigma_th = row.sigma_t;
        }
        row.sigma_t_over_sigma_th = row.sigma_t / row.sigma_th;
        row.fragment_count = fragments.count();
        let ratios = fragments.volume_ratios();
        row.mean_fragment_area_ratio = if ratios.is_empty() {
            0.0
        } else {
            ratios.iter().sum::<f64>() / ratios.len() as f64
        };
        row.broken_bonds = sim.world.resource::<crate::dim3::BrokenBonds3>().0;
        row.mass = body.nodes.mass.iter().sum();
        row.fines_fraction = fragments.fines_fraction();
        row.steps = t.step;
        row.end_reason = end_name(end).into();
        if end == End3::BlowUp {
            row.failure = "numerical failure".into();
        } else {
            row.status = "ok".into();
        }
        (row, Some(Damage3::of(&damage)))
    }

    fn write_field(field: &Damage3, dir: &Path, key: TestKey) -> Result<(), StudyError> {
        field.write(&dir.join(damage3_path(key)))
    }
}

/// Whether the orientation option means anything for this study: 3D samples are turned by a
/// rotation drawn from their seed (`Orientation3::Random`, the scenes' default) either way.
pub fn orientation_note(study: &Study) -> &'static str {
    match study.orientation {
        Orientation::Random => "every sample's lattice turned by a rotation drawn from its seed",
        Orientation::Fixed => "each sample's lattice as its scene's `orientation` says",
    }
}
