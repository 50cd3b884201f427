//! The defect length laws (docs/MODEL.md §2): `Normal` draws what it drew before the other laws
//! existed, bit for bit; each law's draws follow it (moments, quantiles, and for the power law a
//! Kolmogorov–Smirnov test of its CDF); every law's lengths scale with `D0/D`; the forms a scene
//! or a study may write read as they should.
//!
//! Tolerances: the statistical checks draw `N` values from a fixed seed, so they are
//! deterministic, but each limit is set at 5 standard errors of its statistic for `N` draws of a
//! correct sampler (a false failure about once in 1.7 million seeds): the mean within
//! `5·σ/√N`, the variance within `5·sqrt((μ4 − σ⁴)/N)`, a `p`-quantile within
//! `5·sqrt(p(1 − p)/N)/f(q_p)` (`f` the density at the quantile). The KS limit is the 0.1% critical
//! value `1.949/√N`.

use perigrain::checkpoint::scene_text;
use perigrain::discretize::sample_defects;
use perigrain::scene::{self, Defects, LengthLaw, Scene};
use perigrain::study::Study;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn fnv(h: &mut u64, bits: u64) {
    for b in bits.to_le_bytes() {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x0100_0000_01b3);
    }
}

/// A small disk with the reference population but `length` as its length law.
fn scene_with(length: &str, d_over_d0: &str, count_at_d0: &str, seed: u64) -> Scene {
    let text = format!(
        "Scene(version: 3, seed: {seed}, body: Disk(diameter: 0.01, nodes_per_diameter: 32), \
         material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9)), \
         defects: Random(d_over_d0: {d_over_d0}, count_at_d0: {count_at_d0}, \
         length_over_d0: {length}, modulus_ratio: (mean: 0.2, std: 0.005)), \
         loading: Brazilian(plate_speed: 2.0))"
    );
    scene::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// FNV-1a of every coordinate and modulus ratio of the populations of 20 seeds at D/D0 = 0.2,
/// 1 and 4, and their number.
fn population_hash(length: &str) -> (u64, usize) {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut n = 0;
    for d_over_d0 in ["0.2", "1.0", "4.0"] {
        for seed in 0..20u64 {
            let s = scene_with(length, d_over_d0, "100.0", seed);
            for seg in sample_defects(&s.defects, 0.01, s.seed) {
                for v in [seg.a.x, seg.a.y, seg.b.x, seg.b.y, seg.modulus_ratio] {
                    fnv(&mut h, v.to_bits());
                }
                n += 1;
            }
        }
    }
    (h, n)
}

#[test]
fn the_normal_law_draws_what_it_drew_before_the_other_laws() {
    // Pinned with the engine of 2026-12-17 before the length laws (when `length_over_d0` was a
    // plain normal law): the reference population, one with std 0 (no draw), and one truncated
    // at one standard deviation (a sixth of the draws redrawn).
    let reference = (0x4f5d_b731_afdb_3431, 33788);
    for form in [
        "(mean: 0.035, std: 0.005)",
        "Normal(mean: 0.035, std: 0.005)",
        "(0.035, 0.005)",
        "Normal(0.035, 0.005)",
    ] {
        assert_eq!(population_hash(form), reference, "{form}");
    }
    assert_eq!(
        population_hash("(mean: 0.035, std: 0.0)"),
        (0x3a67_6838_e1f8_a384, 33788)
    );
    assert_eq!(
        population_hash("(mean: 0.01, std: 0.01)"),
        (0x96ef_cad8_b5c7_db75, 33788)
    );
}

#[test]
fn a_normal_law_is_written_as_before() {
    // Study folders compare their study.ron: a normal law serializes as the struct it was,
    // `Normal(mean: .., std: ..)`, and reads back equal.
    let s = scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/brazilian.ron"
    )))
    .unwrap();
    let text = scene_text(&s);
    assert!(
        text.contains(
            "length_over_d0: Normal(\n            mean: 0.035,\n            std: 0.005,\n        ),"
        ),
        "{text}"
    );
    assert_eq!(scene::from_str(&text).unwrap(), s);
    for law in [
        LengthLaw::LogNormal {
            mean: 0.035,
            std: 0.01,
        },
        LengthLaw::PowerLaw {
            exponent: 2.5,
            min: 0.016,
            max: 0.2,
        },
    ] {
        let mut t = s.clone();
        if let Defects::Random { length_over_d0, .. } = &mut t.defects {
            *length_over_d0 = law;
        }
        let text = scene_text(&t);
        assert!(text.contains(&format!("length_over_d0: {}(", law.name())));
        assert_eq!(scene::from_str(&text).unwrap(), t);
    }
}

