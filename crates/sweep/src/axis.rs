//! Axes: the values one name path takes across a sweep.
//!
//! An axis is a list written out, a linear or logarithmic range with both ends
//! included, or samples of a distribution with a seed. Every value becomes a
//! `serde_json::Value` to be set at the axis's path; a number that comes out
//! whole (a linear range from 2 to 40 in 39 steps) is a whole number, so that it
//! fits a count such as `formation.levels` as well as a real field.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::random::Distribution;

/// How an axis's values are given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Values {
    /// The values written out, in RON (`[2, 3, 5]`, `[(3.5, 3.5), (5.0, 5.0)]`,
    /// `["Dopri5", "Rodas4"]`).
    List(Vec<ron::Value>),
    /// `count` values evenly spaced from `from` to `to`, both included.
    Linear {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many.
        count: usize,
    },
    /// `count` values evenly spaced in logarithm from `from` to `to` (both
    /// positive), both included.
    Log {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many.
        count: usize,
    },
    /// `count` samples of `distribution`, from the stream of `seed`.
    Random {
        /// The distribution.
        distribution: Distribution,
        /// How many.
        count: usize,
        /// The seed: one seed, the same samples on every machine.
        seed: u64,
    },
}

/// One axis as written: a name path and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The name path (`friction`, `formation.gains[1].k`).
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// The largest whole number an f64 holds exactly.
const EXACT_WHOLE: f64 = 9_007_199_254_740_992.0;

/// A number as a value: a whole number when it is one.
#[allow(clippy::float_cmp, reason = "a whole number has no fraction at all")]
fn number(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() <= EXACT_WHOLE {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

impl Values {
    /// The values in order.
    ///
    /// # Errors
    /// A message for no values, ends that are not finite (or not positive for
    /// `Log`), a distribution that cannot be sampled, or a listed value that has
    /// no serde form (a map with non-text keys).
    pub fn expand(&self) -> Result<Vec<Value>, String> {
        let count = match self {
            Values::List(v) => v.len(),
            Values::Linear { count, .. }
            | Values::Log { count, .. }
            | Values::Random { count, .. } => *count,
        };
        if count == 0 {
            return Err("it has no values".to_string());
        }
        // Position i of n along [0, 1], exact at both ends.
        let fraction = |i: usize| {
            if count == 1 {
                0.0
            } else {
                i as f64 / (count - 1) as f64
            }
        };
        match *self {
            Values::List(ref values) => values
                .iter()
                .map(|v| serde_json::to_value(v).map_err(|e| format!("value {v:?}: {e}")))
                .collect(),
            Values::Linear { from, to, .. } => {
                if !(from.is_finite() && to.is_finite()) {
                    return Err(format!("Linear needs finite ends, got {from} and {to}"));
                }
                // The span times i over the steps, divided last, is exact for whole
                // numbers (2 to 40 in 19 steps is 2, 4, …); the last value is `to`
                // itself, whatever the rounding of the sum.
                let steps = count.saturating_sub(1).max(1) as f64;
                Ok((0..count)
                    .map(|i| match i {
                        _ if i + 1 == count && i > 0 => to,
                        _ => from + (to - from) * i as f64 / steps,
                    })
                    .map(number)
                    .collect())
            }
            Values::Log { from, to, .. } => {
                if !(from.is_finite() && to.is_finite() && from > 0.0 && to > 0.0) {
                    return Err(format!(
                        "Log needs finite positive ends, got {from} and {to}"
                    ));
                }
                let (a, b) = (from.ln(), to.ln());
                Ok((0..count)
                    .map(|i| match i {
                        0 => from,
                        _ if i == count - 1 => to,
                        _ => (a + (b - a) * fraction(i)).exp(),
                    })
                    .map(number)
                    .collect())
            }
            Values::Random {
                distribution, seed, ..
            } => match distribution.problem() {
                Some(problem) => Err(problem),
                None => Ok(distribution
                    .samples(count, seed)
                    .into_iter()
                    .map(number)
                    .collect()),
            },
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp, reason = "the ends of a range are exact")]
mod tests {
    use super::Values;
    use serde_json::json;

    fn numbers(v: &Values) -> Vec<f64> {
        v.expand()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    }

    #[test]
    fn ranges_include_both_ends() {
        let lin = Values::Linear {
            from: 0.1,
            to: 0.7,
            count: 4,
        };
        let x = numbers(&lin);
        assert_eq!(x.len(), 4);
        assert_eq!((x[0], x[3]), (0.1, 0.7));
        assert!((x[1] - 0.3).abs() < 1e-15 && (x[2] - 0.5).abs() < 1e-15);
        let log = Values::Log {
            from: 0.5,
            to: 20.0,
            count: 3,
        };
        let y = numbers(&log);
        // The middle of a log range is the geometric mean: √(0.5·20) = √10.
        assert_eq!((y[0], y[2]), (0.5, 20.0));
        assert!((y[1] - 10f64.sqrt()).abs() < 1e-14);
        assert_eq!(
            numbers(&Values::Linear {
                from: 3.0,
                to: 9.0,
                count: 1
            }),
            [3.0]
        );
    }

    #[test]
    fn whole_numbers_stay_whole() {
        let levels = Values::Linear {
            from: 2.0,
            to: 40.0,
            count: 20,
        }
        .expand()
        .unwrap();
        assert_eq!(levels[0], json!(2));
        assert_eq!(levels[1], json!(4));
        assert_eq!(levels[19], json!(40));
        assert!(levels.iter().all(|v| v.is_i64()));
        let halves = Values::Linear {
            from: 0.0,
            to: 1.0,
            count: 3,
        }
        .expand()
        .unwrap();
        assert_eq!(halves, [json!(0), json!(0.5), json!(1)]);
    }

    #[test]
    fn bad_axes_say_why() {
        for (v, why) in [
            (
                Values::Linear {
                    from: 0.0,
                    to: 1.0,
                    count: 0,
                },
                "no values",
            ),
            (
                Values::Log {
                    from: 0.0,
                    to: 1.0,
                    count: 3,
                },
                "positive",
            ),
            (
                Values::Linear {
                    from: f64::NAN,
                    to: 1.0,
                    count: 3,
                },
                "finite",
            ),
            (Values::List(vec![]), "no values"),
        ] {
            assert!(v.expand().unwrap_err().contains(why), "{v:?}");
        }
    }

    #[test]
    fn lists_keep_their_values_and_shapes() {
        let list: Values = ron::from_str(r#"List([2, 2.5, (3.5, -1.0), "Rodas4"])"#).unwrap();
        assert_eq!(
            list.expand().unwrap(),
            [json!(2), json!(2.5), json!([3.5, -1.0]), json!("Rodas4")]
        );
    }
}
