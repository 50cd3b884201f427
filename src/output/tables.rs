//! `force.csv` and `nodes.csv`.

use std::path::Path;

use crate::analysis::TestResults;
use crate::components::Nodes;
use crate::loading::history::LoadingHistory;
use crate::resources::ForceSample;

fn csv_err(e: csv::Error) -> std::io::Error {
    std::io::Error::other(e)
}

/// The loading's `force.csv` columns ([`crate::loading::LoadingSpec::force_columns`]): a prefix
/// of `step,time,displacement,force,reaction,tangential,tangential_abs` (forces in N per m of
/// thickness; the tangential ones a measured plate's friction, net and summed in magnitude).
///
/// # Errors
/// I/O errors.
pub fn write_force_csv(
    path: &Path,
    columns: &[&str],
    samples: &[ForceSample],
) -> std::io::Result<()> {
    super::write_atomic(path, |w| {
        let mut c = csv::Writer::from_writer(w);
        c.write_record(columns).map_err(csv_err)?;
        for s in samples {
            let all = [
                s.step.to_string(),
                s.time.to_string(),
                s.displacement.to_string(),
                s.force.to_string(),
                s.reaction.to_string(),
                s.tangential.to_string(),
                s.tangential_abs.to_string(),
            ];
            c.write_record(&all[..columns.len()]).map_err(csv_err)?;
        }
        c.flush()
    })
}

/// One row per node: `x,y,ux,uy,damage,fragment,sxx,syy,sxy` (reference position, displacement,
/// damage, fragment label or -1, virial stress).
///
/// # Errors
/// I/O errors.
pub fn write_nodes_csv(path: &Path, nodes: &Nodes, r: &TestResults) -> std::io::Result<()> {
    super::write_atomic(path, |w| {
        let mut c = csv::Writer::from_writer(w);
        c.write_record([
            "x", "y", "ux", "uy", "damage", "fragment", "sxx", "syy", "sxy",
        ])
        .map_err(csv_err)?;
        for i in 0..nodes.len() {
            let (x, u, s) = (
                nodes.ref_pos[i],
                nodes.pos[i] - nodes.ref_pos[i],
                r.stress[i],
            );
            c.write_record(&[
                x.x.to_string(),
                x.y.to_string(),
                u.x.to_string(),
                u.y.to_string(),
                r.damage[i].to_string(),
                r.fragments.label[i].to_string(),
                s[0].to_string(),
                s[1].to_string(),
                s[2].to_string(),
            ])
            .map_err(csv_err)?;
        }
        c.flush()
    })
}

/// A loading's own history table, its columns as named.
///
/// # Errors
/// I/O errors.
pub fn write_history_csv(path: &Path, history: &LoadingHistory) -> std::io::Result<()> {
    super::write_atomic(path, |w| {
        let mut c = csv::Writer::from_writer(w);
        c.write_record(history.columns).map_err(csv_err)?;
        for row in &history.rows {
            c.write_record(row.iter().map(f64::to_string))
                .map_err(csv_err)?;
        }
        c.flush()
    })
}
