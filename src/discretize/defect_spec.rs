//! The scene's description of a defect population (what `scene` files hold under `defects`):
//! kept here, with the code that draws and applies it, so that discretizing needs nothing from
//! the scene module.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A normally distributed quantity, truncated to positive values by redrawing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normal {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (≥ 0).
    pub std: f64,
}

/// The defect population of the particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum Defects {
    /// A defect-free particle.
    #[default]
    None,
    /// The reference study's random population (docs/MODEL.md §2, §5), scaled with the particle size
    /// `D/D0`: the count in the circumscribing square is Poisson with mean `count_at_d0·(D/D0)²`,
    /// centres uniform in the square, orientations from an [`OrientationLaw`] (uniform by
    /// default), lengths drawn from a [`LengthLaw`] in units of `D0`
    /// (so `ℓ/D = (ℓ/D0)/(D/D0)`), modulus ratios `E_d/E` `Normal`.
    Random {
        /// Particle size relative to the reference size, `D/D0`.
        d_over_d0: f64,
        /// Mean defect count in the circumscribing square at `D = D0` (reference: 100).
        count_at_d0: f64,
        /// The law of the defect lengths in units of `D0` (reference: `Normal`, mean 0.035,
        /// std 0.005; a bare `(mean: .., std: ..)` is that law).
        length_over_d0: LengthLaw,
        /// Defect modulus ratio `E_d/E` (reference: mean 0.2, std 0.005): the mean in `[0, 1]`
        /// (0 with std 0: cracks), draws above 1 clamped to 1, since the time step's bound assumes
        /// defects only weaken bonds.
        modulus_ratio: Normal,
        /// The law of the defect orientations (default `Uniform`). Left out of the text while
        /// `Uniform`, so scenes and studies written before it serialize as they did (a study
        /// folder compares its `study.ron` line by line).
        #[serde(default, skip_serializing_if = "OrientationLaw::is_uniform")]
        orientation: OrientationLaw,
        /// Angle (degrees, counter-clockwise, within ±360) by which the drawn population is turned
        /// about the disk's centre, centres and orientations alike (default 0, left out of the
        /// text while 0): the same particle under a turned loading, what a study's `LoadingAngle`
        /// axis sets. Applied after every draw, so it changes no random number.
        #[serde(default, skip_serializing_if = "is_zero")]
        rotation: f64,
    },
    /// Explicit segments, in metres.
    List(Vec<DefectSpec>),
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The law of the defect orientations: the angle of a segment to the x axis of the plates'
/// frame (the plates press along y, so 90° is parallel to the loaded diameter), a line's angle,
/// defined modulo 180° (docs/MODEL.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub enum OrientationLaw {
    /// Uniform in `[0°, 180°)`: an isotropic population, the reference study's.
    #[default]
    Uniform,
    /// Normal about `mean` with standard deviation `spread`, taken modulo 180°: a wrapped
    /// normal, which folds back only the draws more than 90° from the mean (0.27% of them at a
    /// spread of 30°) and tends to `Uniform` as the spread grows. Drawn by inverse CDF from the
    /// uniform number `Uniform` turns into an angle, so one seed gives the same centres, lengths
    /// and moduli under either law.
    Aligned {
        /// Mean angle to the x axis (degrees, finite).
        mean: f64,
        /// Standard deviation (degrees, finite, ≥ 0; 0 puts every defect at `mean`).
        spread: f64,
    },
}

impl OrientationLaw {
    /// Whether this is the default law (what the text leaves out).
    pub fn is_uniform(&self) -> bool {
        *self == OrientationLaw::Uniform
    }

    /// A short label for reports: `Uniform`, `Aligned(mean,spread)`.
    pub fn label(&self) -> String {
        match *self {
            OrientationLaw::Uniform => "Uniform".into(),
            OrientationLaw::Aligned { mean, spread } => format!("Aligned({mean},{spread})"),
        }
    }
}

/// One straight defect segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectSpec {
    /// One end (m).
    pub a: (f64, f64),
    /// The other end (m).
    pub b: (f64, f64),
    /// `E_d/E` given to every bond that crosses it, in `[0, 1]`: 0 cuts those bonds (a crack);
    /// above 1 is refused, since the time step's bound assumes defects only weaken bonds.
    pub modulus_ratio: f64,
}

