//! Command-line flags as edits of scenario keys (`--width 640` sets `render.width`),
//! applied to the file's table before validation: a flag and the key it sets are checked
//! by the same rules and reported in the same words, naming the flag.

use super::schema;

/// One flag's edit of one key.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The key path, e.g. `render.width`.
    pub key: &'static str,
    /// The value to set, or `None` to remove the key.
    pub value: Option<toml::Value>,
    /// The flag as typed, for messages: `--width 0`.
    pub flag: String,
}

impl Override {
    /// `flag` sets `key` to `value`.
    pub fn set(key: &'static str, value: impl Into<toml::Value>, flag: &str) -> Override {
        let value = value.into();
        let shown = match &value {
            toml::Value::String(s) => s.clone(),
            v => v.to_string(),
        };
        Override {
            key,
            value: Some(value),
            flag: format!("{flag} {shown}"),
        }
    }

    /// `flag` removes `key` (a key that only applies to what the flag replaced).
    pub fn remove(key: &'static str, flag: &str) -> Override {
        Override {
            key,
            value: None,
            flag: flag.to_string(),
        }
    }

    /// Applies the edit to a scenario file's table.
    pub(super) fn apply(&self, table: &mut toml::Table) -> Result<(), String> {
        match &self.value {
            Some(v) => schema::set(table, self.key, v.clone()),
            None => {
                schema::remove(table, &schema::segments(self.key));
                Ok(())
            }
        }
    }

    /// A validation problem, with the flag named where an override set its key:
    /// `render.width: must be …` becomes `render.width (--width 0): must be …`.
    pub(super) fn annotate(overrides: &[Override], problem: String) -> String {
        for o in overrides.iter().filter(|o| o.value.is_some()) {
            if let Some(rest) = problem.strip_prefix(o.key) {
                if rest.starts_with(':') {
                    return format!("{} ({}){rest}", o.key, o.flag);
                }
            }
        }
        problem
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_problem_with_an_overridden_key_names_the_flag() {
        let o = [Override::set("render.width", 0, "--width")];
        assert_eq!(
            Override::annotate(&o, "render.width: must be positive".into()),
            "render.width (--width 0): must be positive"
        );
        assert_eq!(
            Override::annotate(&o, "render.widths: unknown".into()),
            "render.widths: unknown"
        );
    }

    #[test]
    fn set_and_remove_edit_the_table() {
        let mut t: toml::Table = "[render]\ncamera = \"fixed\"\nview = [[0, 0], [1, 1]]\n"
            .parse()
            .unwrap();
        Override::set("render.camera", "fit", "--camera")
            .apply(&mut t)
            .unwrap();
        Override::remove("render.view", "--camera")
            .apply(&mut t)
            .unwrap();
        assert_eq!(t.to_string(), "[render]\ncamera = \"fit\"\n");
    }
}
