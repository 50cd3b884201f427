//! The breakage threshold of a study along its first axis (an impact speed sweep, typically):
//! a test counts as broken when it left two fragments or more at the scene's damage threshold.
//! The threshold is bracketed by the largest value at which no test broke (below the first
//! value at which one did) and the smallest value from which every test broke.

use serde::Serialize;

use super::merge::Merged;
use super::table::TestRow;

/// Broken tests at one value of the first axis.
#[derive(Debug, Clone, Serialize)]
pub struct BrokenAt {
    /// The first axis's value.
    pub value: f64,
    /// Successful tests there.
    pub tests: usize,
    /// Of which broken (two fragments or more).
    pub broken: usize,
    /// The defect-free reference test there broke (`None` without one).
    pub reference_broken: Option<bool>,
}

/// The bracket of the breakage threshold.
#[derive(Debug, Clone, Serialize)]
pub struct BreakageBracket {
    /// The axis.
    pub axis: String,
    /// Per value of the first axis, ascending.
    pub by_value: Vec<BrokenAt>,
    /// Largest value below every broken test at which none broke (`None`: some broke at the
    /// smallest value).
    pub none_broken_up_to: Option<f64>,
    /// Smallest value from which every test broke (`None`: never all).
    pub all_broken_from: Option<f64>,
    /// The same two values for the defect-free reference tests.
    pub reference_bracket: [Option<f64>; 2],
}

fn broken(r: &TestRow) -> bool {
    r.fragment_count >= 2
}

/// The bracket along the first axis, or `None` without a sweep.
pub fn breakage_bracket(m: &Merged) -> Option<BreakageBracket> {
    let axis = m.plan.study.sweep.first()?;
    let mut by_value: Vec<BrokenAt> = Vec::new();
    for p in &m.plan.points {
        let value = p.values.first().map_or(0.0, |v| v.as_f64());
        let rows: Vec<&TestRow> = m
            .rows
            .iter()
            .filter(|r| r.point == p.index && r.ok())
            .collect();
        let reference = p.references.first().and_then(|&k| {
            m.references
                .iter()
                .find(|r| r.point == k && r.ok())
                .map(broken)
        });
        match by_value.iter_mut().find(|b| b.value == value) {
            Some(b) => {
                b.tests += rows.len();
                b.broken += rows.iter().filter(|r| broken(r)).count();
            }
            None => by_value.push(BrokenAt {
                value,
                tests: rows.len(),
                broken: rows.iter().filter(|r| broken(r)).count(),
                reference_broken: reference,
            }),
        }
    }
    by_value.sort_by(|a, b| a.value.total_cmp(&b.value));
    let bracket = |fraction: &dyn Fn(&BrokenAt) -> Option<f64>| {
        let first_broken = by_value
            .iter()
            .position(|b| fraction(b).is_some_and(|f| f > 0.0));
        let below = match first_broken {
            Some(0) => None,
            Some(k) => Some(by_value[k - 1].value),
            None => by_value.last().map(|b| b.value),
        };
        // From the last value at which something survived, upwards.
        let last_survivor = by_value
            .iter()
            .rposition(|b| fraction(b).is_some_and(|f| f < 1.0));
        let above = match last_survivor {
            Some(k) => by_value.get(k + 1).map(|b| b.value),
            None => by_value.first().map(|b| b.value),
        };
        [below, above]
    };
    let samples = bracket(&|b| (b.tests > 0).then(|| b.broken as f64 / b.tests as f64));
    let references = bracket(&|b| b.reference_broken.map(|x| f64::from(u8::from(x))));
    Some(BreakageBracket {
        axis: axis.name().to_string(),
        by_value,
        none_broken_up_to: samples[0],
        all_broken_from: samples[1],
        reference_bracket: references,
    })
}
