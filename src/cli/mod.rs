//! The `ddpp` command-line tool: JSON in, JSON (or a table) out. Kept in the library so that
//! its parsing and output are unit-tested; `src/bin/ddpp.rs` only forwards arguments.
//!
//! The command line is defined once, in [`args`] (clap's derive): parsing, `--help`, the value
//! checks, the shell completions (`ddpp completions`) and docs/cli.md (`ddpp help-markdown`)
//! come from it; `errors.rs` turns clap's refusals and the core's field names into our one-line
//! messages naming the flag and the value. The commands here only parse, call the core and print.

use clap::{ArgMatches, CommandFactory, FromArgMatches};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::config::{preset, presets, rows_of, Config, TargetKind, COLUMNS};
use crate::design::Pole;
use crate::error::{Error, Result};
use crate::studies::{table2, METRICS};

pub mod args;
mod errors;

use args::{Cli, Command, ExperimentArgs, LessonCheckArgs, LessonCommand, Seed};

/// Runs the tool on `args` (without the program name), with `read` mapping a path (or `-`)
/// to its contents and `note` receiving messages for standard error (the seeds of a
/// `--seed random` run). Returns what to print on standard output (also for `--help` and
/// `--version`).
///
/// # Errors
/// An [`Error`] whose message names the offending flag, field or argument (and its value).
pub fn main_with(args: &[String], read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str)) -> Result<String> {
    main_with_files(args, read, note, &mut |path, _| Err(std::io::Error::new(std::io::ErrorKind::Unsupported, format!("cannot write {path} here"))))
}

/// As [`main_with`], with `write` creating the files a command produces (`ddpp figures`):
/// `write(path, contents)`.
///
/// # Errors
/// As [`main_with`].
pub fn main_with_files(
    args: &[String],
    read: &dyn Fn(&str) -> std::io::Result<String>,
    note: &mut dyn FnMut(&str),
    write: &mut dyn FnMut(&str, &str) -> std::io::Result<()>,
) -> Result<String> {
    let typed = args.first().map(String::as_str).filter(|a| !a.starts_with('-'));
    let argv = std::iter::once("ddpp".to_string()).chain(args.iter().cloned());
    let matches = match Cli::command().try_get_matches_from(argv) {
        Ok(m) => m,
        Err(e) => return errors::from_clap(&e, typed),
    };
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => return errors::from_clap(&e, typed),
    };
    let Some((_, sub)) = matches.subcommand() else {
        return Err(Error::Internal("clap gave no command".into()));
    };
    dispatch(cli.command, sub, read, note, write).map_err(errors::with_flags)
}

fn dispatch(command: Command, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    match command {
        Command::Table2(a) => cmd_table2(&a),
        Command::Simulate(a) => {
            let cfg = experiment_config(&a.experiment, m, read, note)?;
            if a.csv {
                let run = crate::experiment::run(&cfg)?;
                return Ok(run.to_csv_for(&cfg).trim_end().to_string());
            }
            cmd_simulate(&cfg)
        }
        Command::Identify(a) => cmd_identify(&a, read, note, write),
        Command::Compare(a) => cmd_compare(&a, m, read, note),
        Command::Sample(a) => cmd_sample(&a),
        Command::Sweep(a) => cmd_sweep(&a, m, read, note, write),
        Command::Montecarlo(a) => cmd_montecarlo(&a, m, read, note, write),
        Command::Validate(a) => cmd_validate(&a, m, read, note, write),
        Command::Figures(a) => cmd_figures(&a, m, read, note, write),
        Command::Run(a) => to_json(&crate::experiment::run(&experiment_config(&a.experiment, m, read, note)?)?),
        Command::Report(a) => cmd_report(&a, m, read, note, write),
        Command::Lqr(a) => cmd_lqr(&a, read),
        Command::Lesson(LessonCommand::Check(a)) => cmd_lesson_check(&a, read),
        Command::Defaults => to_json(&Config::default()),
        Command::Presets => to_json(&presets()),
        Command::RobotPresets => to_json(&crate::config::robot_settings(&Config::default())?),
        Command::Completions(a) => {
            let mut script = Vec::new();
            clap_complete::generate(a.shell, &mut Cli::command(), "ddpp", &mut script);
            String::from_utf8(script).map(|s| s.trim_end().to_string()).map_err(|e| Error::Internal(format!("the completion script is not UTF-8: {e}")))
        }
        Command::HelpMarkdown => Ok(markdown()),
    }
}

/// docs/cli.md: the top-level help and every command's `--help`, exactly as `ddpp` prints them
/// (without the trailing newline, which printing adds).
pub fn markdown() -> String {
    let help = |argv: &[&str]| match Cli::command().try_get_matches_from(argv) {
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelp => e.to_string().trim_end().to_string(),
        other => format!("(no help: {other:?})"),
    };
    let mut out = String::from(
        "# The `ddpp` command line\n\n\
         <!-- Generated from the definition in src/cli/args.rs by `ddpp help-markdown`; do not edit.\n     \
         Regenerate with `cargo run -q -- help-markdown > docs/cli.md` (tests/cli.rs fails when it is stale). -->\n\n\
         Every command, as `ddpp <COMMAND> --help` prints it. A bad argument exits with status 2 and\n\
         one line `error: <flag or field> …` naming the flag and the value, clap's usage after it.\n\
         `ddpp completions bash|zsh|fish|elvish|powershell` prints a shell completion script.\n\n",
    );
    out.push_str(&format!("```text\n$ ddpp --help\n{}\n```\n", help(&["ddpp", "--help"])));
    for sub in Cli::command().get_subcommands().filter(|s| !s.is_hide_set()) {
        let name = sub.get_name();
        out.push_str(&format!("\n## ddpp {name}\n\n```text\n$ ddpp {name} --help\n{}\n```\n", help(&["ddpp", name, "--help"])));
        for inner in sub.get_subcommands().filter(|s| !s.is_hide_set()) {
            let inner = inner.get_name();
            out.push_str(&format!("\n## ddpp {name} {inner}\n\n```text\n$ ddpp {name} {inner} --help\n{}\n```\n", help(&["ddpp", name, inner, "--help"])));
        }
    }
    out.trim_end().to_string()
}