fn law_of(s: &Scene) -> LengthLaw {
    match s.defects {
        Defects::Random { length_over_d0, .. } => length_over_d0,
        _ => unreachable!(),
    }
}

#[test]
fn every_form_reads_as_its_law() {
    let read = |form: &str| law_of(&scene_with(form, "1.0", "100.0", 1));
    let p = LengthLaw::PowerLaw {
        exponent: 3.0,
        min: 0.02,
        max: 0.1,
    };
    assert_eq!(read("PowerLaw(exponent: 3.0, min: 0.02, max: 0.1)"), p);
    assert_eq!(read("PowerLaw(min: 0.02, max: 0.1, exponent: 3)"), p);
    assert_eq!(read("PowerLaw(3, 0.02, 0.1)"), p);
    assert_eq!(
        read("LogNormal(mean: 0.035, std: 0.005)"),
        LengthLaw::LogNormal {
            mean: 0.035,
            std: 0.005
        }
    );
    // A bare form is the normal law, never another.
    assert_eq!(
        read("(std: 0.005, mean: 0.035)"),
        LengthLaw::Normal {
            mean: 0.035,
            std: 0.005
        }
    );
    // The bits of the numbers are the literals' (RON's buffered numbers lose nothing).
    match read("(mean: 0.1, std: 0.3)") {
        LengthLaw::Normal { mean, std } => {
            assert_eq!(
                (mean.to_bits(), std.to_bits()),
                (0.1f64.to_bits(), 0.3f64.to_bits())
            );
        }
        l => panic!("{l:?}"),
    }
    let refused = |form: &str| {
        let text = format!(
            "Scene(version: 3, body: Disk(diameter: 0.01, nodes_per_diameter: 32), \
             material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9)), \
             defects: Random(d_over_d0: 1.0, count_at_d0: 1.0, length_over_d0: {form}, \
             modulus_ratio: (mean: 0.2, std: 0.005)), loading: Brazilian(plate_speed: 2.0))"
        );
        scene::from_str(&text).unwrap_err().to_string()
    };
    for (form, says) in [
        (
            "Normal(mean: 0.035, std: 0.005, mean: 0.03)",
            "duplicate field named `mean`",
        ),
        ("(mean: 0.035)", "missing field named `std` in `Normal`"),
        ("(mean: 0.035, sd: 0.005)", "field named `sd` in `Normal`"),
        (
            "LogNormal(0.035)",
            "`LogNormal` takes 2 values, named or in order",
        ),
        ("Normal", "expected a defect length law"),
        ("Weibull(mean: 1.0, std: 1.0)", "variant named `Weibull`"),
        ("(0.035, 0.005, 0.1)", "`Normal` takes 2 values"),
    ] {
        let m = refused(form);
        assert!(m.contains(says), "{form}: {m}");
    }
}

/// `n` draws of `law` from a fixed seed.
fn draws(law: &LengthLaw, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| law.sample(&mut rng)).collect()
}

/// Sample mean and variance.
fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0),
    )
}

fn sample_quantile(x: &[f64], p: f64) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * p).round() as usize]
}

