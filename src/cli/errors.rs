//! From clap's errors and the core's field names to our one-line refusals: `error: <flag or
//! field> <what is wrong, with the value>` first, usage (if any) on later lines.

use clap::error::{ContextKind, ContextValue, ErrorKind};

use super::args::{SWEEP_AXES, VALIDATION_SOURCES};
use crate::error::{Error, Result};

/// The core's neutral field names and the flags that set them, for messages: the core names
/// its fields for every caller (the page shows the same errors), the command line names its
/// flags.
const FLAGS: &[(&str, &str)] = &[
    ("seeds", "--seeds"),
    ("threads", "--threads"),
    ("sweep.prefilterOrder", "--prefilter-order"),
    ("sweep.noiseScale", "--noise-scale"),
    ("validation.fraction", "--holdout"),
    ("validation.folds", "--folds"),
    // the k-step horizon of `identify` and the simulated time of `validate`: one flag name
    ("validation.horizon", "--horizon"),
    ("validation.lags", "--lags"),
    ("validation.tiltDeg", "--tilt"),
    ("validation.boundDeg", "--bound"),
    ("bootstrap.resamples", "--bootstrap"),
    ("bootstrap.blockLength", "--block-length"),
    ("instrumentLag", "--instrument-lag"),
    ("lqr.q1", "--q1"),
    ("lqr.q2", "--q2"),
    ("lqr.r", "--r"),
    ("link", "--link"),
];

/// Arguments that exclude each other, in the order their refusal names them (the later one
/// "cannot be combined with" the earlier one), and why.
const EXCLUSIVE: [(&[&str], &str); 2] = [(&VALIDATION_SOURCES, "choose one source of validation data"), (&SWEEP_AXES, "sweep one setting at a time")];

/// Required arguments whose absence needs more than "is required": the argument as clap
/// displays it (through [`field_of`]), the name the refusal gives it, and what it says.
const REQUIRED: [(&str, &str, &str); 4] = [
    ("--prefilter-order", "--prefilter-order", "or --noise-scale is required (e.g. --prefilter-order 1..20, --noise-scale 0.1..10:13)"),
    ("--out", "--out", "is required: the directory to write fig2-noise.svg … fig5-poles.svg into"),
    ("file.csv|file.json|-", "FILE", "is missing: ddpp identify FILE.csv|FILE.json|- [flags]"),
    ("sample", "sample", "needs a name: robot, two-mass or rig"),
];

/// The flag of a core field (the field itself when no flag sets it).
pub(super) fn flag_of(field: &str) -> &str {
    FLAGS.iter().find(|(f, _)| *f == field).map(|(_, flag)| *flag).unwrap_or(field)
}

/// Renames the field of an [`Error::Invalid`] to its flag.
pub(super) fn with_flags(e: Error) -> Error {
    match e {
        Error::Invalid { field, message } => Error::invalid(flag_of(&field), message),
        other => other,
    }
}

