//! UTC timestamps of provenance records in ISO-8601 form (`chrono`).

use chrono::{DateTime, SecondsFormat, Utc};

/// The current time as `YYYY-MM-DDTHH:MM:SSZ` (UTC, whole seconds).
pub fn now_iso8601() -> String {
    iso8601(Utc::now())
}

/// `t` as `YYYY-MM-DDTHH:MM:SSZ`.
fn iso8601(t: DateTime<Utc>) -> String {
    t.to_rfc3339_opts(SecondsFormat::Secs, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known instants (seconds since 1970-01-01T00:00:00Z, from `date -u -d @S`).
    #[test]
    fn known_dates() {
        let at = |s| iso8601(DateTime::from_timestamp(s, 0).unwrap());
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        // a leap day in a century leap year
        assert_eq!(at(951_827_696), "2000-02-29T12:34:56Z");
        assert_eq!(at(1_735_689_599), "2024-12-31T23:59:59Z");
    }
}
