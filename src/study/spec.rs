//! Sweep files: a base case, fixed overrides and axes, expanded into members.
//!
//! ```toml
//! name = "ci-tiny-mach"
//! base = "../ci-tiny.toml"          # relative to this file
//! combine = "product"               # or "zip" (all axes of one length)
//! replicate = "packing.seed"        # the axis whose values are replicates
//! set = ["time.end_tau=4"]          # overrides every member gets
//!
//! [[axis]]
//! key = "inflow.mach"               # any case key by its dotted path
//! # values omitted: the incident Mach list 1.07 … 1.48
//!
//! [[axis]]
//! key = "packing.seed"
//! values = [7, 8]
//!
//! [compare]                         # optional: pairs against a baseline
//! key = "loading.mode"
//! baseline = "force"
//! ```
//!
//! A member is one point of the axes: the base case with the fixed
//! overrides, then one `key=value` per axis (the same `--set` mechanism as
//! `shockjet run`, so every key is typed and range-checked as in a case
//! file). Members are numbered in a fixed order (product: the last axis
//! varies fastest), which shards and the results table rely on.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::case::Case;
use crate::output::fingerprint::fnv1a;
use crate::{Error, Result};

/// The incident Mach numbers of the reference study's sweep, used when an
/// `inflow.mach` axis gives no values.
pub const DEFAULT_MACH: [f64; 6] = [1.07, 1.14, 1.22, 1.30, 1.39, 1.48];

/// How the axes combine into members.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Every combination (the last axis varies fastest).
    Product,
    /// The i-th value of every axis together; all axes of one length.
    Zip,
}

/// One axis: a case key and its values (TOML literals: numbers, strings,
/// booleans).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    pub key: String,
    #[serde(default)]
    pub values: Vec<toml::Value>,
}

/// Pairs every member with the member that differs only in `key`, where
/// `key` has the value `baseline` (e.g. each coupled run with the force run
/// of the same Mach number and seed): `shockjet compare` of each pair.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparePairs {
    pub key: String,
    pub baseline: toml::Value,
}

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: String,
    base: PathBuf,
    #[serde(default = "default_combine")]
    combine: Combine,
    #[serde(default)]
    replicate: Option<String>,
    #[serde(default)]
    set: Vec<String>,
    #[serde(default)]
    axis: Vec<Axis>,
    #[serde(default)]
    compare: Option<ComparePairs>,
}

fn default_combine() -> Combine {
    Combine::Product
}

/// A parsed, checked sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    /// The base case file (resolved against the sweep file's folder).
    pub base: PathBuf,
    /// The base case's text: members are built from it, and its hash
    /// identifies the sweep (see [`Sweep::fingerprint`]).
    pub base_text: String,
    pub combine: Combine,
    /// The replicate axis (confidence intervals are taken over its values).
    pub replicate: Option<String>,
    pub set: Vec<String>,
    pub axes: Vec<Axis>,
    pub compare: Option<ComparePairs>,
    /// The sweep file's own text (copied into the output folder).
    pub text: String,
}

/// One member: its number, name, axis values and the overrides that make it.
#[derive(Debug, Clone)]
pub struct Member {
    /// 0-based position in the sweep's fixed order.
    pub index: usize,
    /// Folder name under `members/`: the index and the axis values.
    pub name: String,
    /// (axis key, value as TOML text), in axis order.
    pub values: Vec<(String, String)>,
    /// Every override: the sweep's `set`, then one per axis.
    pub overrides: Vec<String>,
}

