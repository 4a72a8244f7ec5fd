//! clap value parsers that check each number against its practical range
//! ([`sil_plant::bounds`]): a non-finite or out-of-range value is a usage error naming the
//! argument and the range, before anything runs.

use sil_plant::bounds::{Count, OutOfRange, Range};

/// Why an argument was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArgError {
    /// Not a number at all.
    #[error("not a number")]
    NotANumber,
    /// A number outside its range.
    #[error(transparent)]
    Range(#[from] OutOfRange),
}

/// Parser of a number in `range` (`nan`, `inf` and out-of-range values refused).
pub fn number(range: Range) -> impl Fn(&str) -> Result<f64, ArgError> + Clone + Send + Sync {
    move |s: &str| {
        let x: f64 = s.trim().parse().map_err(|_| ArgError::NotANumber)?;
        Ok(range.check(x)?)
    }
}

/// Parser of a count in `range`.
pub fn count(range: Count) -> impl Fn(&str) -> Result<usize, ArgError> + Clone + Send + Sync {
    move |s: &str| {
        let n: usize = s.trim().parse().map_err(|_| ArgError::NotANumber)?;
        Ok(range.check(n)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sil_plant::bounds;

    #[test]
    fn numbers_outside_their_range_are_refused() {
        let p = number(bounds::LISTING_FREQUENCY_RAD_S);
        assert_eq!(p("10"), Ok(10.0));
        for s in ["nan", "NaN", "inf", "-1", "1e300"] {
            assert!(matches!(p(s), Err(ArgError::Range(_))), "{s}");
        }
        assert_eq!(p("ten"), Err(ArgError::NotANumber));
        let c = count(bounds::FLUTTER_STEPS);
        assert_eq!(c("20"), Ok(20));
        assert!(c("100000").is_err() && c("0").is_err() && c("-3").is_err());
    }
}
