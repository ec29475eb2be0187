//! The results table: one row per member, its axis values, its status and
//! every summary.json field, plus quantities derived from the run's files;
//! written as JSON (`results.json`, the exact numbers) and CSV
//! (`results.csv`, for spreadsheets and pandas), both atomically.
//!
//! A shard writes `results-shard-I-of-N.json` (and `.csv`); `--collect`
//! merges the shards' tables into `results.json` after checking that they
//! come from one sweep (its fingerprint), that every shard is there and that
//! every member appears exactly once.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::spec::{Member, Sweep};
use crate::output::atomic::write_atomic;
use crate::output::summary::{read_json, write_json};
use crate::{Error, Result};

/// Columns that measure the machine rather than the physics (times, memory): they differ
/// between two runs of the same member, so equality checks of tables (a
/// sharded sweep against an unsharded one) leave them out.
pub const TIMING_COLUMNS: &[&str] = &[
    "member_wall_time_s",
    "wall_time_s",
    "dem_seconds",
    "gas_seconds",
    "transfer_seconds",
    "subcycle_seconds",
    "output_seconds",
    "peak_rss_mib",
];

/// A results table of a sweep or of one of its shards.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Table {
    pub sweep: String,
    /// [`Sweep::fingerprint`] of the sweep the rows belong to.
    pub fingerprint: String,
    /// Members in the whole sweep.
    pub members_total: usize,
    /// `[i, N]` for a shard's table (1-based i), absent for a whole sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<[usize; 2]>,
    /// The axes' keys, in order (also the first columns after `member`).
    pub axes: Vec<String>,
    /// One object per member, ordered by `index`.
    pub rows: Vec<Map<String, Value>>,
}

/// The file name of a table: `results` or `results-shard-I-of-N`, with
/// `ext` ("json" or "csv").
pub fn file_name(shard: Option<[usize; 2]>, ext: &str) -> String {
    match shard {
        None => format!("results.{ext}"),
        Some([i, n]) => format!("results-shard-{i}-of-{n}.{ext}"),
    }
}

/// The row of one member: index, name, folder (relative to the sweep's
/// output folder), axis values, status, error, then the summary's fields
/// flattened (nested objects as `a.b`), then `derived`.
pub fn member_row(
    member: &Member,
    record: &super::execute::MemberRecord,
    summary: Option<&Value>,
    derived: &Map<String, Value>,
) -> Map<String, Value> {
    let mut row = Map::new();
    row.insert("index".into(), Value::from(member.index));
    row.insert("member".into(), Value::from(member.name.clone()));
    row.insert(
        "dir".into(),
        Value::from(format!("members/{}", member.name)),
    );
    for (key, text) in &member.values {
        row.insert(key.clone(), toml_text_to_json(text));
    }
    row.insert("status".into(), Value::from(record.status.clone()));
    row.insert(
        "error".into(),
        record.error.clone().map(Value::from).unwrap_or(Value::Null),
    );
    row.insert(
        "member_wall_time_s".into(),
        record.wall_time_s.map(Value::from).unwrap_or(Value::Null),
    );
    if let Some(Value::Object(s)) = summary {
        flatten_into(&mut row, "", s);
    }
    for (k, v) in derived {
        row.entry(k.clone()).or_insert_with(|| v.clone());
    }
    row
}

/// An axis value written as TOML text (`1.3`, `"coupled"`) as JSON.
fn toml_text_to_json(text: &str) -> Value {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => t
            .remove("v")
            .map(|v| toml_value_to_json(&v))
            .unwrap_or_else(|| Value::from(text)),
        Err(_) => Value::from(text),
    }
}

/// A TOML scalar (an axis value) as JSON: integers stay integers.
pub fn toml_value_to_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::Integer(i) => Value::from(*i),
        toml::Value::Float(f) => Value::from(*f),
        toml::Value::Boolean(b) => Value::from(*b),
        toml::Value::String(s) => Value::from(s.clone()),
        other => Value::from(other.to_string()),
    }
}