/// The law of the defect lengths, in units of `D0` (docs/MODEL.md §2). Written
/// `Normal(mean: .., std: ..)`, `LogNormal(mean: .., std: ..)` or
/// `PowerLaw(exponent: .., min: .., max: ..)`, or with the values in that order and no names
/// (`PowerLaw(3.0, 0.02, 0.1)`); a bare `(mean: .., std: ..)` (or `(mean, std)`) is the normal
/// law, what every scene wrote before the other laws existed, and it draws the same numbers.
/// Read through `LengthLawText`, which refuses unknown fields and laws itself (the
/// `deny_unknown_fields` mark is what `tests/unknown_fields.rs` walks the format's types by).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(try_from = "LengthLawText")]
pub enum LengthLaw {
    /// Normal `N(mean, std)`, truncated to positive lengths by redrawing (the reference study's).
    Normal {
        /// Mean (> 0).
        mean: f64,
        /// Standard deviation (≥ 0).
        std: f64,
    },
    /// Log-normal with the given mean and standard deviation of the length itself (not of its
    /// logarithm): `ln ℓ ~ N(μ, σ)` with `σ² = ln(1 + std²/mean²)`, `μ = ln(mean) − σ²/2`, so a
    /// log-normal and a normal of the same `(mean, std)` share both moments; the median is
    /// `mean/sqrt(1 + std²/mean²)`.
    LogNormal {
        /// Mean (> 0).
        mean: f64,
        /// Standard deviation (≥ 0).
        std: f64,
    },
    /// Truncated power law (Pareto): density `∝ ℓ^(−exponent)` on `[min, max]`, drawn by
    /// inverse CDF; `exponent: 1` is the log-uniform law, `0` the uniform one.
    PowerLaw {
        /// The exponent `a` of the density `ℓ^(−a)` (finite, ≥ 0).
        exponent: f64,
        /// Shortest length (> 0).
        min: f64,
        /// Longest length (> `min`).
        max: f64,
    },
}

/// The largest `max/min` of a power law: its moments stay finite in `f64` (`e^(3·ln 1e100)` is
/// about 1e300).
pub const MAX_POWER_LAW_RANGE: f64 = 1e100;

/// `expm1(x)/x`, 1 at 0: the integral of `e^(x t)` over `t ∈ [0, 1]`, without the cancellation
/// of `(e^x − 1)/x` near 0.
fn expm1_over(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { x.exp_m1() / x }
}