/// The standard normal quantile at 0.5 and 0.9.
const Z90: f64 = 1.281_551_565_544_600_5;

/// Checks the mean, the variance and the 0.5 and 0.9 quantiles of `x` against a law with those
/// moments (`m4` its fourth central moment), quantiles and densities at them.
fn check_statistics(what: &str, x: &[f64], mean: f64, var: f64, m4: f64, q: [(f64, f64, f64); 2]) {
    let n = x.len() as f64;
    let (m, v) = mean_var(x);
    let tol_m = 5.0 * (var / n).sqrt();
    assert!(
        (m - mean).abs() < tol_m,
        "{what}: mean {m} against {mean} ± {tol_m}"
    );
    let tol_v = 5.0 * ((m4 - var * var) / n).sqrt();
    assert!(
        (v - var).abs() < tol_v,
        "{what}: variance {v} against {var} ± {tol_v}"
    );
    for (p, want, density) in q {
        let got = sample_quantile(x, p);
        let tol = 5.0 * (p * (1.0 - p) / n).sqrt() / density;
        assert!(
            (got - want).abs() < tol,
            "{what}: {p}-quantile {got} against {want} ± {tol}"
        );
    }
}

#[test]
fn normal_draws_follow_the_normal_law() {
    let (mu, sd) = (0.035, 0.005);
    let law = LengthLaw::Normal { mean: mu, std: sd };
    assert_eq!((law.mean(), law.std()), (mu, sd));
    let x = draws(&law, 200_000, 11);
    let f = |z: f64| (-0.5 * z * z).exp() / (sd * (2.0 * std::f64::consts::PI).sqrt());
    check_statistics(
        "Normal",
        &x,
        mu,
        sd * sd,
        3.0 * sd.powi(4),
        [(0.5, mu, f(0.0)), (0.9, mu + Z90 * sd, f(Z90))],
    );
    // Truncated to positive values.
    let wide = draws(
        &LengthLaw::Normal {
            mean: 0.01,
            std: 0.01,
        },
        20_000,
        12,
    );
    assert!(wide.iter().all(|&v| v > 0.0));
}

#[test]
fn log_normal_draws_have_the_given_mean_and_std() {
    for (mu, sd) in [(0.035, 0.005), (0.035, 0.035)] {
        let law = LengthLaw::LogNormal { mean: mu, std: sd };
        assert_eq!((law.mean(), law.std()), (mu, sd));
        let s2 = (1.0 + (sd / mu).powi(2)).ln();
        let (s, m_ln) = (s2.sqrt(), mu.ln() - 0.5 * s2);
        // Fourth central moment: σ⁴ (e^{4s²} + 2e^{3s²} + 3e^{2s²} − 3).
        let var = sd * sd;
        let m4 =
            var * var * ((4.0 * s2).exp() + 2.0 * (3.0 * s2).exp() + 3.0 * (2.0 * s2).exp() - 3.0);
        let q = |z: f64| (m_ln + s * z).exp();
        let f = |z: f64| (-0.5 * z * z).exp() / (q(z) * s * (2.0 * std::f64::consts::PI).sqrt());
        let x = draws(&law, 200_000, 21);
        assert!(x.iter().all(|&v| v > 0.0));
        check_statistics(
            &format!("LogNormal({mu}, {sd})"),
            &x,
            mu,
            var,
            m4,
            [(0.5, q(0.0), f(0.0)), (0.9, q(Z90), f(Z90))],
        );
        // The median is mean/sqrt(1 + cv²), below the mean.
        assert!((q(0.0) - mu / (1.0 + (sd / mu).powi(2)).sqrt()).abs() < 1e-15);
    }
    let fixed = LengthLaw::LogNormal {
        mean: 0.035,
        std: 0.0,
    };
    assert!(draws(&fixed, 10, 1).iter().all(|&v| v == 0.035));
}