/// Reads the configuration of an experiment command: CONFIG.json, `--preset` and `--link` in
/// the order given (later ones override earlier ones), then the seeds in the order given.
fn experiment_config(a: &ExperimentArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str)) -> Result<Config> {
    enum Source<'a> {
        File(&'a str),
        Preset(&'a str),
        Link(&'a str),
    }
    let at = |id: &str| m.index_of(id).unwrap_or(0);
    let mut sources: Vec<(usize, Source)> = Vec::new();
    if let Some(p) = &a.config {
        sources.push((at("config"), Source::File(p)));
    }
    if let Some(p) = &a.preset {
        sources.push((at("preset"), Source::Preset(p)));
    }
    if let Some(l) = &a.link {
        sources.push((at("link"), Source::Link(l)));
    }
    sources.sort_by_key(|(i, _)| *i);
    let mut cfg = Config::default();
    for (_, source) in sources {
        cfg = match source {
            Source::File(path) => load_config(path, read)?,
            Source::Preset(id) => preset(id)?.config,
            Source::Link(link) => {
                let hash = link.split_once('#').map(|(_, h)| h).unwrap_or(link);
                crate::urlstate::decode_hash(hash)?.config
            }
        };
    }
    if let Some(id) = &a.robot {
        cfg = cfg.with_robot_preset(id)?;
    }
    let mut seeds: Vec<(usize, &str, Seed)> = [("seed", "--seed", a.seed), ("seed_excitation", "--seed-excitation", a.seed_excitation), ("seed_noise", "--seed-noise", a.seed_noise)]
        .into_iter()
        .filter_map(|(id, flag, s)| s.map(|s| (at(id), flag, s)))
        .collect();
    seeds.sort_by_key(|(i, _, _)| *i);
    for (_, flag, seed) in seeds {
        let pick = || match seed {
            Seed::Fixed(s) => Ok(s),
            Seed::Random => crate::rng::fresh_seed(),
        };
        match flag {
            "--seed" => {
                cfg.experiment.seeds.excitation = pick()?;
                cfg.experiment.seeds.noise = if seed == Seed::Random { pick()? } else { cfg.experiment.seeds.excitation };
            }
            "--seed-excitation" => cfg.experiment.seeds.excitation = pick()?,
            _ => cfg.experiment.seeds.noise = pick()?,
        }
        if seed == Seed::Random {
            let s = cfg.experiment.seeds;
            note(&format!("seeds: excitation {}, noise {} (reproduce with --seed-excitation {} --seed-noise {})", s.excitation, s.noise, s.excitation, s.noise));
        }
    }
    Ok(cfg)
}

/// `ddpp lesson check`: one line per step, then the claims when asked; an invalid lesson or a
/// claim that does not hold is an error.
fn cmd_lesson_check(a: &LessonCheckArgs, read: &dyn Fn(&str) -> std::io::Result<String>) -> Result<String> {
    let lesson = crate::lesson::check_lesson(&read_input(&a.file, read)?)?;
    let mut out = format!("{}: a valid lesson of {} steps\n", lesson.title, lesson.steps.len());
    for (i, s) in lesson.steps.iter().enumerate() {
        let claims = match s.claims.len() {
            0 => String::new(),
            1 => " · 1 claim".into(),
            n => format!(" · {n} claims"),
        };
        out.push_str(&format!("  {:>2}. {} ({}{claims})\n", i + 1, s.title, s.tab));
    }
    if a.claims {
        let checks = crate::lesson::evaluate(&lesson)?;
        let failed: Vec<&crate::lesson::ClaimCheck> = checks.iter().filter(|c| !c.holds).collect();
        if let Some(first) = failed.first() {
            let all: Vec<&str> = failed.iter().map(|c| c.text.as_str()).collect();
            return Err(Error::invalid(format!("step {}: claims[{}]", first.step, first.claim), format!("does not hold ({} of {} claims fail): {}", failed.len(), checks.len(), all.join("; "))));
        }
        for c in &checks {
            out.push_str(&format!("holds: {}\n", c.text));
        }
        out.push_str(&format!("every claim holds ({})", checks.len()));
    }
    Ok(out.trim_end().to_string())
}

fn to_json<T: Serialize>(v: &T) -> Result<String> {
    serde_json::to_string(v).map_err(|e| Error::Internal(e.to_string()))
}

fn read_input(path: &str, read: &dyn Fn(&str) -> std::io::Result<String>) -> Result<String> {
    read(path).map_err(|e| Error::invalid(path, format!("cannot be read: {e}")))
}

fn load_config(path: &str, read: &dyn Fn(&str) -> std::io::Result<String>) -> Result<Config> {
    Config::from_json(&read_input(path, read)?)
}

fn fmt(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{x:.2e}")
    } else {
        let digits = (3 - (a.log10().floor() as i32 + 1)).max(0) as usize;
        format!("{x:.digits$}")
    }
}

/// Four significant digits (the paper prints Table 2 to four decimals or digits).
fn fmt4(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 || !(1e-3..1e4).contains(&a) {
        return if a == 0.0 { "0".into() } else { format!("{x:.3e}") };
    }
    let digits = (4 - (a.log10().floor() as i32 + 1)).max(0) as usize;
    format!("{x:.digits$}")
}

fn cmd_table2(a: &args::Table2Args) -> Result<String> {
    let (seeds, target) = (a.seeds, a.target);
    let t = table2(seeds, target, a.threads)?;
    if a.json {
        #[derive(Serialize)]
        struct Out<'a> {
            seeds: usize,
            rows: Vec<RowOut<'a>>,
        }
        #[derive(Serialize)]
        struct RowOut<'a> {
            column: &'a str,
            metric: &'a str,
            paper: f64,
            median: f64,
            p10: f64,
            p90: f64,
        }
        let rows = t
            .rows
            .iter()
            .map(|r| RowOut { column: &r.column, metric: &r.metric, paper: r.paper, median: r.median, p10: r.p10, p90: r.p90 })
            .collect();
        return to_json(&Out { seeds: t.seeds, rows });
    }
    let labels = ["(initial)", "(a) LS", "(b) LS", "(c) TLS", "(d) TLS+PF", "(e) TLS+PF"];
    let sub = ["-", "noiseless random", "noisy random", "noisy random", "noisy random", "noisy chirp"];
    let w = 27;
    let mut out = format!(
        "Table 2 of Shwe & Yamamoto (2017): the paper's single run vs. our median [10 %, 90 %] over {seeds} seeds\n(target: {}; (initial) does not depend on the seed)\n\n",
        match target {
            TargetKind::Nominal => "nominal design",
            _ => "controllable canonical form",
        }
    );
    out.push_str(&format!("{:<7}      ", "metric"));
    for l in labels {
        out.push_str(&format!("{l:<w$}"));
    }
    out.push_str(&format!("\n{:<13}", ""));
    for l in sub {
        out.push_str(&format!("{l:<w$}"));
    }
    out.push('\n');
    for (k, metric) in METRICS.iter().enumerate() {
        let cells: Vec<_> = (0..COLUMNS.len()).map(|c| &t.rows[c * METRICS.len() + k]).collect();
        out.push_str(&format!("{metric:<7}paper "));
        for r in &cells {
            out.push_str(&format!("{:<w$}", fmt4(r.paper)));
        }
        out.push_str(&format!("\n{:<7}ours  ", ""));
        for (c, r) in cells.iter().enumerate() {
            // The (initial) column is exact: print it to the paper's digits.
            let cell = if c == 0 { fmt4(r.median) } else { format!("{} [{}, {}]", fmt(r.median), fmt(r.p10), fmt(r.p90)) };
            out.push_str(&format!("{cell:<w$}"));
        }
        out.push('\n');
    }
    let failed: usize = t.rows.iter().map(|r| r.failures).sum();
    if failed > 0 {
        out.push_str(&format!("\n{failed} cell values were excluded because the solve failed for that seed\n"));
    }
    Ok(out)
}

