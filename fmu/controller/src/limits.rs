//! Bounds on the work one FMI call may do: every count of ticks or samples that comes from a
//! parameter or an argument is bounded, so no value an importer can set makes a call run
//! for ever. Values beyond them are refused with a message that names the bound.

/// Smallest control period [s]: 1 MHz, a hundred times the default rate.
pub const MIN_PERIOD: f64 = 1e-6;

/// Largest number of controller ticks in one doStep (1,000 s at the default 10 kHz): a
/// longer step returns fmi2Error before any tick runs.
pub const MAX_TICKS_PER_STEP: u64 = 10_000_000;

/// Whether a step that runs the ticks k with `first` <= k < `end` holds more than
/// [`MAX_TICKS_PER_STEP`] of them. `end` is the step's cutoff in ticks, a float so that no
/// step rounds it (see `TickClock::cutoff`); at an integer `end` the last tick is end - 1.
#[inline]
pub fn exceeds_tick_bound(first: u64, end: f64) -> bool {
    end > (first + MAX_TICKS_PER_STEP) as f64
}

/// Longest program [s]: its feasibility check samples it every 1e-4 s at
/// fmi2ExitInitializationMode, so one hour is 3.6e7 samples.
pub const MAX_PROGRAM_DURATION: f64 = 3600.0;

/// Longest part of a parameter's text quoted in an error message [bytes].
pub const MAX_QUOTED: usize = 200;

/// `text` as an error message quotes it: whole when short, else its first
/// [`MAX_QUOTED`] bytes (at a character boundary) and its length.
pub fn quoted(text: &str) -> String {
    if text.len() <= MAX_QUOTED {
        return format!("{text:?}");
    }
    let mut end = MAX_QUOTED;
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    format!("{:?}... ({} bytes)", &text[..end], text.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 15 (do_step's bound `>` -> `>=` survived: only a step of exactly
    /// MAX_TICKS_PER_STEP ticks tells them apart, and running it takes a minute): a cutoff
    /// at first + MAX runs ticks first..first + MAX - 1, MAX of them, and passes; any cutoff
    /// past it runs one more and is refused.
    #[test]
    fn issue_15_a_step_of_exactly_the_tick_bound_passes_and_one_more_tick_is_refused() {
        for first in [0, 12_345] {
            let bound = (first + MAX_TICKS_PER_STEP) as f64;
            assert!(!exceeds_tick_bound(first, bound), "first {first}");
            assert!(!exceeds_tick_bound(first, bound - 0.5), "first {first}");
            assert!(exceeds_tick_bound(first, bound.next_up()), "first {first}");
            assert!(exceeds_tick_bound(first, bound + 0.5), "first {first}");
        }
    }

    /// Issue 12 item 15: a 10 MB text is quoted in a few hundred bytes.
    #[test]
    fn issue_12_long_texts_are_quoted_in_part() {
        let long = "é".repeat(5_000_000);
        let q = quoted(&long);
        assert!(q.len() < MAX_QUOTED + 50, "{}", q.len());
        assert!(q.ends_with("(10000000 bytes)"), "{q}");
        assert_eq!(quoted("a.toml"), "\"a.toml\"");
    }

    /// The cut falls on the last character boundary at or before MAX_QUOTED bytes: with
    /// a one-byte character first, every two-byte one ends at an odd offset.
    #[test]
    fn issue_15_a_long_text_is_cut_at_a_character_boundary() {
        let text = format!("a{}", "é".repeat(MAX_QUOTED));
        let kept = format!("a{}", "é".repeat((MAX_QUOTED - 1) / 2));
        let expected = format!("{kept:?}... ({} bytes)", text.len());
        assert_eq!(quoted(&text), expected);
    }
}
