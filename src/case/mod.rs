//! Case files: one TOML document describes a whole run (geometry, materials,
//! contact options, time control, loading, scaling, output, diagnostics).
//!
//! Loading goes text → `toml::Value` → `--set` overrides → typed [`Case`]
//! (serde, unknown keys rejected) → [`Case::validate`] (every value
//! range-checked, errors name the dotted key and the allowed range). The case
//! text after overrides is kept verbatim so that outputs record exactly what ran.
//!
//! All quantities are SI unless the key name says otherwise: `_dp` suffixes
//! are lengths in grain diameters d_p (the paper's hatted quantities), `_tau`
//! suffixes are scaled times τ = t / (w / D).

mod overrides;
mod schema;
mod validate;

pub use overrides::apply_override;
pub use schema::*;
pub use validate::CurtainKeys;

use crate::{Error, Result};

/// Embedded default case: the small ring that `shockjet` runs with no arguments.
pub const DEFAULT_CASE: &str = include_str!("../../cases/default.toml");

impl Case {
    /// Parse a case from TOML text, applying `key.path=value` overrides first.
    ///
    /// `origin` names the source (a file path or "embedded default") in errors.
    pub fn from_toml_str(text: &str, origin: &str, overrides: &[String]) -> Result<Case> {
        let mut value: toml::Value = toml::from_str(text)
            .map_err(|e| Error::Invalid(format!("{origin}: not a valid TOML case file: {e}")))?;
        for o in overrides {
            apply_override(&mut value, o)?;
        }
        let resolved = toml::to_string(&value)
            .map_err(|e| Error::Invalid(format!("{origin}: cannot re-serialise case: {e}")))?;
        // serde_path_to_error reports the dotted key of a type error or an
        // unknown field, which plain serde messages omit.
        let mut case: Case = serde_path_to_error::deserialize(value).map_err(|e| {
            let key = e.path().to_string();
            // toml appends "in `table`" on a second line; the path says it already.
            let msg = e.inner().to_string();
            let msg = msg.lines().next().unwrap_or_default().to_string();
            if key == "." {
                Error::Invalid(format!("{origin}: {}", msg.trim()))
            } else {
                Error::Invalid(format!("{origin}: key `{key}`: {}", msg.trim()))
            }
        })?;
        case.validate()
            .map_err(|e| Error::Invalid(format!("{origin}: {e}")))?;
        case.source_text = resolved;
        Ok(case)
    }

    /// Read and parse a case file from disk.
    pub fn from_path(path: &std::path::Path, overrides: &[String]) -> Result<Case> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Case::from_toml_str(&text, &path.display().to_string(), overrides)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, sets: &[&str]) -> Result<Case> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Case::from_toml_str(text, "test", &sets)
    }

    fn err(text: &str, sets: &[&str]) -> String {
        parse(text, sets).unwrap_err().to_string()
    }

    #[test]
    fn shipped_cases_parse() {
        let c = parse(DEFAULT_CASE, &[]).unwrap();
        assert_eq!(c.loading.mode, LoadingModeName::Force);
        for f in [
            "ci-tiny.toml",
            "curtain-sand50.toml",
            "curtain-p100.toml",
            "default.toml",
            "laptop-d200.toml",
            "paper-d400.toml",
        ] {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("cases")
                .join(f);
            Case::from_path(&p, &[]).unwrap();
        }
    }

    #[test]
    fn overrides_reach_the_typed_case_and_the_recorded_text() {
        let c = parse(
            DEFAULT_CASE,
            &[
                "loading.overpressure.overpressure=5e5",
                "contact.softening=10",
            ],
        )
        .unwrap();
        match c.loading.overpressure {
            Some(coupling::OverpressureHistory::Step { overpressure, .. }) => {
                assert_eq!(overpressure, 5e5)
            }
            ref o => panic!("unexpected {o:?}"),
        }
        assert_eq!(c.contact.softening, 10.0);
        assert!(
            c.source_text.contains("softening = 10"),
            "{}",
            c.source_text
        );
    }

    #[test]
    fn unknown_keys_are_named_with_their_path() {
        let e = err(DEFAULT_CASE, &["contact.stifness=1"]);
        assert!(e.contains("contact") && e.contains("stifness"), "{e}");
        let e = err(DEFAULT_CASE, &["bogus=1"]);
        assert!(e.contains("bogus"), "{e}");
    }

    #[test]
    fn out_of_range_values_name_key_and_range() {
        let e = err(DEFAULT_CASE, &["materials.particle.restitution=1.5"]);
        assert!(
            e.contains("materials.particle.restitution") && e.contains("(0, 1]"),
            "{e}"
        );
        let e = err(DEFAULT_CASE, &["materials.particle.poisson=0.5"]);
        assert!(e.contains("(-1, 0.5)"), "{e}");
        let e = err(DEFAULT_CASE, &["time.end_time=1e-3"]);
        assert!(e.contains("not both"), "{e}");
        let e = err(DEFAULT_CASE, &["scaling.sound_speed=fast"]);
        assert!(e.contains("scaling.sound_speed"), "{e}");
        let e = err(DEFAULT_CASE, &["geometry.width_dp=-3"]);
        assert!(e.contains("geometry.width_dp"), "{e}");
    }

    #[test]
    fn type_errors_name_the_key() {
        let e = err(DEFAULT_CASE, &["geometry.width_dp=\"wide\""]);
        assert!(e.contains("geometry.width_dp"), "{e}");
        let e = err("name = \"x\"\n[geometry\n", &[]);
        assert!(e.contains("not a valid TOML"), "{e}");
    }
}