/// `ddpp simulate`: the experiment's data `{x, u, v, config}`; `x` holds the measured states.
/// The recording stage of the pipeline ([`crate::experiment::Lab::record`]), so the data are
/// exactly those `run` solves.
fn cmd_simulate(cfg: &Config) -> Result<String> {
    let rec = crate::experiment::Lab::new().record(cfg)?;
    #[derive(Serialize)]
    struct Out<'a> {
        x: Vec<Vec<f64>>,
        u: Vec<Vec<f64>>,
        v: Vec<Vec<f64>>,
        config: &'a Config,
    }
    let cols = |m: &DMatrix<f64>| rows_of(&m.transpose());
    to_json(&Out { x: cols(&rec.measured), u: cols(&rec.inputs), v: cols(&rec.excitation), config: cfg })
}

/// `ddpp lqr`: [`crate::design::lqr_design`] on the configuration's robot, printed as a
/// configuration patch.
fn cmd_lqr(a: &args::LqrArgs, read: &dyn Fn(&str) -> std::io::Result<String>) -> Result<String> {
    let cfg = match &a.config {
        Some(p) => load_config(p, read)?,
        None => Config::default(),
    };
    cfg.validate()?;
    let weights = crate::design::LqrWeights { q1: a.q1.0.clone(), q2: a.q2.0.clone(), r: a.r };
    to_json(&crate::design::lqr_design(&cfg.robot, cfg.nominal_inertia_divisor, cfg.sampling_period, &weights)?)
}

type Write<'a> = &'a mut dyn FnMut(&str, &str) -> std::io::Result<()>;

/// Writes `files` (`(name, SVG)`) into `dir` (of the flag `flag`) if given, noting each.
fn write_svgs<N: AsRef<str>>(dir: Option<&str>, flag: &str, files: impl FnOnce() -> std::result::Result<Vec<(N, String)>, crate::figures::FigureError>, note: &mut dyn FnMut(&str), write: Write) -> Result<()> {
    let Some(dir) = dir else {
        return Ok(());
    };
    let files = files().map_err(|e| Error::Internal(format!("drawing the figures: {}", e.message)))?;
    let mut written = Vec::new();
    for (name, svg) in files {
        let path = format!("{}/{}", dir.trim_end_matches('/'), name.as_ref());
        write(&path, &svg).map_err(|e| Error::invalid(flag, format!("cannot write {path}: {e}")))?;
        written.push(format!("{path} ({} KB)", svg.len().div_ceil(1024)));
    }
    note(&format!("wrote {}", written.join(", ")));
    Ok(())
}

