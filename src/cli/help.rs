//! `-h` and `--help`: clap's split between an option's `help` (one line, for `-h`) and its
//! `long_help` (the paragraphs, for `--help` and the man pages). The options are written
//! once, with their whole text; `split` gives every option of every command its one-line
//! form, so that `-h` fits a screen and no option's two texts can drift apart.

use clap::{Arg, Command};

/// The longest one-line help, in characters, with its default and the values clap lists.
pub const ONE_LINE: usize = 100;

/// `command` with every option's help cut to one line for `-h` and its whole text kept
/// for `--help`, in every subcommand.
pub fn split(command: Command) -> Command {
    command.mut_args(split_arg).mut_subcommands(split)
}

/// More values than this are listed under `--help` only (clap would print them all on the
/// option's `-h` line: --style's twelve made it 280 characters).
const INLINE_VALUES: usize = 3;

fn split_arg(arg: Arg) -> Arg {
    if arg.get_long_help().is_some() {
        return arg;
    }
    let Some(mut help) = arg.get_help().map(|h| h.to_string()) else { return arg };
    let values = arg.get_possible_values();
    let mut arg = arg;
    if values.len() > INLINE_VALUES && !arg.is_hide_possible_values_set() {
        // The list clap prints under --help, written here so that -h can leave it out.
        help += "\n\nPossible values:";
        for v in values.iter().filter(|v| !v.is_hide_set()) {
            match v.get_help() {
                Some(h) => help += &format!("\n- {}: {h}", v.get_name()),
                None => help += &format!("\n- {}", v.get_name()),
            }
        }
        arg = arg.hide_possible_values(true);
    }
    // What clap adds to the line: the values it lists inline.
    let inline: usize = if arg.is_hide_possible_values_set() || values.is_empty() {
        0
    } else {
        values.iter().map(|v| v.get_name().len() + 2).sum::<usize>() + "[possible values: ]".len()
    };
    let short = one_line_within(&help, ONE_LINE.saturating_sub(inline).max(MIN_LINE));
    if short == help {
        return arg;
    }
    arg.help(short).long_help(help)
}

/// The first sentence of `help` and its "[default: ...]", within `ONE_LINE` characters.
#[cfg(test)]
fn one_line(help: &str) -> String {
    one_line_within(help, ONE_LINE)
}

/// The fewest characters a one-line help keeps of its sentence, however long its default.
const MIN_LINE: usize = 40;

/// The first sentence of `help`, cut at a word so that it and its "[default: ...]" (kept:
/// that is what a reader of `-h` most wants after what it does; its own explanation after
/// a "; " left to --help) take at most `budget` characters.
pub fn one_line_within(help: &str, budget: usize) -> String {
    let help = help.split("\n\n").next().unwrap_or_default();
    let (text, default) = match help.find(" [default:") {
        Some(at) => (&help[..at], Some(help[at..].lines().next().unwrap_or_default().trim())),
        None => (help, None),
    };
    let default = default.map(|d| match d.split_once("; ") {
        Some((value, _)) => format!("{value}]"),
        None => d.to_string(),
    });
    let width = budget.saturating_sub(default.as_ref().map_or(0, |d| d.chars().count() + 1)).max(MIN_LINE);
    let text = text.split('\n').next().unwrap_or_default();
    // The first sentence: up to a full stop that a space follows (not "0.5" or "e.g.").
    let mut end = text.len();
    for (i, _) in text.match_indices(". ") {
        let word = text[..i].rsplit([' ', '(']).next().unwrap_or_default();
        if !matches!(word, "e.g" | "i.e" | "eq" | "al" | "cf" | "vs" | "Fig" | "sec") {
            end = i;
            break;
        }
    }
    let mut first = text[..end].trim_end_matches('.').trim().to_string();
    if first.chars().count() > width {
        let cut: String = first.chars().take(width - " ...".len()).collect();
        let head = cut.rsplit_once(' ').map(|(h, _)| h).unwrap_or(&cut);
        first = format!("{} ...", head.trim_end_matches([',', ';', ':']));
    }
    match default {
        Some(d) => format!("{first} {d}"),
        None => first,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_keeps_the_first_sentence_and_the_default() {
        assert_eq!(
            one_line("Gaussian blur scale, 0.3 to 16. [default: 1]"),
            "Gaussian blur scale, 0.3 to 16 [default: 1]"
        );
        assert_eq!(one_line("Frames to render. The image is the last."), "Frames to render");
        assert_eq!(one_line("Sharpen by 0.5 at most."), "Sharpen by 0.5 at most");
        assert_eq!(one_line("Quantize first (eq. 6). Or not."), "Quantize first (eq. 6)");
        let long = "word ".repeat(40);
        let cut = one_line(&long);
        assert!(cut.ends_with(" ...") && cut.chars().count() <= ONE_LINE, "{cut}");
        let light = "A light toward X. [default: -0.4,0.6,1; for --style gooch -1,0.3,0.1]";
        assert_eq!(one_line(light), "A light toward X [default: -0.4,0.6,1]");
    }
}
