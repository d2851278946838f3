//! "Did you mean ...": the suggestion clap gives for a misspelled flag, given the same
//! way for a misspelled batch job key and a misspelled flag in `compare --variant`.

/// The candidate most like `given` by clap's own rule (Jaro similarity above 0.7, the
/// highest wins), if any.
pub fn similar<'a>(given: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro(given, c), c))
        .filter(|(score, _)| *score > 0.7)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// "; did you mean X?" with X the candidate most like `given`, quoted by `quote`; empty
/// when none is close.
pub fn did_you_mean<'a>(
    given: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    quote: impl Fn(&str) -> String,
) -> String {
    similar(given, candidates).map(|c| format!("; did you mean {}?", quote(c))).unwrap_or_default()
}

/// A clap error of a parser that is not the command line (a batch job, a compare variant)
/// in one line, without its "error: " prefix; an unknown flag gets the suggestion of
/// `did_you_mean` from `command`'s flags.
pub fn clap_message(e: &clap::Error, command: &clap::Command) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let first = e.to_string().lines().next().unwrap_or_default().trim_start_matches("error: ").to_string();
    let unknown = match (e.kind(), e.get(ContextKind::InvalidArg)) {
        (ErrorKind::UnknownArgument, Some(ContextValue::String(flag))) => flag.clone(),
        _ => return first,
    };
    let name = unknown.trim_start_matches('-').split('=').next().unwrap_or_default().to_string();
    let longs = command.get_arguments().filter_map(|a| a.get_long());
    first + &did_you_mean(&name, longs, |long| format!("'--{long}'"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_names_are_suggested_and_far_ones_are_not() {
        let keys = ["kernel", "curvature-scale", "technique", "model"];
        assert_eq!(similar("kernal", keys), Some("kernel"));
        assert_eq!(similar("tecnique", keys), Some("technique"));
        assert_eq!(similar("zzz", keys), None);
        assert_eq!(did_you_mean("modle", keys, |k| format!("{k:?}")), "; did you mean \"model\"?");
    }
}