fn cmd_sweep(a: &args::SweepArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    let cfg = experiment_config(&a.experiment, m, read, note)?;
    let result = match (a.prefilter_order, a.noise_scale) {
        (Some(r), _) => crate::studies::sweep_prefilter(&cfg, r.from, r.to, a.seeds, a.threads)?,
        (None, Some(r)) => crate::studies::sweep_noise(&cfg, r.low, r.high, r.steps, a.seeds, a.threads)?,
        // clap requires one of the two (args::SWEEP_AXES)
        (None, None) => return Err(Error::Internal("sweep without an axis".into())),
    };
    write_svgs(a.svg.as_deref(), "--svg", || Ok(vec![(crate::figures::compose::sweep_file_name(result.axis), crate::figures::compose::sweep_figure(&result)?)]), note, write)?;
    if a.json {
        return to_json(&result);
    }
    let (name, unit) = match result.axis {
        crate::studies::SweepAxis::PrefilterOrder => ("M", ""),
        crate::studies::SweepAxis::NoiseScale => ("noise ×", ""),
    };
    let mut out = format!(
        "{} sweep, {} seeds: median [10 %, 90 %] of δλ(Ad) (TLS+PF, and the two-step baseline with the same prefilter)\n",
        if name == "M" { "Prefilter-order" } else { "Noise-level" },
        result.seeds
    );
    out.push_str(&format!("{:>8}  {:<32}{:<32}{:<32}{:<32}\n", format!("{name}{unit}"), "TLS+PF δλ(Ad1)", "TLS+PF δλ(Ad2)", "2-step+PF δλ(Ad1)", "2-step+PF δλ(Ad2)"));
    let cell = |q: Option<crate::studies::Quantiles>| q.map(|q| format!("{} [{}, {}]", fmt(q.median), fmt(q.p10), fmt(q.p90))).unwrap_or_else(|| "–".into());
    let columns = [result.curve("TLS+PF", 0, 0), result.curve("TLS+PF", 1, 0), result.curve("2-step+PF", 0, 0), result.curve("2-step+PF", 1, 0)];
    for (i, p) in result.points.iter().enumerate() {
        let mut marks = Vec::new();
        if result.best.is_some_and(|b| (b - p.value).abs() < 1e-12) {
            marks.push("← smallest median δλ(Ad1)");
        }
        if (result.current - p.value).abs() <= 1e-9 * result.current.abs().max(1.0) {
            marks.push("(current)");
        }
        let value = if name == "M" { format!("{}", p.value as usize) } else { format!("{:.3}", p.value) };
        out.push_str(&format!(
            "{value:>8}  {:<32}{:<32}{:<32}{:<32}  {}\n",
            cell(columns[0][i]),
            cell(columns[1][i]),
            cell(columns[2][i]),
            cell(columns[3][i]),
            marks.join(" ")
        ));
    }
    Ok(out)
}

fn cmd_montecarlo(a: &args::MonteCarloArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    let cfg = experiment_config(&a.experiment, m, read, note)?;
    let (seeds, vary) = (a.seeds, a.vary);
    let r = crate::studies::montecarlo(&cfg, seeds, vary, a.threads)?;
    write_svgs(
        a.svg.as_deref(),
        "--svg",
        || {
            // the configuration's own run is "this seed"
            let run = crate::experiment::run(&cfg).ok();
            crate::figures::compose::montecarlo_figures(&r, run.as_ref(), crate::studies::is_paper_setting(&cfg))
        },
        note,
        write,
    )?;
    if a.json {
        return to_json(&r);
    }
    let names = ["δλ(Ad)", "ΔA", "ΔB", "δλ(A)", "ΔG"];
    let mut out = format!("Monte Carlo, {seeds} seeds varying the {} seed: median [10 %, 90 %] per solve\n", match vary {
        crate::studies::Vary::Noise => "noise",
        crate::studies::Vary::Excitation => "excitation",
        crate::studies::Vary::Both => "noise and excitation",
    });
    out.push_str(&format!("{:<10}", "metric"));
    for s in &r.solves {
        out.push_str(&format!("{:<30}", s.label));
    }
    out.push('\n');
    for sub in 0..2 {
        for (k, name) in names.iter().enumerate() {
            out.push_str(&format!("{:<10}", format!("{name}{}", sub + 1)));
            for s in &r.solves {
                let cell = s.subsystems.get(sub).and_then(|x| x.metrics.get(k).copied().flatten()).map(|q| format!("{} [{}, {}]", fmt(q.median), fmt(q.p10), fmt(q.p90))).unwrap_or_else(|| "–".into());
                out.push_str(&format!("{cell:<30}"));
            }
            out.push('\n');
        }
    }
    let failures: Vec<String> = r.solves.iter().flat_map(|s| s.subsystems.iter().enumerate().filter(|(_, x)| x.failures > 0).map(move |(i, x)| format!("{} sub{}: {}", s.label, i + 1, x.failures))).collect();
    if !failures.is_empty() {
        out.push_str(&format!("failed solves (excluded): {}\n", failures.join(", ")));
    }
    if !r.failed_runs.is_empty() {
        out.push_str(&format!("{} runs failed entirely, e.g. seed {}: {}\n", r.failed_runs.len(), r.failed_runs[0].0, r.failed_runs[0].1));
    }
    for note in &r.stability_notes {
        out.push_str(&format!("unstable: {note}\n"));
    }
    if !r.paper_notes.is_empty() {
        out.push_str("\nthe paper's printed values against these seeds:\n");
        for note in &r.paper_notes {
            out.push_str(&format!("  - {}\n", note.text));
        }
    }
    Ok(out)
}

/// `ddpp figures [CONFIG|-] [--preset ID] --out DIR`: Figs. 2–5 of the run as SVG files.
fn cmd_figures(a: &args::FiguresArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    let cfg = experiment_config(&a.experiment, m, read, note)?;
    let run = crate::experiment::run(&cfg)?;
    let mut wrote = String::new();
    write_svgs(Some(&a.out), "--out", || crate::figures::compose::paper_figures(&run, &cfg), &mut |t| wrote = t.to_string(), write)?;
    Ok(wrote)
}

fn cmd_validate(a: &args::ValidateArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    let cfg = experiment_config(&a.experiment, m, read, note)?;
    let settings = crate::studies::ValidationSettings { tilt_deg: a.tilt, horizon: a.horizon, bound_deg: a.bound };
    settings.validate()?;
    let run = crate::experiment::run(&cfg)?;
    let v = crate::studies::validate_gains(&cfg, &run, &settings)?;
    let selected = run.selected.clone();
    write_svgs(a.svg.as_deref(), "--svg", || Ok(vec![("validation.svg", crate::figures::compose::validation_figure(&v, &[selected.as_str()], Some(selected.as_str()), &cfg.robot)?)]), note, write)?;
    if a.json {
        return to_json(&v);
    }
    let mut out = format!(
        "Each gain on the nonlinear robot from a {}° tilt, {} s, no excitation (falls = |θb| > {}°)\n{:<12}{:<22}{:<16}{:<14}{:<22}{}\n",
        crate::error::Num(settings.tilt_deg),
        crate::error::Num(settings.horizon),
        crate::error::Num(settings.bound_deg),
        "gain",
        "verdict",
        "settling (2 %)",
        "overshoot",
        format!("peak |θb| after {} s", crate::error::Num(crate::studies::LATE_PEAK_FROM)),
        "its model says"
    );
    for r in &v.runs {
        let verdict = match (r.verdict.stays_up, r.verdict.fall_time) {
            (true, _) => "stays up".to_string(),
            (false, Some(t)) => format!("falls at t = {} s", crate::error::Sig(t, 3)),
            (false, None) => "left the simulation".to_string(),
        };
        let settle = r.verdict.settling_time.map(|t| format!("{} s", crate::error::Sig(t, 3))).unwrap_or_else(|| "–".into());
        // after a fall the swing and the peak say nothing about the controller
        let overshoot = if r.verdict.stays_up { format!("{:.1} %", r.verdict.overshoot_percent) } else { "–".into() };
        let peak = r.verdict.late_peak_deg.map_or_else(|| "–".to_string(), |p| format!("{}°", crate::error::Sig(p, 3)));
        out.push_str(&format!("{:<12}{:<22}{:<16}{:<14}{peak:<22}{}\n", r.label, verdict, settle, overshoot, crate::studies::model_reading(&r.verdict)));
    }
    for (label, why) in &v.skipped {
        out.push_str(&format!("{label:<12}no gain: {why}\n"));
    }
    Ok(out)
}