impl LengthLaw {
    /// The law's name as written in a scene.
    pub fn name(&self) -> &'static str {
        match self {
            LengthLaw::Normal { .. } => "Normal",
            LengthLaw::LogNormal { .. } => "LogNormal",
            LengthLaw::PowerLaw { .. } => "PowerLaw",
        }
    }

    /// The mean length. For `Normal` the mean parameter: the truncation at 0 moves the true mean
    /// by `std·φ(mean/std)/Φ(mean/std)`, under 1e-10 of it at the reference's `mean/std = 7`.
    pub fn mean(&self) -> f64 {
        match *self {
            LengthLaw::Normal { mean, .. } | LengthLaw::LogNormal { mean, .. } => mean,
            LengthLaw::PowerLaw { .. } => self.power_moment(1),
        }
    }

    /// The standard deviation of the length (for `Normal`, of the untruncated law, as
    /// [`LengthLaw::mean`]).
    pub fn std(&self) -> f64 {
        match *self {
            LengthLaw::Normal { std, .. } | LengthLaw::LogNormal { std, .. } => std,
            LengthLaw::PowerLaw { .. } => {
                let m = self.power_moment(1);
                (self.power_moment(2) - m * m).max(0.0).sqrt()
            }
        }
    }

    /// `E[ℓ^k]` of a power law: `min^k · φ((k + 1 − a)L) / φ((1 − a)L)` with `L = ln(max/min)`
    /// and `φ(x) = (e^x − 1)/x` (exact at `a = 1` and `a = 2`, where the usual closed forms
    /// divide by zero). NaN for the other laws.
    pub fn power_moment(&self, k: i32) -> f64 {
        match *self {
            LengthLaw::PowerLaw { exponent, min, max } => {
                let l = (max / min).ln();
                let k = f64::from(k);
                min.powf(k) * expm1_over((k + 1.0 - exponent) * l)
                    / expm1_over((1.0 - exponent) * l)
            }
            _ => f64::NAN,
        }
    }

    /// The power law's CDF at `x`, `P(ℓ ≤ x)`: `expm1(b·ln(x/min)) / expm1(b·L)` with
    /// `b = 1 − a`, `L = ln(max/min)` (`ln(x/min)/L` at `a = 1`). NaN for the other laws.
    pub fn power_cdf(&self, x: f64) -> f64 {
        match *self {
            LengthLaw::PowerLaw { exponent, min, max } => {
                if x <= min {
                    return 0.0;
                }
                if x >= max {
                    return 1.0;
                }
                let (b, l, t) = (1.0 - exponent, (max / min).ln(), (x / min).ln());
                (t * expm1_over(b * t) / (l * expm1_over(b * l))).clamp(0.0, 1.0)
            }
            _ => f64::NAN,
        }
    }

    /// The power law's quantile at `u ∈ [0, 1]`, the inverse of [`LengthLaw::power_cdf`]:
    /// `min · exp(ln(1 + u·expm1(b·L)) / b)` with `b = 1 − a` (`min · (max/min)^u` at `a = 1`),
    /// clamped to `[min, max]` against rounding (`max` at `u = 1`). What a draw maps a uniform
    /// number through. NaN for the other laws.
    pub fn power_quantile(&self, u: f64) -> f64 {
        match *self {
            LengthLaw::PowerLaw { exponent, min, max } => {
                if u >= 1.0 {
                    return max;
                }
                let (b, l) = (1.0 - exponent, (max / min).ln());
                // ln(1 + u·expm1(bL))/b → uL as b → 0, without dividing by a tiny b: the
                // argument is u·L·φ(bL), and ln1p(y)/b = (ln1p(y)/y)·(y/b).
                let y = u * b * l * expm1_over(b * l);
                let t = if y == 0.0 {
                    u * l
                } else {
                    y.ln_1p() / y * (u * l * expm1_over(b * l))
                };
                (min * t.exp()).clamp(min, max)
            }
            _ => f64::NAN,
        }
    }

    /// The power law of exponent `exponent` and longest length `max` whose mean is `mean`, its
    /// `min` found by bisection: the mean grows with `min` (to `max` as `min → max`); as `min → 0`
    /// it falls to 0 for `a ≥ 1` and to `max·(1 − a)/(2 − a)` for `a < 1`. For comparing the
    /// reference normal law with a power law of the same mean length (docs/MODEL.md §2).
    ///
    /// # Errors
    /// A message if no `min` in `[max/MAX_POWER_LAW_RANGE, max)` gives that mean, or the
    /// arguments are out of range.
    pub fn power_law_with_mean(exponent: f64, max: f64, mean: f64) -> Result<LengthLaw, String> {
        if !(exponent.is_finite() && exponent >= 0.0) {
            return Err(format!("expected a finite exponent ≥ 0, got {exponent}"));
        }
        if !(max.is_finite() && max > 0.0 && mean > 0.0 && mean < max) {
            return Err(format!(
                "expected 0 < mean < max, got mean {mean} and max {max}"
            ));
        }
        let law = |min: f64| LengthLaw::PowerLaw { exponent, min, max };
        // Bisect on ln(min): the mean is increasing in min.
        let (mut lo, mut hi) = ((max / MAX_POWER_LAW_RANGE).ln(), max.ln());
        if law(lo.exp()).mean() > mean {
            return Err(format!(
                "even min = {:.3e} gives a mean above {mean} at exponent {exponent} and max {max}",
                lo.exp()
            ));
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if law(mid.exp()).mean() < mean {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(law((0.5 * (lo + hi)).exp()))
    }

    /// A short label for reports: `N(mean,std)`, `LogN(mean,std)`, `PowerLaw(a,min,max)`.
    pub fn label(&self) -> String {
        match *self {
            LengthLaw::Normal { mean, std } => format!("N({mean},{std})"),
            LengthLaw::LogNormal { mean, std } => format!("LogN({mean},{std})"),
            LengthLaw::PowerLaw { exponent, min, max } => {
                format!("PowerLaw({exponent},{min},{max})")
            }
        }
    }
}

/// A length law as read: `Name(..)` (a one-entry map, the way serde's buffered content holds an
/// enum variant) or a bare `(..)`, each with named or positional values. Read through serde's
/// untagged buffering because RON keeps a variant's name only there; the conversion to
/// [`LengthLaw`] then checks the names and gives the messages.
#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "expected a defect length law: `(mean: .., std: ..)`, `Normal(mean: .., std: ..)`, `LogNormal(mean: .., std: ..)` or `PowerLaw(exponent: .., min: .., max: ..)`, with numbers"
)]
enum LengthLawText {
    Named(BTreeMap<String, LawValues>),
    Bare(LawValues),
}