/// Insert `object`'s fields into `row`, nested objects under `prefix.key`;
/// keys already in the row (the axes, the status) are kept.
fn flatten_into(row: &mut Map<String, Value>, prefix: &str, object: &Map<String, Value>) {
    for (k, v) in object {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Object(inner) => flatten_into(row, &key, inner),
            // The run's own `status` (completed/failed/interrupted) is the
            // member's status too; the member record already wrote it.
            _ if row.contains_key(&key) => {}
            _ => {
                row.insert(key, v.clone());
            }
        }
    }
}

impl Table {
    /// An empty table of `sweep` (or one of its shards).
    pub fn new(sweep: &Sweep, shard: Option<[usize; 2]>) -> Table {
        Table {
            sweep: sweep.name.clone(),
            fingerprint: sweep.fingerprint(),
            members_total: sweep.members().len(),
            shard,
            axes: sweep.axis_keys(),
            rows: Vec::new(),
        }
    }

    /// The columns: the fixed ones and the axes first, then every other key
    /// in the order of first appearance over the rows.
    pub fn columns(&self) -> Vec<String> {
        let mut cols: Vec<String> = ["index", "member", "dir"]
            .iter()
            .map(|s| s.to_string())
            .chain(self.axes.iter().cloned())
            .collect();
        for row in &self.rows {
            for k in row.keys() {
                if !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        }
        cols
    }

    /// The table as CSV: a header of the columns, one line per row; numbers
    /// as JSON writes them (shortest text that reads back the same f64),
    /// null as an empty field, arrays as their JSON text, quoted when needed.
    pub fn to_csv(&self) -> String {
        let cols = self.columns();
        let mut out = cols
            .iter()
            .map(|c| csv_field(c))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for row in &self.rows {
            let line: Vec<String> = cols
                .iter()
                .map(|c| match row.get(c) {
                    None | Some(Value::Null) => String::new(),
                    Some(Value::String(s)) => csv_field(s),
                    Some(v) => csv_field(&v.to_string()),
                })
                .collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }

    /// Write `DIR/results.json` and `.csv` (a shard's: `results-shard-I-of-N`)
    /// atomically; returns the JSON path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let json = dir.join(file_name(self.shard, "json"));
        write_json(&json, self)?;
        write_atomic(
            &dir.join(file_name(self.shard, "csv")),
            self.to_csv().as_bytes(),
        )?;
        Ok(json)
    }

    /// Write `DIR/<stem>.json` and `DIR/<stem>.csv` atomically.
    pub fn write_named(&self, dir: &Path, stem: &str) -> Result<()> {
        write_json(&dir.join(format!("{stem}.json")), self)?;
        write_atomic(&dir.join(format!("{stem}.csv")), self.to_csv().as_bytes())
    }

    /// The table without the columns in `drop` (for equality checks).
    pub fn without(&self, drop: &[&str]) -> Vec<Map<String, Value>> {
        self.rows
            .iter()
            .map(|r| {
                r.iter()
                    .filter(|(k, _)| !drop.contains(&k.as_str()))
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect()
            })
            .collect()
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Merge the shard tables found in `dirs` (`results-shard-*.json`) into one
/// table of the whole sweep; each row's `dir` is made to point at the
/// member's folder as seen from `out` (shards may have run into different
/// folders, e.g. on different machines with their outputs copied back).
pub fn collect(dirs: &[PathBuf], out: &Path) -> Result<Table> {
    let mut shards: Vec<(PathBuf, Table)> = Vec::new();
    for dir in dirs {
        let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("results-shard-") && n.ends_with(".json"))
            })
            .collect();
        names.sort();
        for path in names {
            let table: Table = read_json(&path)?;
            shards.push((dir.clone(), table));
        }
    }
    let Some((_, first)) = shards.first() else {
        return Err(Error::Invalid(format!(
            "--collect: no results-shard-*.json in {}; run `shockjet sweep SWEEP --shard i/N \
             --out DIR` first",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };
    let (fingerprint, total, axes, sweep) = (
        first.fingerprint.clone(),
        first.members_total,
        first.axes.clone(),
        first.sweep.clone(),
    );
    let n_shards = first.shard.map(|s| s[1]).unwrap_or(1);
    let mut seen_shards = vec![false; n_shards];
    let mut rows: Vec<Option<Map<String, Value>>> = vec![None; total];
    for (dir, t) in &shards {
        if t.fingerprint != fingerprint {
            return Err(Error::Invalid(format!(
                "--collect: {} holds a table of another sweep (fingerprint {} against {}): \
                 collect the shards of one sweep file",
                dir.display(),
                t.fingerprint,
                fingerprint
            )));
        }
        let Some([i, n]) = t.shard else {
            continue;
        };
        if n != n_shards {
            return Err(Error::Invalid(format!(
                "--collect: shard {i}/{n} in {} but another shard says /{n_shards}: use one N",
                dir.display()
            )));
        }
        seen_shards[i - 1] = true;
        for row in &t.rows {
            let index = row.get("index").and_then(Value::as_u64).unwrap_or(u64::MAX) as usize;
            if index >= total {
                return Err(Error::Invalid(format!(
                    "--collect: a row of shard {i}/{n} in {} has no valid index",
                    dir.display()
                )));
            }
            if rows[index].is_some() {
                return Err(Error::Invalid(format!(
                    "--collect: member {index} appears in two shard tables"
                )));
            }
            let mut row = row.clone();
            if let Some(rel) = row.get("dir").and_then(Value::as_str) {
                let member_dir = dir.join(rel);
                let shown = pathdiff(&member_dir, out);
                row.insert("dir".into(), Value::from(shown));
            }
            rows[index] = Some(row);
        }
    }
    let missing_shards: Vec<String> = seen_shards
        .iter()
        .enumerate()
        .filter(|(_, s)| !**s)
        .map(|(k, _)| format!("{}/{n_shards}", k + 1))
        .collect();
    if !missing_shards.is_empty() {
        return Err(Error::Invalid(format!(
            "--collect: shard table(s) {} not found; run them or give their folders",
            missing_shards.join(", ")
        )));
    }
    let missing: Vec<usize> = (0..total).filter(|&k| rows[k].is_none()).collect();
    if !missing.is_empty() {
        return Err(Error::Invalid(format!(
            "--collect: members {missing:?} are in no shard table"
        )));
    }
    Ok(Table {
        sweep,
        fingerprint,
        members_total: total,
        shard: None,
        axes,
        rows: rows.into_iter().map(|r| r.expect("checked")).collect(),
    })
}

/// `target` as a path relative to `base` when `target` is inside it, else
/// as given.
fn pathdiff(target: &Path, base: &Path) -> String {
    match target.strip_prefix(base) {
        Ok(rel) => rel.display().to_string(),
        Err(_) => target.display().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_what_needs_it_and_leaves_null_empty() {
        let mut row = Map::new();
        row.insert("index".into(), Value::from(0));
        row.insert("member".into(), Value::from("0000_a"));
        row.insert("dir".into(), Value::from("members/0000_a"));
        row.insert("x".into(), Value::from(1.25));
        row.insert("error".into(), Value::from("bad, \"very\""));
        row.insert("kink_tau".into(), Value::Null);
        let t = Table {
            sweep: "t".into(),
            fingerprint: "f".into(),
            members_total: 1,
            shard: None,
            axes: vec!["x".into()],
            rows: vec![row],
        };
        let csv = t.to_csv();
        assert_eq!(
            csv,
            "index,member,dir,x,error,kink_tau\n0,0000_a,members/0000_a,1.25,\"bad, \"\"very\"\"\",\n"
        );
    }

    #[test]
    fn flatten_keeps_axes_and_nests_with_dots() {
        let mut row = Map::new();
        row.insert("status".into(), Value::from("completed"));
        let s: Value =
            serde_json::json!({"status": "failed", "overpressure": {"kind": "step"}, "n_jet": 3});
        flatten_into(&mut row, "", s.as_object().unwrap());
        assert_eq!(row["status"], "completed");
        assert_eq!(row["overpressure.kind"], "step");
        assert_eq!(row["n_jet"], 3);
    }
}