/// Applies the flags of `ddpp identify` to the request the file suggests.
fn identify_request(a: &args::IdentifyArgs, mut r: crate::identify::DatasetRequest) -> Result<crate::identify::DatasetRequest> {
    if let Some(t) = &a.states {
        r.states = t.0.clone();
    }
    if let Some(t) = &a.inputs {
        r.inputs = t.0.clone();
    }
    if let Some(t) = &a.time {
        r.time = t.0.clone();
    }
    if let Some(h) = a.sampling_period {
        r.sampling_period = Some(h);
    }
    if let Some(start) = a.start {
        r.start = start;
    }
    if let Some(length) = a.length {
        r.length = Some(length);
    }
    if let Some(method) = a.method {
        r.method = method;
    }
    if let Some(order) = a.prefilter_order {
        r.prefilter_order = order;
    }
    if let Some(p) = &a.poles {
        r.poles = Some(p.0.iter().copied().map(Pole::from_complex).collect());
        r.ad = None;
        r.bd = None;
    } else if r.states.len() != r.poles.as_ref().map(Vec::len).unwrap_or(r.states.len()) && r.ad.is_none() {
        // The suggested (or the file's own) poles do not fit the states.
        let n = r.states.len();
        let example = crate::identify::default_poles(n).iter().map(|p| crate::design::format_complex(p.to_complex())).collect::<Vec<_>>().join(",");
        let given = r.poles.as_ref().map(Vec::len).unwrap_or(0);
        return Err(if a.states.is_some() {
            Error::invalid("--poles", format!("is needed: {n} states are chosen, so {n} desired poles (e.g. --poles {example})"))
        } else {
            Error::invalid("poles", format!("lists {given} desired poles but the data have {n} states: give {n} (e.g. --poles {example})"))
        });
    }
    if let Some(target) = a.target {
        r.target = Some(target);
    }
    if let Some(noise) = &a.noise_std {
        r.noise_std = Some(noise.0.clone());
    }
    validation_flags(a, &mut r)?;
    Ok(r)
}

/// `ddpp identify FILE [flags]`: every estimator on a recorded experiment.
fn cmd_identify(a: &args::IdentifyArgs, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    let path = a.file.as_str();
    let text = read_input(path, read)?;
    let options = crate::dataset::CsvOptions { delimiter: a.delimiter };
    let name = if path == "-" { "standard input" } else { path.rsplit('/').next().unwrap_or(path) };
    let loaded = crate::identify::load(&text, name, options)?;
    let request = identify_request(a, loaded.suggestion)?;
    let other = match &a.validate {
        Some(p) => {
            let text = read_input(p, read)?;
            let other_name = p.rsplit('/').next().unwrap_or(p);
            Some(crate::identify::load(&text, other_name, options).map_err(|e| e.in_field("--validate"))?.dataset)
        }
        None => None,
    };
    let out = crate::identify::identify_with(&loaded.dataset, &request, other.as_ref(), &mut |_, _| {})?;
    write_svgs(a.svg.as_deref(), "--svg", || identify_figures(&out), note, write)?;
    if a.json {
        return to_json(&out);
    }
    Ok(identify_text(&out))
}

/// The validation figures of `ddpp identify --svg DIR`, drawn by the page's chart code
/// ([`crate::figures::from_identify::charts`], [`crate::figures::spec::svg`]): each gain's closed
/// loop on the validation model with the main solve's bootstrap cloud (`identify-closed-loops.svg`),
/// and measured against predicted on the validation data, one file per state in the state order
/// (`identify-predictions-1.svg` …; none without validation).
fn identify_figures(out: &crate::identify::IdentifyOutput) -> std::result::Result<Vec<(String, String)>, crate::figures::FigureError> {
    use crate::figures::spec::{svg, Chart};
    let charts = crate::figures::from_identify::charts(out);
    let mut loops = charts.closed_loops;
    if let Chart::PoleMap(m) = &mut loops {
        m.clouds = charts.clouds.iter().filter(|c| c.label.starts_with(&format!("bootstrap of {}:", out.label))).cloned().collect();
    }
    let mut files = vec![("identify-closed-loops.svg".to_string(), svg(&loops, 560, 600)?)];
    for (i, chart) in charts.predictions.iter().enumerate() {
        files.push((format!("identify-predictions-{}.svg", i + 1), svg(chart, 760, 320)?));
    }
    Ok(files)
}