impl Sweep {
    /// Read and check a sweep file; its `base` is resolved against the
    /// file's folder. Every member's case is parsed, so that a bad key or
    /// value fails before anything runs.
    pub fn from_path(path: &Path) -> Result<Sweep> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Sweep::from_text(text, &path.display().to_string(), |base| {
            match path.parent() {
                Some(dir) if base.is_relative() => dir.join(base),
                _ => base.to_path_buf(),
            }
        })
    }

    /// The sweep a sweep command saved in its output folder (`sweep.toml`
    /// with the base case as run, `base.toml`), for `--collect`.
    pub fn from_saved(dir: &Path) -> Result<Sweep> {
        let path = dir.join("sweep.toml");
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        Sweep::from_text(text, &path.display().to_string(), |_| dir.join("base.toml"))
    }

    /// Parse and check a sweep file's text; `resolve_base` turns its `base`
    /// into the path to read.
    pub(crate) fn from_text(
        text: String,
        origin: &str,
        resolve_base: impl Fn(&Path) -> PathBuf,
    ) -> Result<Sweep> {
        let file: SweepFile = {
            let value: toml::Value = toml::from_str(&text)
                .map_err(|e| Error::Invalid(format!("{origin}: not a valid sweep file: {e}")))?;
            serde_path_to_error::deserialize(value).map_err(|e| {
                let msg = e.inner().to_string();
                let msg = msg.lines().next().unwrap_or_default().trim().to_string();
                Error::Invalid(format!("{origin}: key `{}`: {msg}", e.path()))
            })?
        };
        let base = resolve_base(&file.base);
        let base_text = std::fs::read_to_string(&base).map_err(|e| Error::io(&base, e))?;
        let sweep = Sweep {
            name: file.name,
            base,
            base_text,
            combine: file.combine,
            replicate: file.replicate,
            set: file.set,
            axes: file.axis,
            compare: file.compare,
            text,
        };
        sweep.check(origin)
    }

    /// Fill default values, check the axes and the combination.
    fn check(mut self, origin: &str) -> Result<Sweep> {
        if self.name.trim().is_empty() || self.name.contains(['/', '\\']) {
            return Err(Error::Invalid(format!(
                "{origin}: key `name`: a non-empty name without path separators"
            )));
        }
        if self.axes.is_empty() {
            return Err(Error::Invalid(format!(
                "{origin}: key `axis`: at least one [[axis]] with a `key` and `values`"
            )));
        }
        for (k, axis) in self.axes.iter_mut().enumerate() {
            if axis.values.is_empty() {
                if axis.key == "inflow.mach" {
                    axis.values = DEFAULT_MACH
                        .iter()
                        .map(|&m| toml::Value::Float(m))
                        .collect();
                } else {
                    return Err(Error::Invalid(format!(
                        "{origin}: key `axis[{k}].values` (axis `{}`): give at least one value \
                         (only `inflow.mach` has a default list)",
                        axis.key
                    )));
                }
            }
            if axis.values.iter().any(|v| v.is_table() || v.is_array()) {
                return Err(Error::Invalid(format!(
                    "{origin}: key `axis[{k}].values` (axis `{}`): numbers, strings or booleans",
                    axis.key
                )));
            }
        }
        for (k, a) in self.axes.iter().enumerate() {
            if self.axes[..k].iter().any(|b| b.key == a.key) {
                return Err(Error::Invalid(format!(
                    "{origin}: key `axis[{k}].key`: `{}` is already an axis",
                    a.key
                )));
            }
        }
        if self.combine == Combine::Zip {
            let n = self.axes[0].values.len();
            if let Some(a) = self.axes.iter().find(|a| a.values.len() != n) {
                return Err(Error::Invalid(format!(
                    "{origin}: key `combine`: \"zip\" needs axes of one length; `{}` has {} \
                     values, `{}` {n}",
                    a.key,
                    a.values.len(),
                    self.axes[0].key
                )));
            }
        }
        for (what, key) in [
            ("replicate", self.replicate.as_deref()),
            ("compare.key", self.compare.as_ref().map(|c| c.key.as_str())),
        ] {
            if let Some(key) = key {
                if !self.axes.iter().any(|a| a.key == key) {
                    return Err(Error::Invalid(format!(
                        "{origin}: key `{what}`: `{key}` is not one of the axes ({})",
                        self.axis_keys().join(", ")
                    )));
                }
            }
        }
        if let Some(c) = &self.compare {
            let axis = self.axes.iter().find(|a| a.key == c.key).expect("checked");
            if !axis.values.contains(&c.baseline) {
                return Err(Error::Invalid(format!(
                    "{origin}: key `compare.baseline`: {} is not a value of axis `{}`",
                    c.baseline, c.key
                )));
            }
        }
        // Every member must make a valid case: check them all now, so that a
        // typo in the last value fails before the first member runs.
        for m in self.members() {
            self.case_of(&m)?;
        }
        Ok(self)
    }

    /// The axes' keys in order.
    pub fn axis_keys(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.key.clone()).collect()
    }

    /// Every member in the sweep's fixed order.
    pub fn members(&self) -> Vec<Member> {
        let points: Vec<Vec<usize>> = match self.combine {
            Combine::Zip => (0..self.axes[0].values.len())
                .map(|i| vec![i; self.axes.len()])
                .collect(),
            Combine::Product => {
                let mut points = vec![Vec::new()];
                for axis in &self.axes {
                    points = points
                        .into_iter()
                        .flat_map(|p| {
                            (0..axis.values.len()).map(move |i| {
                                let mut q = p.clone();
                                q.push(i);
                                q
                            })
                        })
                        .collect();
                }
                points
            }
        };
        points
            .iter()
            .enumerate()
            .map(|(index, point)| {
                let values: Vec<(String, String)> = self
                    .axes
                    .iter()
                    .zip(point)
                    .map(|(a, &i)| (a.key.clone(), a.values[i].to_string()))
                    .collect();
                let mut overrides = self.set.clone();
                overrides.extend(values.iter().map(|(k, v)| format!("{k}={v}")));
                Member {
                    index,
                    name: member_name(index, &values),
                    values,
                    overrides,
                }
            })
            .collect()
    }

    /// The member's case (base text, fixed overrides, axis values; checked).
    pub fn case_of(&self, m: &Member) -> Result<Case> {
        self.case_with(m, &[])
    }

    /// The member's case with `extra` overrides after its own (the shared
    /// packing's file).
    pub fn case_with(&self, m: &Member, extra: &[String]) -> Result<Case> {
        let overrides: Vec<String> = m.overrides.iter().chain(extra).cloned().collect();
        Case::from_toml_str(
            &self.base_text,
            &format!("{} (sweep member {})", self.base.display(), m.name),
            &overrides,
        )
    }

    /// A hash of what defines the sweep's members (the base case text, the
    /// fixed overrides, the axes, the combination): shard tables of one
    /// sweep carry the same fingerprint, and `--collect` refuses to merge
    /// tables that do not.
    pub fn fingerprint(&self) -> String {
        let mut text = self.base_text.clone();
        text.push('\u{0}');
        for m in self.members() {
            text.push_str(&m.overrides.join("\u{1}"));
            text.push('\u{0}');
        }
        format!("{:016x}", fnv1a(text.as_bytes()))
    }
}

