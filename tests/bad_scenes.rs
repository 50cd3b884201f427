//! Bad input to `perigrain check`: every scene under `tests/scenes/bad/` (one fault each, said in
//! its first line) and a few made on the fly (empty, binary, missing, endless) must be refused with
//! exit status 2 and one `error:` line on stderr that names the file, the RON `line:column` (parse
//! errors) or the field (range errors) and what is wrong, and never with a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Where the committed bad scenes live, relative to the crate root (the tests' working folder).
const BAD: &str = "tests/scenes/bad";

/// What the message must say besides the file name.
struct Case {
    /// File name under [`BAD`].
    file: &'static str,
    /// For parse errors, the RON line the message must point at (`file:LINE:COL:`); `None` for
    /// range errors, whose field path is among `keys`.
    line: Option<usize>,
    /// Case-insensitive substrings of the message.
    keys: &'static [&'static str],
}

const fn parse(file: &'static str, line: usize, keys: &'static [&'static str]) -> Case {
    Case {
        file,
        line: Some(line),
        keys,
    }
}

const fn range(file: &'static str, keys: &'static [&'static str]) -> Case {
    Case {
        file,
        line: None,
        keys,
    }
}

/// Every file in [`BAD`], with what its message must say.
const CASES: &[Case] = &[
    // Syntax.
    parse(
        "syntax_missing_paren.ron",
        7,
        &["unexpected field", "`material`", "`disk`"],
    ),
    parse("syntax_stray_comma.ron", 7, &["expected identifier"]),
    parse("syntax_garbage.ron", 6, &["expected identifier"]),
    parse("syntax_unclosed_string.ron", 4, &["expected end of string"]),
    parse("trailing_garbage.ron", 15, &["trailing characters"]),
    parse("empty.ron", 1, &["expected opening `(`", "`scene`"]),
    // Shape and types.
    parse(
        "unknown_field_top.ron",
        6,
        &["unexpected field", "`colour`", "`scene`"],
    ),
    parse(
        "unknown_field_nested.ron",
        7,
        &["unexpected field", "`poisson_ratio`", "`materialspec`"],
    ),
    parse(
        "unknown_variant_body.ron",
        6,
        &["unexpected variant", "`square`", "`disk`"],
    ),
    parse(
        "unknown_field_approach.ron",
        11,
        &["unexpected field", "`betwen`", "`fast`"],
    ),
    parse("wrong_type_string.ron", 7, &["expected float"]),
    parse(
        "integer_given_as_float.ron",
        6,
        &["`nodes_per_diameter` takes an integer", "got `96.0`"],
    ),
    parse(
        "integer_given_with_exponent.ron",
        13,
        &["`max_steps` takes an integer", "got `2e5`"],
    ),
    parse(
        "wrong_type_negative_unsigned.ron",
        6,
        &["integer is out of bounds"],
    ),
    parse("missing_field.ron", 7, &["missing field", "`density`"]),
    parse("missing_field_top.ron", 14, &["missing field", "`loading`"]),
    parse(
        "defect_length_unknown_law.ron",
        11,
        &[
            "unexpected variant",
            "`PowerLow`",
            "length law",
            "`PowerLaw`",
        ],
    ),
    parse(
        "defect_length_unknown_field.ron",
        11,
        &["unexpected field", "`alpha`", "`PowerLaw`", "`exponent`"],
    ),
    parse(
        "defect_length_missing_field.ron",
        11,
        &["missing field", "`max`", "`PowerLaw`"],
    ),
    parse(
        "defect_length_wrong_count.ron",
        11,
        &[
            "`PowerLaw` takes 3 values",
            "`exponent`, `min`, `max`",
            "got 2",
        ],
    ),
    parse(
        "defect_length_not_a_number.ron",
        11,
        &[
            "expected a defect length law",
            "`LogNormal(mean: .., std: ..)`",
        ],
    ),
    // Ranges.
    range(
        "wrong_version.ron",
        &["`version`", "versions 1 to 4, got 5"],
    ),
    range(
        "horizon_given_twice.ron",
        &["`body.horizon`", "either in metres", "not both"],
    ),
    range(
        "name_with_slash.ron",
        &["`name`", "no slashes", "../escape/bad"],
    ),
    range("name_empty.ron", &["`name`", "non-empty"]),
    range(
        "negative_diameter.ron",
        &["`body.diameter`", "> 0", "got -0.01"],
    ),
    range(
        "nan_diameter.ron",
        &["`body.diameter`", "finite", "got nan"],
    ),
    range(
        "diameter_overflow.ron",
        &["`body.diameter`", "node mass", "inf", "si units"],
    ),
    range(
        "zero_nodes_per_diameter.ron",
        &["`body.nodes_per_diameter`", "4 to 20000", "got 0"],
    ),
    range(
        "nodes_per_diameter_above_limit.ron",
        &["`body.nodes_per_diameter`", "4 to 20000", "got 20001"],
    ),
    range(
        "memory_exhausting.ron",
        &["`body.nodes_per_diameter`", "gib", "314159053 nodes"],
    ),
    range(
        "memory_exhausting_rect.ron",
        &["`body.spacing`", "gib", "400000000 nodes"],
    ),
    range(
        "horizon_below_one.ron",
        &["`body.horizon_factor`", "1 to 10", "got 0.5"],
    ),
    range(
        "negative_youngs_modulus.ron",
        &["`material.youngs_modulus`", "> 0", "got -70000000000"],
    ),
    range(
        "youngs_modulus_overflow.ron",
        &["`material.youngs_modulus`", "micromodulus", "inf"],
    ),
    range("zero_density.ron", &["`material.density`", "> 0", "got 0"]),
    range(
        "critical_stretch_one.ron",
        &["`material.fracture.criticalstretch`", "below 1", "got 1"],
    ),
    range(
        "negative_fracture_energy.ron",
        &["`material.fracture.energy`", "> 0", "got -5"],
    ),
    range(
        "fracture_energy_huge.ron",
        &["`material.fracture.energy`", "critical stretch", "(0, 1)"],
    ),
    range(
        "zero_plate_speed.ron",
        &["`loading.brazilian.plate_speed`", "> 0", "got 0"],
    ),
    range(
        "negative_plate_speed.ron",
        &["`loading.brazilian.plate_speed`", "> 0", "got -0.25"],
    ),
    range(
        "negative_friction.ron",
        &["`contact.friction`", "≥ 0", "got -0.5"],
    ),
    range(
        "tangential_stiffness_above_one.ron",
        &[
            "`contact.tangential_stiffness`",
            "(0, 1]",
            "got 1.5",
            "stable time step",
        ],
    ),
    range(
        "negative_damping_ratio.ron",
        &["`damping.ratio`", "≥ 0", "got -0.1"],
    ),
    range(
        "damping_ratio_unstable.ron",
        &["`damping.ratio`", "γ·dt", "stable"],
    ),
    range(
        "safety_above_one.ron",
        &["`time_step.auto.safety`", "(0, 1]", "got 1.5"],
    ),
    range(
        "safety_subnormal.ron",
        &["`time_step.auto.safety`", "time step dt", "0e0"],
    ),
    range(
        "fixed_dt_unstable.ron",
        &["`time_step.fixed`", "stability limit"],
    ),
    range(
        "force_fraction_above_one.ron",
        &["`stop.force_below_peak_fraction`", "(0, 1)", "got 1.5"],
    ),
    range("max_steps_zero.ron", &["`stop.max_steps`", "at least 1"]),
    range(
        "damage_threshold_one.ron",
        &["`output.damage_threshold`", "(0, 1)", "got 1"],
    ),
    range(
        "damage_threshold_zero.ron",
        &["`output.damage_threshold`", "(0, 1)", "got 0"],
    ),
    range(
        "record_every_zero.ron",
        &["`output.record_every`", "at least 1"],
    ),
    range(
        "snapshot_every_zero.ron",
        &["`output.snapshot_every`", "at least 1"],
    ),
    range("movie_zero.ron", &["`output.movie`", "at least 1"]),
    range("defect_coinciding_ends.ron", &["`defects[1]`", "coincide"]),
    range(
        "defect_modulus_ratio_above_one.ron",
        &["`defects[0].modulus_ratio`", "[0, 1]", "stiffen", "got 1.5"],
    ),
    range(
        "defect_random_modulus_above_one.ron",
        &["`defects.modulus_ratio.mean`", "[0, 1]", "got 1.2"],
    ),
    range(
        "defect_random_negative_length.ron",
        &["`defects.length_over_d0.mean`", "> 0", "got -0.035"],
    ),
    range(
        "defect_length_lognormal_negative_std.ron",
        &[
            "`defects.length_over_d0.LogNormal.std`",
            "≥ 0",
            "got -0.005",
        ],
    ),
    range(
        "defect_length_lognormal_zero_mean.ron",
        &["`defects.length_over_d0.LogNormal.mean`", "> 0", "got 0"],
    ),
    range(
        "defect_length_power_law_negative_exponent.ron",
        &[
            "`defects.length_over_d0.PowerLaw.exponent`",
            "≥ 0",
            "got -2.5",
        ],
    ),
    range(
        "defect_length_power_law_negative_min.ron",
        &["`defects.length_over_d0.PowerLaw.min`", "> 0", "got -0.01"],
    ),
    range(
        "defect_length_power_law_min_above_max.ron",
        &[
            "`defects.length_over_d0.PowerLaw.max`",
            "above min",
            "got min 0.2 and max 0.1",
        ],
    ),
    range(
        "defect_length_power_law_range_too_wide.ron",
        &[
            "`defects.length_over_d0.PowerLaw`",
            "max/min",
            "above 1e100",
        ],
    ),
    range(
        "defect_orientation_negative_spread.ron",
        &["`defects.orientation.Aligned.spread`", "≥ 0", "got -5"],
    ),
    range(
        "defect_orientation_nan_spread.ron",
        &["`defects.orientation.Aligned.spread`", "finite", "got nan"],
    ),
    range(
        "defect_orientation_infinite_mean.ron",
        &["`defects.orientation.Aligned.mean`", "finite", "got inf"],
    ),
    parse(
        "defect_orientation_unknown_law.ron",
        13,
        &[
            "unexpected variant",
            "`isotropic`",
            "`uniform`",
            "`aligned`",
        ],
    ),
    range(
        "defect_rotation_out_of_range.ron",
        &["`defects.rotation`", "±360", "got 400"],
    ),
];

fn perigrain(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_perigrain"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the perigrain binary runs")
}

fn check(path: &str) -> Output {
    perigrain(&["check", path])
}

/// A scratch folder of this test binary, emptied of `name` first.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_scenes")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Whether `s` contains `prefix` followed by `DIGITS:DIGITS:` (a RON position).
fn has_position(s: &str, prefix: &str) -> bool {
    s.match_indices(prefix).any(|(i, _)| {
        let rest = &s[i + prefix.len()..];
        let col = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        col > 0 && rest[col..].starts_with(':')
    })
}

/// The problems of `out` as the refusal of `path`, or an empty list.
fn problems(out: &Output, path: &str, line: Option<usize>, keys: &[&str]) -> Vec<String> {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lower = stderr.to_lowercase();
    let mut p = Vec::new();
    if out.status.code() != Some(2) {
        p.push(format!("exit status {:?}, expected 2", out.status.code()));
    }
    if lower.contains("panicked") {
        p.push("stderr reports a panic".into());
    }
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.len() != 1 || !lines[0].starts_with("error: ") {
        p.push(format!(
            "expected one line starting with `error: `, got {} line(s)",
            lines.len()
        ));
    }
    if !stderr.contains(path) {
        p.push(format!("stderr does not name the file {path}"));
    }
    if let Some(line) = line
        && !has_position(&stderr, &format!("{path}:{line}:"))
    {
        p.push(format!("stderr does not point at `{path}:{line}:COL:`"));
    }
    for k in keys {
        if !lower.contains(&k.to_lowercase()) {
            p.push(format!("stderr lacks {k:?}"));
        }
    }
    p
}

/// Asserts nothing is wrong, else prints every case's problems together with its stderr.
fn assert_none(failures: &[(String, Vec<String>, String)]) {
    let bad: Vec<String> = failures
        .iter()
        .filter(|(_, p, _)| !p.is_empty())
        .map(|(name, p, stderr)| {
            format!(
                "{name}: {}\n    stderr: {}",
                p.join("; "),
                stderr.trim_end()
            )
        })
        .collect();
    assert!(
        bad.is_empty(),
        "{} case(s) failed:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn every_bad_scene_file_is_refused_with_a_clear_message() {
    let mut results = Vec::new();
    for case in CASES {
        let path = format!("{BAD}/{}", case.file);
        let out = check(&path);
        let p = problems(&out, &path, case.line, case.keys);
        results.push((
            case.file.to_string(),
            p,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ));
    }
    assert_none(&results);
}

#[test]
fn the_table_and_the_folder_agree_and_each_file_says_what_it_breaks() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(BAD);
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/scenes/bad exists")
        .map(|e| {
            e.expect("readable entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".ron"))
        .collect();
    on_disk.sort();
    let mut in_table: Vec<String> = CASES.iter().map(|c| c.file.to_string()).collect();
    in_table.sort();
    let before = in_table.len();
    in_table.dedup();
    assert_eq!(before, in_table.len(), "a file is listed twice in CASES");
    assert_eq!(
        on_disk, in_table,
        "every file in {BAD} needs a row in CASES and every row a file"
    );
    for name in &on_disk {
        let text = std::fs::read_to_string(dir.join(name)).expect("readable scene");
        let first = text.lines().next().unwrap_or("");
        assert!(
            first.starts_with("// ") && first.len() > 10,
            "{name}: the first line must be a `//` comment saying what it breaks"
        );
    }
    assert!(CASES.len() >= 22);
}

#[test]
fn generated_bad_files_are_refused() {
    let dir = scratch("generated");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).expect("scratch file");
        p.to_str().expect("UTF-8 path").to_owned()
    };
    // The typed parser refuses the second parenthesis; what matters is no stack overflow.
    let nested = "(".repeat(100_000);
    let cases: Vec<(&str, String, Option<usize>, &[&str])> = vec![
        (
            "zero bytes",
            write("zero_bytes.ron", b""),
            Some(1),
            &["expected opening `(`"],
        ),
        (
            "blank",
            write("blank.ron", b"  \n\t\n"),
            Some(1),
            &["expected opening `(`"],
        ),
        (
            "binary garbage",
            write("binary.ron", &[0xff, 0xfe, 0x00, 0x01, 0x80, 0xc3, 0x28]),
            None,
            &["cannot read", "utf-8"],
        ),
        (
            "deep nesting",
            write("nested.ron", nested.as_bytes()),
            Some(1),
            &["expected identifier"],
        ),
        (
            "a folder",
            dir.to_str().expect("UTF-8 path").to_owned(),
            None,
            &["cannot read"],
        ),
        (
            "missing file",
            dir.join("does_not_exist.ron")
                .to_str()
                .expect("UTF-8 path")
                .to_owned(),
            None,
            &["cannot read"],
        ),
    ];
    let mut results = Vec::new();
    for (name, path, line, keys) in cases {
        let out = check(&path);
        let p = problems(&out, &path, line, keys);
        results.push((
            name.to_string(),
            p,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ));
    }
    // An endless device must be refused by the size limit, not read until memory runs out.
    if Path::new("/dev/zero").exists() {
        let out = check("/dev/zero");
        let p = problems(&out, "/dev/zero", None, &["cannot read", "larger than"]);
        results.push((
            "/dev/zero".into(),
            p,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ));
    }
    assert_none(&results);
}

#[test]
fn run_refuses_bad_scenes_before_creating_the_output_folder() {
    let dir = scratch("run");
    let mut results = Vec::new();
    for (file, line, keys) in [
        (
            "syntax_stray_comma.ron",
            Some(7),
            &["expected identifier"][..],
        ),
        (
            "unknown_field_nested.ron",
            Some(7),
            &["`poisson_ratio`"][..],
        ),
        (
            "fixed_dt_unstable.ron",
            None,
            &["`time_step.fixed`", "stability limit"][..],
        ),
        ("name_with_slash.ron", None, &["`name`"][..]),
    ] {
        let path = format!("{BAD}/{file}");
        let out_dir = dir.join(file.trim_end_matches(".ron"));
        let out = perigrain(&[
            "run",
            &path,
            "--quiet",
            "--threads",
            "1",
            "--out",
            out_dir.to_str().expect("UTF-8 path"),
        ]);
        let mut p = problems(&out, &path, line, keys);
        if out_dir.exists() {
            p.push("the output folder was created".into());
        }
        results.push((
            format!("run {file}"),
            p,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ));
    }
    let missing = dir.join("does_not_exist.ron");
    let missing = missing.to_str().expect("UTF-8 path");
    let out = perigrain(&[
        "run",
        missing,
        "--quiet",
        "--out",
        dir.join("missing").to_str().expect("UTF-8 path"),
    ]);
    results.push((
        "run missing file".into(),
        problems(&out, missing, None, &["cannot read"]),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ));
    assert_none(&results);
}

#[test]
fn good_scenes_pass_check() {
    // `ok/base.ron` is the scene every bad one is derived from, so each bad one has one fault.
    for path in ["scenes/brazilian.ron", "tests/scenes/ok/base.ron"] {
        let out = check(path);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{path}: check failed: {stderr}");
        assert!(!stderr.contains("panicked"), "{path}: {stderr}");
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("dt critical"),
            "{path}: check printed no summary"
        );
    }
}

#[test]
fn resume_without_a_checkpoint_names_the_missing_file_once() {
    // A folder with the scene of a run but no checkpoint (the run had no --checkpoint-every),
    // and an empty folder: one line each, the OS error once.
    let with_scene = scratch("resume-no-checkpoint");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/ok/small_intact.ron"),
        with_scene.join("scene.ron"),
    )
    .expect("scene copied");
    let empty = scratch("resume-empty");
    let mut results = Vec::new();
    for (dir, file) in [(&with_scene, "checkpoint.bin"), (&empty, "scene.ron")] {
        let dir = dir.to_str().expect("UTF-8 path");
        let out = perigrain(&["run", "--resume", dir, "--quiet"]);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let mut p = problems(&out, dir, None, &[file, "no such file"]);
        let os_errors = stderr.to_lowercase().matches("no such file").count();
        if os_errors != 1 {
            p.push(format!(
                "the OS error appears {os_errors} times, expected once"
            ));
        }
        results.push((format!("resume {file} missing"), p, stderr));
    }
    assert_none(&results);
}