/// The validation, bootstrap, scaling and IV flags of `ddpp identify` (clap refuses more than
/// one source of validation data: args::VALIDATION_SOURCES).
fn validation_flags(a: &args::IdentifyArgs, r: &mut crate::identify::DatasetRequest) -> Result<()> {
    use crate::identify::ValidationKind;
    let mut v = r.validation.clone().unwrap_or_default();
    let mut named = r.validation.is_some();
    if a.no_validation {
        v.kind = ValidationKind::None;
        named = true;
    }
    if a.validate.is_some() {
        v.kind = ValidationKind::File;
        named = true;
    }
    if let Some(fraction) = a.holdout {
        v.kind = ValidationKind::Holdout;
        v.fraction = fraction;
        named = true;
    }
    if let Some(part) = a.holdout_part {
        v.part = part;
    }
    if let Some(folds) = a.folds {
        v.kind = ValidationKind::Folds;
        v.folds = folds;
        named = true;
    }
    if let Some(horizon) = a.horizon {
        v.horizon = horizon;
        named = true;
    }
    if let Some(lags) = a.lags {
        v.lags = lags;
        named = true;
    }
    if a.all_models {
        v.all_models = true;
        named = true;
    }
    crate::identify::validation::check_request(&v)?;
    if named {
        r.validation = Some(v);
    }
    let mut b = r.bootstrap.clone().unwrap_or_default();
    let mut b_named = r.bootstrap.is_some();
    if let Some(resamples) = a.bootstrap {
        b.resamples = resamples;
        b_named = true;
    }
    if let Some(block) = a.block_length {
        b.block_length = Some(block);
        b_named = true;
    }
    if let Some(seed) = a.bootstrap_seed {
        b.seed = seed;
        b_named = true;
    }
    if b_named {
        r.bootstrap = Some(b);
    }
    if let Some(scaling) = a.scaling {
        r.scaling = Some(scaling);
    }
    if let Some(lag) = a.instrument_lag {
        r.instrument_lag = Some(lag);
    }
    Ok(())
}

fn matrix_text(name: &str, rows: &[Vec<f64>]) -> String {
    let cells: Vec<Vec<String>> = rows.iter().map(|r| r.iter().map(|x| fmt4(*x)).collect()).collect();
    let width = cells.iter().flatten().map(|c| c.chars().count()).max().unwrap_or(1);
    let mut out = String::new();
    for (i, r) in cells.iter().enumerate() {
        let lead = if i == 0 { format!("{name:>4} = ") } else { " ".repeat(7) };
        out.push_str(&format!("{lead}[ {} ]\n", r.iter().map(|c| format!("{c:>width$}")).collect::<Vec<_>>().join("  ")));
    }
    out
}

fn poles_text(p: &[[f64; 2]]) -> String {
    let one = |z: &[f64; 2]| {
        if z[1] == 0.0 {
            fmt4(z[0])
        } else {
            format!("{}{}{}i", fmt4(z[0]), if z[1] < 0.0 { "-" } else { "+" }, fmt4(z[1].abs()))
        }
    };
    p.iter().map(one).collect::<Vec<_>>().join(", ")
}

/// The human-readable report of `ddpp identify`.
fn identify_text(o: &crate::identify::IdentifyOutput) -> String {
    let d = &o.data;
    let mut out = format!(
        "{}: {} rows; states {}; inputs {}; window rows {} … {} (N = {}); h = {} s ({})\n",
        d.name,
        d.rows,
        d.states.join(", "),
        d.inputs.join(", "),
        d.start,
        d.start + d.length,
        d.length,
        crate::error::Num(d.sampling_period),
        d.sampling_period_source
    );
    out.push_str(&format!("target: {}, desired poles {}\n", o.target.kind.name(), poles_text(&o.target_poles)));
    let noise = &o.noise;
    if noise.std.is_empty() {
        out.push_str(&format!("noise σ: unavailable ({})\n", noise.error.clone().unwrap_or_default()));
    } else {
        let parts: Vec<String> = noise.std.iter().zip(&noise.estimated).map(|(s, e)| format!("{}{}", fmt(*s), if *e { " (estimated)" } else { "" })).collect();
        out.push_str(&format!("noise σ per state: {}", parts.join(", ")));
        if noise.mixed_std != noise.std {
            out.push_str(&format!("; mixed LS–TLS treats as noise-free the states with σ = 0 in [{}]", noise.mixed_std.iter().map(|s| fmt(*s)).collect::<Vec<_>>().join(", ")));
        }
        out.push('\n');
        if let Some(est) = &noise.estimate {
            out.push_str(&format!("  estimated by the {} ({} iterations{})\n", est.method, est.iterations, if est.converged { "" } else { ", not converged" }));
        }
    }
    out.push_str(&format!("\nmain solve {} (prefilter order M = {}):\n", o.label, o.prefilter_order));
    for (name, m) in [("F", &o.f), ("T", &o.t), ("Â", &o.a), ("B̂", &o.b)] {
        out.push_str(&matrix_text(name, m));
    }
    out.push_str(&format!("eig(Â + B̂F) = {}\neig(Â)      = {}\n", poles_text(&o.closed_loop_poles), poles_text(&o.model_poles)));
    out.push_str(&format!(
        "residual RMS per state: {}; cond(Χ) = {}, cond(T) = {}\n",
        o.residuals.rms.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", "),
        fmt(o.diagnostics.condition_x),
        fmt(o.diagnostics.condition_t)
    ));
    if let Some(i) = &o.informativity {
        out.push_str(&format!(
            "\ninformativity: rank [X0P2; U0] = {} of the n + m = {} needed (cond {}); input persistently exciting of order {} (tested to depth {}); at least N = {} transitions needed\n",
            i.regressor_rank,
            i.regressor_rank_needed,
            fmt(i.regressor_condition),
            i.excitation_order,
            i.excitation_depth_tested,
            i.minimum_length
        ));
    }
    if !o.warnings.is_empty() {
        out.push_str("warnings:\n");
        for w in &o.warnings {
            out.push_str(&format!("  - {w}\n"));
        }
    }
    let rows: Vec<[String; 5]> = o
        .estimators
        .iter()
        .map(|e| {
            let mark = if e.selected { "*" } else { " " };
            match &e.outcome {
                Some(x) => [
                    format!("{mark}{}", e.label),
                    poles_text(&x.model_poles),
                    x.residual_rms.iter().map(|v| fmt(*v)).collect::<Vec<_>>().join(" "),
                    fmt(x.model_difference),
                    fmt(x.condition_t),
                ],
                None => [format!("{mark}{}", e.label), format!("failed: {}", e.error.clone().unwrap_or_default()), String::new(), String::new(), String::new()],
            }
        })
        .collect();
    let head = ["solve".to_string(), "eig(Â)".into(), "residual RMS per state".into(), "Δ[Â B̂] rel.".into(), "cond(T)".into()];
    let widths: Vec<usize> = (0..5)
        .map(|c| rows.iter().filter(|r| !r[1].starts_with("failed") || c == 0).map(|r| r[c].chars().count()).chain([head[c].chars().count()]).max().unwrap_or(0) + 2)
        .collect();
    out.push_str("\nevery estimator (* = the main solve; Δ[Â B̂] rel. = distance of its model from the main solve's, relative to the main model's size):\n");
    for r in std::iter::once(&head).chain(rows.iter()) {
        if r[1].starts_with("failed") {
            out.push_str(&format!("{:<w$}{}\n", r[0], r[1], w = widths[0]));
            continue;
        }
        for (c, cell) in r.iter().enumerate() {
            out.push_str(&format!("{cell:<w$}", w = widths[c]));
        }
        out.push('\n');
    }
    if let Some(s) = &o.equilibration {
        out.push_str(&format!(
            "TLS, Mixed and W-TLS were solved on equilibrated data (every channel scaled to unit RMS: states × [{}], inputs × [{}]) and are reported in the original units; --scaling none for the paper's unscaled TLS\n",
            s.states.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", "),
            s.inputs.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(", ")
        ));
    }
    out.push_str(&validation_text(o));
    out.lines().map(str::trim_end).collect::<Vec<_>>().join("\n").trim_end().to_string()
}

