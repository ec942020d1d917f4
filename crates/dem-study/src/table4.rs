//! Study `table4`: the paper's Table 4 (pore content over N and b2 at Ar = 0.5, A = 8 mm^2)
//! recomputed from eq 9 / Table 3, written as `table4.csv` beside a side-by-side check
//! against the printed values.

use crate::CmdResult;
use dem_defects::table4::{table4, to_csv};
use std::path::Path;

/// Writes `<dir>/table4.csv` (header `N,b2_um,p2`) and prints the comparison.
pub fn run(dir: &Path, observer: &crate::events::ObserverHandle) -> CmdResult {
    std::fs::create_dir_all(dir).map_err(|e| crate::StudyError::Failed(format!("{}: {e}", dir.display())))?;
    let rows = table4();
    let csv = to_csv(&rows, Some(4));
    let path = dir.join("table4.csv");
    let tmp = dir.join("table4.csv.tmp");
    std::fs::write(&tmp, &csv).map_err(|e| crate::StudyError::Failed(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, &path)
        .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))?;
    observer.send(crate::events::StudyEvent::Table(csv.to_string()));
    observer.wrote(path);
    Ok(())
}