/// clap's answer as ours: help and version requests are output (`Ok`), everything else an
/// [`Error::Invalid`] naming the flag and the value. `command` is the subcommand typed, if any.
pub(super) fn from_clap(e: &clap::Error, command: Option<&str>) -> Result<String> {
    let text = |kind: ContextKind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        Some(ContextValue::Strings(v)) => v.first().cloned(),
        Some(ContextValue::StyledStr(s)) => Some(s.to_string()),
        _ => None,
    };
    let usage = || {
        let more = match command {
            Some(c) => format!("ddpp {c} --help"),
            None => "ddpp --help".into(),
        };
        format!("\n\n{}\n\nFor more information, try '{more}'.", text(ContextKind::Usage).unwrap_or_default())
    };
    let arg = text(ContextKind::InvalidArg).unwrap_or_default();
    let value = text(ContextKind::InvalidValue).unwrap_or_default();
    Err(match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => return Ok(e.to_string().trim_end().to_string()),
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => Error::invalid("command", format!("is missing\n{}", e.to_string().trim_end())),
        ErrorKind::InvalidSubcommand => {
            let sub = text(ContextKind::InvalidSubcommand).unwrap_or_default();
            let tip = text(ContextKind::SuggestedSubcommand).map(|s| format!(" (did you mean {s}?)")).unwrap_or_default();
            Error::invalid("command", format!("\"{}\" is unknown{tip}{}", crate::dataset::shorten(&sub), usage()))
        }
        ErrorKind::UnknownArgument => {
            let tip = text(ContextKind::SuggestedArg).map(|s| format!(" (did you mean {s}?)")).unwrap_or_default();
            Error::invalid("argument", format!("\"{}\" is not understood{tip}{}", crate::dataset::shorten(&arg), usage()))
        }
        ErrorKind::ValueValidation => {
            let message = std::error::Error::source(e).map(ToString::to_string).unwrap_or_else(|| format!("is not valid (got \"{}\")", crate::dataset::shorten(&value)));
            Error::invalid(field_of(&arg), message)
        }
        ErrorKind::InvalidValue if value.is_empty() => Error::invalid(field_of(&arg), "needs a value"),
        ErrorKind::InvalidValue => {
            let valid: Vec<String> = match e.get(ContextKind::ValidValue) {
                Some(ContextValue::Strings(v)) => v.clone(),
                _ => Vec::new(),
            };
            let valid: Vec<&str> = valid.iter().map(String::as_str).collect();
            Error::invalid(field_of(&arg), format!("must be {} (got \"{}\")", super::args::either(&valid), crate::dataset::shorten(&value)))
        }
        ErrorKind::ArgumentConflict => {
            let (a, b) = (field_of(&arg), field_of(&text(ContextKind::PriorArg).unwrap_or_default()));
            let id = |flag: &str| flag.trim_start_matches("--").replace('-', "_");
            match EXCLUSIVE.iter().find_map(|(group, why)| Some((group.iter().position(|g| *g == id(&a))?, group.iter().position(|g| *g == id(&b))?, why))) {
                Some((i, j, why)) => {
                    let (later, earlier) = if i > j { (a, b) } else { (b, a) };
                    Error::invalid(later, format!("cannot be combined with {earlier}: {why}"))
                }
                None => Error::invalid(a, format!("cannot be combined with {b}")),
            }
        }
        ErrorKind::MissingRequiredArgument => {
            let shown = field_of(&arg);
            let required = REQUIRED.iter().filter(|(f, _, _)| !(*f == "--out" && command == Some("report")));
            let (field, why) = required
                .chain(&[("--out", "--out", "is required: the HTML file to write (--out FILE.html)")])
                .find(|(f, _, _)| *f == shown).map(|(_, field, why)| (field.to_string(), why.to_string())).unwrap_or_else(|| (shown, "is required".into()));
            Error::invalid(field, format!("{why}{}", usage()))
        }
        _ => {
            let rendered = e.to_string();
            let first = rendered.lines().next().unwrap_or("").trim_start_matches("error: ").to_string();
            Error::invalid("argument", format!("{first}{}", usage()))
        }
    })
}

/// The flag or positional an argument's display names: `--seeds <K>` → `--seeds`,
/// `<SAMPLE>` → `sample`, a group `<--prefilter-order <FROM..TO>|--noise-scale …>` → its first.
fn field_of(display: &str) -> String {
    let d = display.trim_start_matches('<');
    if d.starts_with('-') {
        return d.split([' ', '=', '|', '>']).next().unwrap_or(d).to_string();
    }
    d.trim_start_matches('[').trim_end_matches("...").trim_end_matches(['>', ']']).to_lowercase()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn displays_name_their_flag_or_positional() {
        assert_eq!(field_of("--seeds <K>"), "--seeds");
        assert_eq!(field_of("--json"), "--json");
        assert_eq!(field_of("<SAMPLE>"), "sample");
        assert_eq!(field_of("[SAMPLE]"), "sample");
        assert_eq!(field_of("<--prefilter-order <FROM..TO>|--noise-scale <LOW..HIGH[:STEPS]>>"), "--prefilter-order");
    }

    #[test]
    fn every_core_field_maps_to_a_flag_once() {
        for (i, (field, flag)) in FLAGS.iter().enumerate() {
            assert!(flag.starts_with("--") && !field.starts_with('-'), "{field} → {flag}");
            assert!(FLAGS[..i].iter().all(|(f, _)| f != field), "{field} twice");
        }
        assert_eq!(flag_of("experiment.window.length"), "experiment.window.length");
    }
}