/// `0003_mach-1.3_seed-8`: the index (zero-padded) and the last part of
/// each axis key with its value, with characters unsafe in file names
/// replaced.
fn member_name(index: usize, values: &[(String, String)]) -> String {
    let mut name = format!("{index:04}");
    for (key, value) in values {
        let short = key.rsplit('.').next().unwrap_or(key);
        let value = value.trim_matches('"');
        name.push('_');
        name.push_str(short);
        name.push('-');
        name.extend(value.chars().map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+') {
                c
            } else {
                '_'
            }
        }));
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(text: &str) -> Result<Sweep> {
        let dir = std::env::temp_dir().join(format!("shockjet-spec-{}", fnv1a(text.as_bytes())));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("base.toml"), crate::case::DEFAULT_CASE).unwrap();
        let path = dir.join("sweep.toml");
        std::fs::write(&path, text).unwrap();
        Sweep::from_path(&path)
    }

    #[test]
    fn product_orders_members_with_the_last_axis_fastest() {
        let s = sweep(
            "name = \"t\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"inflow.mach\"\nvalues = [1.1, 1.2]\n\
             [[axis]]\nkey = \"packing.seed\"\nvalues = [1, 2, 3]\n",
        )
        .unwrap();
        let m = s.members();
        assert_eq!(m.len(), 6);
        assert_eq!(m[0].name, "0000_mach-1.1_seed-1");
        assert_eq!(m[1].overrides, vec!["inflow.mach=1.1", "packing.seed=2"]);
        assert_eq!(m[5].name, "0005_mach-1.2_seed-3");
        assert_eq!(s.case_of(&m[4]).unwrap().packing.seed, 2);
    }

    #[test]
    fn zip_pairs_values_and_mach_has_the_default_list() {
        let s = sweep(
            "name = \"t\"\nbase = \"base.toml\"\ncombine = \"zip\"\n[[axis]]\nkey = \"inflow.mach\"\n\
             [[axis]]\nkey = \"packing.seed\"\nvalues = [1, 2, 3, 4, 5, 6]\n",
        )
        .unwrap();
        let m = s.members();
        assert_eq!(m.len(), 6);
        assert_eq!(m[5].values[0].1, "1.48");
        assert_eq!(m[5].values[1].1, "6");
    }

    #[test]
    fn bad_sweeps_name_the_key() {
        let no_values =
            sweep("name = \"t\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"packing.seed\"\n")
                .unwrap_err()
                .to_string();
        assert!(no_values.contains("axis[0].values"), "{no_values}");
        let zip = sweep(
            "name = \"t\"\nbase = \"base.toml\"\ncombine = \"zip\"\n[[axis]]\nkey = \"inflow.mach\"\n\
             [[axis]]\nkey = \"packing.seed\"\nvalues = [1]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(zip.contains("`combine`"), "{zip}");
        let bad_value = sweep(
            "name = \"t\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"inflow.mach\"\nvalues = [0.5]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(bad_value.contains("inflow.mach"), "{bad_value}");
        let replicate = sweep(
            "name = \"t\"\nbase = \"base.toml\"\nreplicate = \"packing.seed\"\n[[axis]]\n\
             key = \"inflow.mach\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(replicate.contains("`replicate`"), "{replicate}");
        let unknown = sweep("name = \"t\"\nbase = \"base.toml\"\naxes = []\n")
            .unwrap_err()
            .to_string();
        assert!(unknown.contains("axes"), "{unknown}");
    }

    #[test]
    fn fingerprint_follows_the_members() {
        let a = "name = \"t\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"packing.seed\"\nvalues = [1, 2]\n";
        let b = "name = \"t\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"packing.seed\"\nvalues = [1, 3]\n";
        assert_ne!(
            sweep(a).unwrap().fingerprint(),
            sweep(b).unwrap().fingerprint()
        );
        assert_eq!(
            sweep(a).unwrap().fingerprint(),
            sweep(a).unwrap().fingerprint()
        );
    }
}
