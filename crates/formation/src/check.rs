//! The value checks shared by topologies, formations, obstacles, trajectories,
//! scenarios and potential fields: one rule each, one error for it.
//!
//! A scenario value (a mass, gain, length or time) fails with [`Error::BadValue`],
//! which names what the value is for and the scenario-file field that holds it, so
//! that [`crate::source::locate`] can point at it; a potential-field setting fails
//! with [`Error::BadFieldSetting`].

use crate::error::{Error, Result};

/// `value`, the scenario field `field` of `what`, must be finite and positive.
pub(crate) fn positive(what: &str, field: &'static str, value: f64) -> Result<()> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(bad_value(what, field, "positive", value))
    }
}

/// `value`, the scenario field `field` of `what`, must be finite, zero or positive.
pub(crate) fn non_negative(what: &str, field: &'static str, value: f64) -> Result<()> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(bad_value(what, field, "zero or positive", value))
    }
}

/// Both coordinates of `point`, the scenario field `field` of `what`, must be
/// finite: a NaN or infinite position would run, or hang a figure, instead of
/// failing.
pub(crate) fn finite_point(what: &str, field: &'static str, point: [f64; 2]) -> Result<()> {
    point.into_iter().try_for_each(|v| finite(what, field, v))
}

/// `value`, the scenario field `field` of `what`, must be finite.
pub(crate) fn finite(what: &str, field: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(bad_value(what, field, "finite", value))
    }
}

fn bad_value(what: &str, field: &'static str, expected: &'static str, value: f64) -> Error {
    Error::BadValue {
        what: what.to_string(),
        field,
        expected,
        value,
    }
}

/// The potential-field setting `name` must be finite and positive; returns it.
pub(crate) fn positive_setting(name: &'static str, value: f64) -> Result<f64> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(Error::BadFieldSetting { name, value })
    }
}

/// The potential-field setting `name` must be finite; returns it.
pub(crate) fn finite_setting(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::BadFieldSetting { name, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_names_the_value_and_rejects_what_it_says() {
        assert!(positive("mass", "mass", 1.0).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(positive("mass", "mass", bad), Err(Error::BadValue { what, field: "mass", expected: "positive", .. }) if what == "mass")
            );
            assert!(positive_setting("gain", bad).is_err());
        }
        assert!(non_negative("friction", "friction", 0.0).is_ok());
        for bad in [-1e-300, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                non_negative("friction", "friction", bad),
                Err(Error::BadValue {
                    expected: "zero or positive",
                    ..
                })
            ));
        }
        assert_eq!(positive_setting("gain", 2.0), Ok(2.0));
        assert_eq!(finite_setting("x0", -3.0), Ok(-3.0));
        assert!(matches!(
            finite_setting("x0", f64::NEG_INFINITY),
            Err(Error::BadFieldSetting { name: "x0", .. })
        ));
    }
}