/// The textbook forms of the truncated power law, to check the library's stable ones against:
/// quantile `(min^b + u(max^b − min^b))^(1/b)` with `b = 1 − a` (`min(max/min)^u` at `a = 1`), and
/// `E[ℓ^k] = (1 − a)/(k + 1 − a) · (max^(k+1−a) − min^(k+1−a))/(max^(1−a) − min^(1−a))`.
fn textbook_quantile(a: f64, min: f64, max: f64, u: f64) -> f64 {
    let b = 1.0 - a;
    if b == 0.0 {
        min * (max / min).powf(u)
    } else {
        (min.powf(b) + u * (max.powf(b) - min.powf(b))).powf(1.0 / b)
    }
}

fn textbook_moment(a: f64, min: f64, max: f64, k: f64) -> f64 {
    let int = |c: f64| {
        if c == 0.0 {
            (max / min).ln()
        } else {
            (max.powf(c) - min.powf(c)) / c
        }
    };
    int(k + 1.0 - a) / int(1.0 - a)
}

const POWER_LAWS: [(f64, f64, f64); 6] = [
    (0.0, 0.01, 0.1),
    (1.0, 0.01, 0.2),
    (2.0, 0.01, 0.2),
    (2.5, 0.0158805, 0.2),
    (3.0, 0.019178082, 0.2),
    (6.0, 0.005, 0.5),
];

#[test]
fn power_law_formulas_agree_with_the_textbook_ones() {
    for (a, min, max) in POWER_LAWS {
        let law = LengthLaw::PowerLaw {
            exponent: a,
            min,
            max,
        };
        for k in 1..=4 {
            let (got, want) = (
                law.power_moment(k),
                textbook_moment(a, min, max, f64::from(k)),
            );
            assert!(
                (got / want - 1.0).abs() < 1e-10,
                "a = {a}, k = {k}: {got} {want}"
            );
        }
        for i in 0..=100 {
            let u = f64::from(i) / 100.0;
            let (q, want) = (law.power_quantile(u), textbook_quantile(a, min, max, u));
            assert!(
                (q / want - 1.0).abs() < 1e-12,
                "a = {a}, u = {u}: {q} {want}"
            );
            assert!((law.power_cdf(q) - u).abs() < 1e-12, "a = {a}, u = {u}");
            assert!((min..=max).contains(&q));
        }
        assert_eq!(
            (law.power_quantile(0.0), law.power_quantile(1.0)),
            (min, max)
        );
    }
    // Exponent 1 is no special case: the laws either side of it meet it.
    let at = |a: f64| LengthLaw::PowerLaw {
        exponent: a,
        min: 0.01,
        max: 0.2,
    };
    for a in [1.0 - 1e-9, 1.0 + 1e-9] {
        assert!((at(a).power_quantile(0.3) / at(1.0).power_quantile(0.3) - 1.0).abs() < 1e-8);
        assert!((at(a).mean() / at(1.0).mean() - 1.0).abs() < 1e-8);
    }
    // Closed forms: a = 1, mean (max − min)/ln(max/min); a = 3, the harmonic mean of min and max.
    assert!((at(1.0).mean() - 0.19 / 20f64.ln()).abs() < 1e-15);
    assert!((at(3.0).mean() - 2.0 * 0.01 * 0.2 / 0.21).abs() < 1e-15);
}