/// A table with left-aligned columns.
fn table_text(head: &[String], rows: &[Vec<String>]) -> String {
    let cols = head.len();
    let widths: Vec<usize> = (0..cols).map(|c| rows.iter().map(|r| r.get(c).map(|x| x.chars().count()).unwrap_or(0)).chain([head[c].chars().count()]).max().unwrap_or(0) + 2).collect();
    let mut out = String::new();
    for r in std::iter::once(head).chain(rows.iter().map(Vec::as_slice)) {
        for (c, cell) in r.iter().enumerate() {
            out.push_str(&format!("{cell:<w$}", w = widths.get(c).copied().unwrap_or(0)));
        }
        out.push('\n');
    }
    out
}

/// The validation, bootstrap, recommendation and advice of `ddpp identify`, in words.
fn validation_text(o: &crate::identify::IdentifyOutput) -> String {
    let mut out = String::new();
    let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    match &o.validation {
        Some(v) => {
            out.push_str(&format!("\nvalidation on {}\n", v.description));
            out.push_str(&format!("  validation models: {}; credible models of the fitted data: {}\n", v.models.len(), if v.credible.is_empty() { "none".into() } else { v.credible.join(", ") }));
            let head: Vec<String> = [
                "solve".to_string(),
                "fit 1-step %".into(),
                format!("fit {}-step %", v.horizon),
                "free run %".into(),
                "residuals".into(),
                "ρ on validation model".into(),
                "verdict".into(),
            ]
            .to_vec();
            let rows: Vec<Vec<String>> = o
                .estimators
                .iter()
                .map(|e| {
                    let mark = if e.selected { "*" } else { " " };
                    let val = e.validation.as_ref();
                    let fits = val.and_then(|x| x.fits.as_ref());
                    let radius: Vec<f64> = val.map(|x| x.closed_loops.iter().filter(|l| l.model.starts_with("the validation model")).map(|l| l.closed_loop.spectral_radius).collect()).unwrap_or_default();
                    vec![
                        format!("{mark}{}", e.label),
                        fits.map(|f| format!("{:.1}", mean(&f.one_step))).unwrap_or_else(|| "–".into()),
                        fits.map(|f| format!("{:.1}", mean(&f.k_step))).unwrap_or_else(|| "–".into()),
                        fits.and_then(|f| f.free_run.as_ref()).map(|f| format!("{:.1}", mean(f))).unwrap_or_else(|| if fits.is_some() { "unstable model".into() } else { "–".into() }),
                        val.and_then(|x| x.whiteness.as_ref()).map(|w| if w.white { "white".to_string() } else { "coloured".into() }).unwrap_or_else(|| "–".into()),
                        if radius.is_empty() { "–".into() } else { radius.iter().map(|r| fmt(*r)).collect::<Vec<_>>().join(" ") },
                        match (&e.verdict, &e.error) {
                            (Some(v), _) if v.stable => "stable".into(),
                            (Some(v), _) => format!("UNSTABLE on {}", v.unstable_on.len()),
                            (None, Some(_)) => "failed".into(),
                            _ => "–".into(),
                        },
                    ]
                })
                .collect();
            out.push_str(&table_text(&head, &rows));
            out.push_str("  fit = 100 (1 − ‖y − ŷ‖/‖y − ȳ‖) on the validation data with models fitted without them; residuals: whiteness of the one-step residuals beyond lag 1 (99 %); ρ: spectral radius of eig(A_v + B_v F) on each validation model (one per fold)\n");
        }
        None => {
            if let Some(note) = &o.validation_note {
                out.push_str(&format!("\n{note}\n"));
            }
        }
    }
    if let Some(b) = &o.bootstrap {
        out.push_str(&format!(
            "\nbootstrap: {} resamples of {} blocks of {} rows (seed {}){}; each resample's gain on {}\n",
            b.resamples,
            b.blocks,
            b.block_length,
            b.seed,
            if b.requested > b.resamples { format!(", fewer than the {} asked to bound the work for this many unknowns", b.requested) } else { String::new() },
            b.reference
        ));
        let head: Vec<String> = ["solve".to_string(), "ρ median [10 %, 90 %]".into(), "unstable".into(), "max |λ − p| median".into()].to_vec();
        let rows: Vec<Vec<String>> = b
            .estimators
            .iter()
            .map(|s| {
                vec![
                    s.label.clone(),
                    s.radius.map(|q| format!("{} [{}, {}]", fmt(q.median), fmt(q.p10), fmt(q.p90))).unwrap_or_else(|| "–".into()),
                    if s.solved > 0 { format!("{:.0} %", 100.0 * s.unstable_fraction) } else { "–".into() },
                    s.pole_error.map(|q| fmt(q.median)).unwrap_or_else(|| "–".into()),
                ]
            })
            .collect();
        out.push_str(&table_text(&head, &rows));
    }
    out.push_str(&format!("\nrecommended: {}\n", o.recommendation.reason));
    if !o.advice.is_empty() {
        out.push_str("advice:\n");
        for a in &o.advice {
            out.push_str(&format!("  - {}\n    try: {}\n", a.message, a.remedy));
        }
    }
    out
}

