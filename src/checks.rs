//! Range checks shared by every layer that validates input (parameters, limits): each
//! error is a usage error that names the allowed range.

use crate::error::{Error, Result};

/// Checks `value` against [min, max], rejecting NaN and infinities.
pub fn check_range(name: &str, value: f32, min: f32, max: f32) -> Result<()> {
    if !value.is_finite() || value < min || value > max {
        return Err(Error::usage(format!("{name} is {value}; allowed: a number from {min} to {max}")));
    }
    Ok(())
}

/// Checks a whole number against [min, max]. It takes i128 so that the command line can
/// check, with validation's message, a number that the parameter's unsigned type cannot
/// hold (a negative one).
pub fn check_whole(name: &str, value: i128, min: i128, max: i128) -> Result<()> {
    if value < min || value > max {
        return Err(Error::usage(format!("{name} is {value}; allowed: {min} to {max}")));
    }
    Ok(())
}

/// Checks an odd whole number against [min, max] (filter sizes).
pub fn check_odd(name: &str, value: i128, min: i128, max: i128) -> Result<()> {
    if value < min || value > max || value % 2 == 0 {
        return Err(Error::usage(format!("{name} is {value}; allowed: an odd size from {min} to {max}")));
    }
    Ok(())
}

/// Checks a linear RGB colour, each channel in [0, 1].
pub fn check_color(name: &str, c: [f32; 3]) -> Result<()> {
    for v in c {
        check_range(name, v, 0.0, 1.0)?;
    }
    Ok(())
}