#[test]
fn power_law_draws_stay_in_bounds_and_follow_the_cdf() {
    for (a, min, max) in POWER_LAWS {
        let law = LengthLaw::PowerLaw {
            exponent: a,
            min,
            max,
        };
        let n = 200_000;
        let x = draws(&law, n, 31);
        assert!(x.iter().all(|v| (min..=max).contains(v)), "a = {a}");
        // Kolmogorov–Smirnov against the CDF (an independent formula from the quantile the draws
        // map through): D_n = max |F_n − F| below the 0.1% critical value 1.949/√n.
        let mut s = x.clone();
        s.sort_by(f64::total_cmp);
        let d = s
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let f = law.power_cdf(v);
                (f - i as f64 / n as f64)
                    .abs()
                    .max(((i + 1) as f64 / n as f64 - f).abs())
            })
            .fold(0.0, f64::max);
        let limit = 1.949 / (n as f64).sqrt();
        assert!(d < limit, "a = {a}: KS distance {d} above {limit}");
        // Moments and quantiles, from the textbook forms.
        let m = textbook_moment(a, min, max, 1.0);
        let raw = |k: f64| textbook_moment(a, min, max, k);
        let var = raw(2.0) - m * m;
        let m4 = raw(4.0) - 4.0 * m * raw(3.0) + 6.0 * m * m * raw(2.0) - 3.0 * m.powi(4);
        let z = if a == 1.0 {
            (max / min).ln()
        } else {
            (max.powf(1.0 - a) - min.powf(1.0 - a)) / (1.0 - a)
        };
        let q = |p: f64| {
            let v = textbook_quantile(a, min, max, p);
            (p, v, v.powf(-a) / z)
        };
        check_statistics(&format!("PowerLaw({a})"), &x, m, var, m4, [q(0.5), q(0.9)]);
        assert!(
            (law.mean() / m - 1.0).abs() < 1e-10 && (law.std() / var.sqrt() - 1.0).abs() < 1e-8
        );
    }
}

#[test]
fn a_power_law_can_be_given_a_normal_laws_mean() {
    // The planned comparison (scenes/convergence/defect_laws_256.ron): exponent 3 up to 0.2 D0 at
    // the reference mean 0.035 D0 has min = 0.035·0.2/(2·0.2 − 0.035) = 7/365 D0.
    let law = LengthLaw::power_law_with_mean(3.0, 0.2, 0.035).unwrap();
    let LengthLaw::PowerLaw { exponent, min, max } = law else {
        unreachable!()
    };
    assert_eq!((exponent, max), (3.0, 0.2));
    assert!((min - 7.0 / 365.0).abs() < 1e-15, "{min}");
    assert!((law.mean() - 0.035).abs() < 1e-15);
    assert!((law.std() - 0.022_707_933).abs() < 1e-8, "{}", law.std());
    for (a, max) in [(0.5, 0.1), (1.0, 0.2), (2.0, 0.5), (2.5, 0.2), (6.0, 1.0)] {
        let l = LengthLaw::power_law_with_mean(a, max, 0.035).unwrap();
        assert!((l.mean() / 0.035 - 1.0).abs() < 1e-12, "a = {a}: {l:?}");
    }
    // Below 1 the mean cannot fall under max·(1 − a)/(2 − a): 0.1/3 at a = 0.5.
    assert!(LengthLaw::power_law_with_mean(0.5, 0.1, 0.03).is_err());
    assert!(LengthLaw::power_law_with_mean(3.0, 0.03, 0.035).is_err());
    // The study file's law is this one, to the digits it writes.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/convergence/defect_laws_256.ron"
    ))
    .unwrap();
    assert!(text.contains("PowerLaw(exponent: 3.0, min: 0.019178082, max: 0.2)"));
}