/// `ddpp report`: the handout of [`crate::figures::report::build`], written to `--out`. The
/// link it shows starts with the address of `--link` when that is a page's `http(s)` address.
fn cmd_report(a: &args::ReportArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str), write: Write) -> Result<String> {
    let cfg = experiment_config(&a.experiment, m, read, note)?;
    let mut request = crate::figures::report::ReportRequest::new(cfg);
    request.preset = match &a.experiment.link {
        Some(link) => crate::urlstate::decode_hash(link.split_once('#').map_or(link.as_str(), |(_, h)| h))?.preset_id.or_else(|| a.experiment.preset.clone()),
        None => a.experiment.preset.clone(),
    };
    request.link = a.experiment.link.clone();
    if a.validate {
        request.validation = Some(crate::studies::ValidationSettings { tilt_deg: a.tilt, horizon: a.horizon, bound_deg: a.bound });
    }
    if let Some(k) = a.montecarlo {
        request.montecarlo = Some(crate::studies::montecarlo(&request.config, k, a.vary, a.threads)?);
    }
    let html = crate::figures::report::build(&request)?;
    write(&a.out, &html).map_err(|e| Error::invalid("--out", format!("cannot write {}: {e}", a.out)))?;
    Ok(format!("wrote {} ({} KB)", a.out, html.len().div_ceil(1024)))
}

/// `ddpp compare`: every estimator on the robot over many seeds.
fn cmd_compare(a: &args::CompareArgs, m: &ArgMatches, read: &dyn Fn(&str) -> std::io::Result<String>, note: &mut dyn FnMut(&str)) -> Result<String> {
    let cfg = experiment_config(&a.experiment, m, read, note)?;
    let vary = a.vary;
    let r = crate::studies::compare(&cfg, a.seeds, vary, a.threads)?;
    if a.json {
        return to_json(&r);
    }
    let names = ["δλ(Ad)", "ΔA", "ΔB", "δλ(A)", "ΔG"];
    let mut out = format!(
        "Every estimator on the robot, {} seeds varying the {} seed{}: median [10 %, 90 %]; +PF = prefilter of order M = {}\n",
        r.seeds,
        match vary {
            crate::studies::Vary::Noise => "noise",
            crate::studies::Vary::Excitation => "excitation",
            crate::studies::Vary::Both => "noise and the excitation",
        },
        if vary == crate::studies::Vary::Both { "s" } else { "" },
        r.prefilter_order
    );
    for sub in 0..2 {
        out.push_str(&format!("\nsubsystem {}\n{:<12}", sub + 1, "solve"));
        for (k, name) in names.iter().enumerate() {
            out.push_str(&format!("{:<28}", format!("{name}{}", sub + 1)));
            let _ = k;
        }
        out.push_str("failed\n");
        for s in &r.solves {
            out.push_str(&format!("{:<12}", s.label));
            let summary = s.subsystems.get(sub);
            for k in 0..names.len() {
                let cell = summary.and_then(|x| x.metrics.get(k).copied().flatten()).map(|q| format!("{} [{}, {}]", fmt(q.median), fmt(q.p10), fmt(q.p90))).unwrap_or_else(|| "–".into());
                out.push_str(&format!("{cell:<28}"));
            }
            out.push_str(&format!("{}\n", summary.map(|x| x.failures).unwrap_or(0)));
        }
    }
    // Which solve has the smallest median of each metric.
    out.push_str("\nsmallest median:");
    for sub in 0..2 {
        for (k, name) in names.iter().enumerate() {
            let best = r
                .solves
                .iter()
                .filter_map(|s| s.subsystems.get(sub).and_then(|x| x.metrics.get(k).copied().flatten()).map(|q| (s.label.as_str(), q.median)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((label, _)) = best {
                out.push_str(&format!(" {name}{}: {label};", sub + 1));
            }
        }
    }
    if !r.failed_runs.is_empty() {
        out.push_str(&format!("\n{} runs failed entirely, e.g. seed {}: {}", r.failed_runs.len(), r.failed_runs[0].0, r.failed_runs[0].1));
    }
    Ok(out.trim_end_matches(';').to_string())
}

/// `ddpp sample robot|two-mass|rig [--truth]`: the sample records of `www/samples/`.
fn cmd_sample(a: &args::SampleArgs) -> Result<String> {
    use args::SampleName;
    let which = a.name;
    let truth = a.truth;
    match which {
        SampleName::Robot if !truth => Ok(crate::samples::robot_csv()?.trim_end().to_string()),
        SampleName::Robot => Err(Error::invalid("--truth", "is for two-mass and rig only (the robot's true model is in the run: ddpp run)")),
        SampleName::TwoMass => {
            let r = crate::samples::TwoMass::default().record()?;
            if truth {
                serde_json::to_string_pretty(&r.truth).map_err(|e| Error::Internal(e.to_string()))
            } else {
                Ok(r.csv.trim_end().to_string())
            }
        }
        SampleName::Rig => {
            let r = crate::samples::rig_sample()?;
            if truth {
                serde_json::to_string_pretty(&r.truth).map_err(|e| Error::Internal(e.to_string()))
            } else {
                Ok(r.csv.trim_end().to_string())
            }
        }
    }
}
