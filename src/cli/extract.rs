//! `perigrain extract DIR --point P --sample S`: one test of a study folder as a standalone scene,
//! to rerun and look at in detail (`perigrain run` writes every picture and field of it).

use std::path::PathBuf;

use crate::study::spec::{PlanOf, StudyScene};
use crate::study::{StudyError, TestKey, runner::read_folder_study};

/// Arguments of `perigrain extract`.
#[derive(Debug, clap::Args)]
pub struct ExtractArgs {
    /// A study folder (the one `perigrain study` wrote, holding `study.ron`).
    pub dir: PathBuf,
    /// The point (the `point` column of `tests.csv`).
    #[arg(long, required_unless_present = "reference", requires = "sample")]
    pub point: Option<usize>,
    /// The sample (the `sample` column of `tests.csv`).
    #[arg(long, requires = "point")]
    pub sample: Option<u32>,
    /// A defect-free reference test instead (its index in `references.csv`).
    #[arg(long, conflicts_with_all = ["point", "sample"])]
    pub reference: Option<usize>,
    /// Where to write the scene (default: `DIR/extract/<test name>.ron`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The test that `--reference R`, or `--point P --sample S`, names in `plan` (clap has made sure
/// that one of them is given, `--point` with `--sample`).
///
/// # Errors
/// A message naming the study's range where the test is not in it.
pub(super) fn test_key<S: StudyScene>(
    plan: &PlanOf<S>,
    reference: Option<usize>,
    point: Option<usize>,
    sample: Option<u32>,
) -> Result<TestKey, String> {
    let samples = plan.study.samples;
    match (reference, point, sample) {
        (Some(r), ..) if r < plan.references.len() => Ok(TestKey::Reference(r)),
        (Some(r), ..) => Err(format!(
            "--reference {r}: the study has {} reference test(s)",
            plan.references.len()
        )),
        (None, Some(p), Some(s)) if p < plan.points.len() && s < samples => Ok(TestKey::Sample {
            point: p,
            sample: s,
        }),
        (None, Some(p), Some(s)) => Err(format!(
            "--point {p} --sample {s}: the study has points 0 to {} and samples 0 to {}",
            plan.points.len().saturating_sub(1),
            samples.saturating_sub(1)
        )),
        _ => Err("give --point P --sample S, or --reference R".into()),
    }
}

/// What a test is, in words: `point 2 (D/D0 = 4), sample 1` or `reference 0`.
pub(super) fn describe<S: StudyScene>(plan: &PlanOf<S>, key: TestKey) -> String {
    match key {
        TestKey::Reference(r) => format!("reference {r}"),
        TestKey::Sample { point, sample } => {
            format!(
                "point {point} ({}), sample {sample}",
                plan.points[point].label
            )
        }
    }
}

/// Runs `perigrain extract`.
pub fn extract(args: &ExtractArgs) -> anyhow::Result<i32> {
    let fail = |e: StudyError| {
        eprintln!("error: {e}");
        Ok(super::EXIT_BAD_INPUT)
    };
    let study = match read_folder_study(&args.dir) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    if study.is_3d() {
        match study.plan3() {
            Ok(plan) => write_test(args, &plan),
            Err(e) => fail(e),
        }
    } else {
        match study.plan() {
            Ok(plan) => write_test(args, &plan),
            Err(e) => fail(e),
        }
    }
}

/// Writes the test of `plan` that `args` names as a scene file (a 2D `Scene` or a 3D
/// `Scene3D`, which `perigrain run` tells apart).
fn write_test<S: StudyScene + serde::Serialize>(
    args: &ExtractArgs,
    plan: &PlanOf<S>,
) -> anyhow::Result<i32> {
    let key = match test_key(plan, args.reference, args.point, args.sample) {
        Ok(k) => k,
        Err(message) => {
            eprintln!("error: {message}");
            return Ok(super::EXIT_BAD_INPUT);
        }
    };
    let scene = plan.scene(key);
    let out = args.out.clone().unwrap_or_else(|| {
        args.dir
            .join("extract")
            .join(format!("{}.ron", scene.name()))
    });
    let what = describe(plan, key);
    let text = format!(
        "// {what} of the study in {}: seed {}. Rerun with `perigrain run {}`.\n{}\n",
        args.dir.display(),
        scene.seed(),
        out.display(),
        ron::ser::to_string_pretty(&scene, ron::ser::PrettyConfig::new().struct_names(true))
            .expect("a scene serializes")
    );
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::write(&out, text)?;
    println!("scene             {} ({what})", out.display());
    Ok(0)
}
