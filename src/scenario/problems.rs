//! The [`Problems`] collector: every problem of a scenario file as "key: message", in
//! the order the keys are read, with helpers that check a value and name its key path.

use super::limits::MAX_MAGNITUDE;
use glam::DVec2;

/// A number as messages show it: huge and tiny ones in exponent form.
pub(super) fn show(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-6..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The problems found so far; a scenario is valid when there are none.
pub(super) struct Problems(Vec<String>);

impl Problems {
    pub(super) fn new() -> Problems {
        Problems(Vec::new())
    }

    pub(super) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The messages, in the order they were added.
    pub(super) fn into_messages(self) -> Vec<String> {
        self.0
    }

    pub(super) fn add(&mut self, key: &str, msg: impl std::fmt::Display) {
        self.0.push(format!("{key}: {msg}"));
    }

    /// One of the named `options` (`None`: `default`); another name is a problem that
    /// lists them all, and gives `default`.
    pub(super) fn choice<T: Copy>(
        &mut self,
        key: &str,
        v: Option<&str>,
        default: T,
        options: &[(&str, T)],
    ) -> T {
        let Some(name) = v else { return default };
        if let Some(&(_, t)) = options.iter().find(|o| o.0 == name) {
            return t;
        }
        let quoted: Vec<String> = options.iter().map(|o| format!("{:?}", o.0)).collect();
        let list = match quoted.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        self.add(key, format!("must be {list} (got {name:?})"));
        default
    }

    /// A finite number > 0, or the default.
    pub(super) fn positive(&mut self, key: &str, v: Option<f64>, default: f64) -> f64 {
        match v {
            None => default,
            Some(x) if !x.is_finite() => {
                self.add(key, format!("must be a finite number (got {x})"));
                default
            }
            Some(x) if x <= 0.0 => {
                self.add(key, format!("must be positive (got {x})"));
                default
            }
            Some(x) if x > MAX_MAGNITUDE => {
                self.add(
                    key,
                    format!("must be at most {MAX_MAGNITUDE:e} (got {})", show(x)),
                );
                default
            }
            Some(x) => x,
        }
    }

    /// `v` if finite and at most [`MAX_MAGNITUDE`] in size, else 0 (with a problem).
    pub(super) fn finite(&mut self, key: &str, v: f64) -> f64 {
        if !v.is_finite() {
            self.add(key, format!("must be a finite number (got {v})"));
            0.0
        } else if v.abs() > MAX_MAGNITUDE {
            self.add(
                key,
                format!(
                    "must be between -{MAX_MAGNITUDE:e} and {MAX_MAGNITUDE:e} (got {})",
                    show(v)
                ),
            );
            0.0
        } else {
            v
        }
    }

    /// A point `[x, y]` of finite numbers.
    pub(super) fn pair(&mut self, key: &str, v: &[f64]) -> Option<DVec2> {
        if v.len() != 2 {
            self.add(
                key,
                format!("must be a pair [x, y] (got {} numbers)", v.len()),
            );
            return None;
        }
        if v.iter().any(|x| !x.is_finite()) {
            self.add(key, format!("must be finite numbers (got {v:?})"));
            return None;
        }
        if v.iter().any(|x| x.abs() > MAX_MAGNITUDE) {
            self.add(
                key,
                format!(
                    "must be between -{MAX_MAGNITUDE:e} and {MAX_MAGNITUDE:e} (got [{}, {}])",
                    show(v[0]),
                    show(v[1])
                ),
            );
            return None;
        }
        Some(DVec2::new(v[0], v[1]))
    }

    /// A rectangle `[[x0, y0], [x1, y1]]`, lower-left corner first.
    pub(super) fn rect(&mut self, key: &str, v: &[Vec<f64>]) -> Option<[DVec2; 2]> {
        if v.len() != 2 {
            self.add(
                key,
                format!("must be [[x0, y0], [x1, y1]] (got {} pairs)", v.len()),
            );
            return None;
        }
        let a = self.pair(&format!("{key}[0]"), &v[0])?;
        let b = self.pair(&format!("{key}[1]"), &v[1])?;
        if a.x >= b.x || a.y >= b.y {
            self.add(
                key,
                format!(
                    "the first corner must be below and left of the second (got [[{}, {}], [{}, {}]])",
                    a.x, a.y, b.x, b.y
                ),
            );
            return None;
        }
        Some([a, b])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_keep_their_order_and_key() {
        let mut p = Problems::new();
        assert!(p.is_empty());
        assert_eq!(p.positive("a", None, 3.0), 3.0);
        assert_eq!(p.positive("b", Some(-1.0), 3.0), 3.0);
        assert_eq!(p.positive("c", Some(f64::NAN), 3.0), 3.0);
        assert_eq!(p.finite("d", f64::INFINITY), 0.0);
        assert_eq!(p.pair("e", &[1.0]), None);
        assert_eq!(p.rect("f", &[vec![1.0, 1.0], vec![0.0, 2.0]]), None);
        assert_eq!(
            p.into_messages(),
            [
                "b: must be positive (got -1)",
                "c: must be a finite number (got NaN)",
                "d: must be a finite number (got inf)",
                "e: must be a pair [x, y] (got 1 numbers)",
                "f: the first corner must be below and left of the second (got [[1, 1], [0, 2]])",
            ]
        );
    }

    #[test]
    fn a_choice_takes_a_listed_name_and_names_every_option_otherwise() {
        let mut p = Problems::new();
        let two = [("csv", 1), ("parquet", 2)];
        assert_eq!(p.choice("t", None, 1, &two), 1);
        assert_eq!(p.choice("t", Some("parquet"), 1, &two), 2);
        assert_eq!(p.choice("t", Some("Parquet"), 1, &two), 1);
        let three = [("stop", 'a'), ("slide", 'b'), ("pass", 'c')];
        assert_eq!(p.choice("m", Some("x"), 'b', &three), 'b');
        assert_eq!(
            p.into_messages(),
            [
                "t: must be \"csv\" or \"parquet\" (got \"Parquet\")",
                "m: must be \"stop\", \"slide\" or \"pass\" (got \"x\")",
            ]
        );
    }

    #[test]
    fn a_rect_names_the_corner_at_fault() {
        let mut p = Problems::new();
        assert_eq!(p.rect("r", &[vec![0.0, 0.0], vec![f64::NAN, 1.0]]), None);
        assert_eq!(
            p.into_messages(),
            ["r[1]: must be finite numbers (got [NaN, 1.0])"]
        );
        let mut p = Problems::new();
        let r = p.rect("r", &[vec![0.0, 0.0], vec![2.0, 1.0]]).unwrap();
        assert_eq!((r[1].x, r[1].y), (2.0, 1.0));
        assert!(p.is_empty());
    }
}
