//! The environment variables the program reads, parsed once, strictly, at start-up
//! (`main.rs`): a bad value is an error naming the variable (exit 2), never a silent
//! default. Commands receive the parsed [`Environment`].
//!
//! - `FORMATION_SIM_LANES`: `1` or `2` devices drawing frames (default: two on a
//!   software Vulkan adapter, one otherwise).
//! - `FORMATION_SIM_ENCODER_TIMEOUT`: seconds ffmpeg may go without taking input or
//!   reporting progress before it is considered stuck (default 30).
//!
//! (`WGPU_BACKEND` and `WGPU_ADAPTER_NAME` are read by wgpu itself.)

use std::time::Duration;

use crate::error::{Error, Result};
use crate::render::Lanes;

/// What the environment asks for, parsed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// How many devices draw frames.
    pub lanes: Lanes,
    /// How long ffmpeg may stall before it is stopped.
    pub encoder_timeout: Duration,
}

impl Default for Environment {
    fn default() -> Self {
        Environment {
            lanes: Lanes::Auto,
            encoder_timeout: Duration::from_secs(30),
        }
    }
}

/// The variables read, by name.
pub(crate) const LANES: &str = "FORMATION_SIM_LANES";
/// See the module header.
pub(crate) const ENCODER_TIMEOUT: &str = "FORMATION_SIM_ENCODER_TIMEOUT";

impl Environment {
    /// The process's environment, parsed.
    pub fn from_env() -> Result<Environment> {
        Self::from_vars(|name| std::env::var_os(name).map(|v| v.to_string_lossy().into_owned()))
    }

    /// The environment that `get` (a variable's value by name) describes.
    pub(crate) fn from_vars(get: impl Fn(&str) -> Option<String>) -> Result<Environment> {
        let mut env = Environment::default();
        if let Some(v) = get(LANES) {
            env.lanes = match v.trim() {
                "1" => Lanes::Fixed(1),
                "2" => Lanes::Fixed(2),
                _ => return Err(Error::Usage(format!("{LANES}={v:?}: must be 1 or 2"))),
            };
        }
        if let Some(v) = get(ENCODER_TIMEOUT) {
            env.encoder_timeout = v
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|s| s.is_finite() && *s > 0.0)
                .and_then(|s| Duration::try_from_secs_f64(s).ok())
                .ok_or_else(|| {
                    Error::Usage(format!(
                        "{ENCODER_TIMEOUT}={v:?}: must be a positive number of seconds"
                    ))
                })?;
        }
        Ok(env)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> Result<Environment> {
        Environment::from_vars(|name| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn unset_variables_give_the_defaults() {
        assert_eq!(env(&[]).unwrap(), Environment::default());
    }

    #[test]
    fn good_values_are_taken() {
        let e = env(&[(LANES, "2"), (ENCODER_TIMEOUT, "2.5")]).unwrap();
        assert_eq!(e.lanes, Lanes::Fixed(2));
        assert_eq!(e.encoder_timeout, Duration::from_millis(2500));
    }

    #[test]
    fn a_bad_value_is_an_error_naming_the_variable() {
        for (name, bad) in [
            (LANES, "3"),
            (ENCODER_TIMEOUT, "soon"),
            (ENCODER_TIMEOUT, "-1"),
        ] {
            let e = env(&[(name, bad)]).unwrap_err();
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().starts_with(name), "{e}");
        }
    }
}
