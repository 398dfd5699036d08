//! Numeric command-line values, checked where clap reads them: a value out of range is a
//! usage error naming the flag's range, never a panic later (`Duration` from `inf`) nor a
//! silent clamp (a time limit of 0 or −1, a memory limit cut to 32 bits).

/// The longest time limit accepted, in seconds: a week.
pub const MAX_SECONDS: f64 = 7.0 * 24.0 * 3600.0;

/// The memory limits accepted, in MB: z3 needs some memory for any work, and takes its
/// limit as a 32-bit count of megabytes.
pub const MEMORY_MB: std::ops::RangeInclusive<u64> = 64..=1_048_576;

fn number(text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("`{text}` is not a number"))
}

/// A time limit: a number of seconds, more than 0 and at most a week.
pub fn seconds(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    if v.is_finite() && v > 0.0 && v <= MAX_SECONDS {
        Ok(v)
    } else {
        Err(format!(
            "`{text}` is not a time limit: give seconds, more than 0 and at most {MAX_SECONDS} (a week)"
        ))
    }
}

/// A memory limit in MB.
pub fn memory_mb(text: &str) -> Result<u64, String> {
    let v: u64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number of MB"))?;
    if MEMORY_MB.contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{v} MB is not a memory limit synapse can give z3: between {} and {} MB",
            MEMORY_MB.start(),
            MEMORY_MB.end()
        ))
    }
}

/// A positive, finite number (a half-life in demonstrations).
pub fn positive(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("`{text}` must be a positive, finite number"))
    }
}

/// A finite number (camera angles, heights).
pub fn finite(text: &str) -> Result<f32, String> {
    let v = number(text)?;
    if v.is_finite() && v.abs() <= f64::from(f32::MAX) {
        Ok(v as f32)
    } else {
        Err(format!("`{text}` must be a finite number"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits() {
        assert_eq!(seconds("2.5"), Ok(2.5));
        for bad in ["inf", "1e20", "1e308", "NaN", "-1", "0", "x"] {
            assert!(seconds(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn memory_limits() {
        assert_eq!(memory_mb("4096"), Ok(4096));
        for bad in ["4294967295", "0", "63", "-5", "1.5"] {
            assert!(memory_mb(bad).is_err(), "{bad}");
        }
    }
}