#[test]
fn every_law_is_scaled_by_d0_over_d() {
    // D/D0 = 1 with 100 defects at D0 against D/D0 = 2 with 25: the same Poisson mean, hence the
    // same count, centres and orientations from the same seed; each length is the same draw over
    // D/D0, so exactly half (a division by 2 is exact), up to the rounding of the ends
    // `centre ± half` the segment keeps (centres are up to 25 lengths from the origin).
    for form in [
        "(mean: 0.035, std: 0.005)",
        "LogNormal(mean: 0.035, std: 0.01)",
        "PowerLaw(exponent: 2.5, min: 0.016, max: 0.2)",
    ] {
        for seed in 0..5 {
            let a = scene_with(form, "1.0", "100.0", seed);
            let b = scene_with(form, "2.0", "25.0", seed);
            let (sa, sb) = (
                sample_defects(&a.defects, 0.01, seed),
                sample_defects(&b.defects, 0.01, seed),
            );
            assert_eq!(sa.len(), sb.len());
            assert!(!sa.is_empty());
            for (p, q) in sa.iter().zip(&sb) {
                assert!(((p.a + p.b) - (q.a + q.b)).length() < 1e-17, "{form}");
                let (lp, lq) = ((p.b - p.a).length(), (q.b - q.a).length());
                assert!((lp - 2.0 * lq).abs() <= 1e-13 * lp, "{form}: {lp} {lq}");
            }
        }
        // In units of the diameter the lengths follow the law over D/D0: at D/D0 = 4 the mean
        // length of a large population is the law's mean / 4 (D = 10 mm).
        let s = scene_with(form, "4.0", "1000.0", 3);
        let law = law_of(&s);
        let l: Vec<f64> = sample_defects(&s.defects, 0.01, 3)
            .iter()
            .map(|g| (g.b - g.a).length() / 0.01)
            .collect();
        let (m, _) = mean_var(&l);
        let tol = 5.0 * law.std() / 4.0 / (l.len() as f64).sqrt();
        assert!((m - law.mean() / 4.0).abs() < tol, "{form}: {m}");
    }
}

#[test]
fn a_study_sweeps_over_length_laws() {
    let text = r#"Study(version: 1, name: "laws",
        base: Inline(Scene(version: 3, name: "b", seed: 3,
            body: Disk(diameter: 0.01, nodes_per_diameter: 24),
            material: (youngs_modulus: 70e9, density: 2500.0, fracture: Energy(5.9)),
            defects: Random(d_over_d0: 1.0, count_at_d0: 100.0,
                length_over_d0: (mean: 0.035, std: 0.005), modulus_ratio: (mean: 0.2, std: 0.005)),
            loading: Brazilian(plate_speed: 2.0))),
        samples: 2,
        sweep: [DOverD0([1.0, 4.0]), DefectLength([(mean: 0.035, std: 0.005), Normal(0.03, 0.004),
            LogNormal(mean: 0.035, std: 0.005), PowerLaw(exponent: 3.0, min: 0.019178082, max: 0.2)])])"#;
    let study = Study::from_str(text, |_| unreachable!("inline base")).unwrap();
    let plan = study.plan().unwrap();
    assert_eq!(plan.points.len(), 8);
    let labels: Vec<&str> = plan.points[..4].iter().map(|p| p.label.as_str()).collect();
    assert_eq!(
        labels,
        [
            "D/D0=1 length=N(0.035,0.005)",
            "D/D0=1 length=N(0.03,0.004)",
            "D/D0=1 length=LogN(0.035,0.005)",
            "D/D0=1 length=PowerLaw(3,0.019178082,0.2)",
        ]
    );
    assert_eq!(plan.points[7].series, "length=PowerLaw(3,0.019178082,0.2)");
    assert!(matches!(
        law_of(&plan.points[6].scene),
        LengthLaw::LogNormal { .. }
    ));
    // The axis value plotted is the law's mean length.
    assert!((plan.points[3].values[1].as_f64() - 0.035).abs() < 1e-9);
    // One defect-free reference for all, and the same seeds across laws at a size.
    assert_eq!(plan.references.len(), 1);
    let key = |point| perigrain::study::TestKey::Sample { point, sample: 1 };
    assert_eq!(plan.seed(key(0)), plan.seed(key(3)));
    // The study written into a folder reads back as the same study.
    let written = perigrain::study::runner::study_text(&plan.study);
    assert!(written.contains("PowerLaw(\n"), "{written}");
    let again = Study::from_str(&written, |_| unreachable!("inline base")).unwrap();
    assert_eq!(again, study);
}