/// The values of a law, named (`mean: 0.035`) or in order (`0.035`).
struct LawValues(Vec<(Option<String>, f64)>);

impl<'de> Deserialize<'de> for LawValues {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = LawValues;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("the values of a length law")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> Result<LawValues, A::Error> {
                let mut v = Vec::new();
                while let Some((k, x)) = m.next_entry::<String, f64>()? {
                    v.push((Some(k), x));
                }
                Ok(LawValues(v))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut s: A,
            ) -> Result<LawValues, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = s.next_element::<f64>()? {
                    v.push((None, x));
                }
                Ok(LawValues(v))
            }
        }
        d.deserialize_any(Visit)
    }
}

/// The laws' names, as written.
const LAW_NAMES: [&str; 3] = ["Normal", "LogNormal", "PowerLaw"];

impl TryFrom<LengthLawText> for LengthLaw {
    type Error = String;

    fn try_from(text: LengthLawText) -> Result<LengthLaw, String> {
        let (name, LawValues(values)) = match text {
            LengthLawText::Named(map) if map.len() == 1 => {
                map.into_iter().next().expect("one entry")
            }
            LengthLawText::Named(_) => return Err("expected one defect length law".into()),
            // `Name(v)`: RON hands a one-value variant over as a one-entry map, `{Name: v}`.
            LengthLawText::Bare(LawValues(values))
                if values.len() == 1
                    && values[0]
                        .0
                        .as_deref()
                        .is_some_and(|k| LAW_NAMES.contains(&k)) =>
            {
                let (k, v) = values[0].clone();
                (k.expect("named"), LawValues(vec![(None, v)]))
            }
            LengthLawText::Bare(values) => ("Normal".to_string(), values),
        };
        let fields: &[&str] = match name.as_str() {
            "Normal" | "LogNormal" => &["mean", "std"],
            "PowerLaw" => &["exponent", "min", "max"],
            other => {
                return Err(format!(
                    "Unexpected variant named `{other}` in defect length law, expected `Normal`, `LogNormal` or `PowerLaw`"
                ));
            }
        };
        let list = fields
            .iter()
            .map(|f| format!("`{f}`"))
            .collect::<Vec<_>>()
            .join(", ");
        let mut got = vec![None; fields.len()];
        if values.iter().all(|(k, _)| k.is_none()) {
            if values.len() != fields.len() {
                return Err(format!(
                    "`{name}` takes {} values, named or in order ({list}), got {}",
                    fields.len(),
                    values.len()
                ));
            }
            got = values.iter().map(|&(_, x)| Some(x)).collect();
        } else {
            for (k, x) in values {
                let k = k.unwrap_or_default();
                let Some(i) = fields.iter().position(|f| *f == k) else {
                    return Err(format!(
                        "Unexpected field named `{k}` in `{name}` (a defect length law), expected {list}"
                    ));
                };
                if got[i].replace(x).is_some() {
                    return Err(format!(
                        "Unexpected duplicate field named `{k}` in `{name}`"
                    ));
                }
            }
        }
        if let Some(i) = got.iter().position(Option::is_none) {
            return Err(format!(
                "Unexpected missing field named `{}` in `{name}` (a defect length law, fields {list})",
                fields[i]
            ));
        }
        let v: Vec<f64> = got.into_iter().map(|x| x.expect("checked")).collect();
        Ok(match name.as_str() {
            "Normal" => LengthLaw::Normal {
                mean: v[0],
                std: v[1],
            },
            "LogNormal" => LengthLaw::LogNormal {
                mean: v[0],
                std: v[1],
            },
            _ => LengthLaw::PowerLaw {
                exponent: v[0],
                min: v[1],
                max: v[2],
            },
        })
    }
}
