//! `shockjet` with no arguments: the embedded default case
//! (`cases/default.toml`) run twice on the same packing and shock, with the
//! paper's force (cusp) loading and with the coupled gas, into
//! `out/default/force` and `out/default/coupled`, then compared
//! (`shockjet compare`): the table, the verdict on the paper's claim and
//! `compare.json` + plots in `out/default`.

use std::path::PathBuf;

use crate::case::{Case, DEFAULT_CASE};
use crate::run::{run_case, RunOptions};

pub fn run() -> crate::Result<()> {
    let base = PathBuf::from("out").join("default");
    let mut dirs = Vec::new();
    for mode in ["force", "coupled"] {
        let case = Case::from_toml_str(
            DEFAULT_CASE,
            "embedded default case (cases/default.toml)",
            &[format!("loading.mode=\"{mode}\"")],
        )?;
        eprintln!(
            "shockjet: running the embedded default case '{}' with loading.mode = \"{mode}\" \
             (see cases/default.toml; `shockjet --help` lists the commands)",
            case.name
        );
        let out = base.join(mode);
        let report = run_case(&case, &RunOptions::new(out.clone(), true))?;
        report.interrupted_error()?;
        eprintln!(
            "{mode}: {} in {:.1} s, outputs in {}",
            report.summary.status,
            report.summary.wall_time_s,
            out.display()
        );
        dirs.push(out);
    }
    super::compare::run(&super::compare::CompareArgs {
        run_a: dirs[0].clone(),
        run_b: dirs[1].clone(),
        out: Some(base),
        allow_different_packing: false,
        no_plots: false,
    })
}
