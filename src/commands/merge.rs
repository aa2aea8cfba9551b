//! `occupant merge`: the folders of a sharded sweep joined into the
//! unsharded sweep's folder ([`crate::sweep::merge`]), its report rendered
//! by [`crate::report::sweep`].

use crate::compare::outcome::Status;
use crate::sweep::SweepError;
use std::path::{Path, PathBuf};

/// `occupant merge`: merges the shards' folders `parts` into
/// `out/<name>/` and prints the counts. Passes when every run is ok.
pub fn execute(parts: &[PathBuf], out: &Path) -> Result<Status, SweepError> {
    let outcome = crate::sweep::merge::merge_with_report(parts, out, &crate::report::sweep::write)?;
    print!(
        "{}",
        crate::report::sweep::printed(&outcome.summary, &outcome.folder, &[])
    );
    Ok(Status::from_pass(outcome.all_ok()))
}
