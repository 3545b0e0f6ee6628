//! The command line, defined once (clap's derive): parsing, `--help`, the value checks, the
//! shell completions (`ddpp completions`) and docs/cli.md (`ddpp help-markdown`) all come from
//! these types, their doc comments and their value parsers.
//!
//! Each value parser says what is wrong in our words, without the flag (`must be a whole number
//! from 1 to 10000 (got "0")`); `errors.rs` puts the flag in front. Ranges that depend on
//! the data or the configuration (a window's length, a fold count) stay with the core, which
//! checks them for the page as well.

use std::ffi::OsStr;

use clap::builder::{PossibleValue, TypedValueParser};
use clap::{ArgGroup, Args, Parser, Subcommand, ValueHint};

use crate::dataset::{shorten, Delimiter};
use crate::design::LqrWeights;
use crate::error::Num;
use crate::identify::{IdentifyTarget, ScalingKind};
use crate::linalg::C64;
use crate::records::Part;
use crate::solver::Method;
use crate::studies::{ValidationSettings, Vary};

/// Arguments of `ddpp identify` that exclude each other: one source of validation data.
pub(super) const VALIDATION_SOURCES: [&str; 4] = ["validate", "holdout", "folds", "no_validation"];
/// Arguments of `ddpp sweep` that exclude each other (and one is needed): the swept setting.
pub(super) const SWEEP_AXES: [&str; 2] = ["prefilter_order", "noise_scale"];

/// ddpp — data-driven pole placement (Shwe & Yamamoto 2017)
///
/// Simulates the paper's robot, identifies gains and models from its data or from your own
/// records, and runs the studies of the page (Table 2, Monte Carlo, sweeps, validation on the
/// nonlinear robot). JSON in, JSON or a table out; `ddpp <COMMAND> --help` for each command.
#[derive(Debug, Parser)]
#[command(name = "ddpp", version = crate::VERSION, args_override_self = true, term_width = HELP_WIDTH, after_long_help = CONFIG_HELP)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The width the help is wrapped to, whatever the terminal (docs/cli.md is the same help).
const HELP_WIDTH: usize = 100;

/// How the experiment commands read their configuration.
const CONFIG_HELP: &str = "\
CONFIG.json holds any subset of the configuration (missing fields take the paper's defaults,
`ddpp defaults` prints them all); '-' reads standard input. CONFIG.json, --preset and --link
apply in the order given, later ones overriding earlier ones; then --robot; the seeds apply last.";

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Table 2 of the paper: its single run against our median [10 %, 90 %] over K seeds
    Table2(Table2Args),
    /// The experiment's data as JSON {x, u, v, config}
    ///
    /// x holds the measured states, u the inputs and v the excitation: the very data `ddpp run`
    /// solves.
    #[command(after_long_help = CONFIG_HELP)]
    Simulate(SimulateArgs),
    /// F, T, A, B of a recorded experiment by every estimator, with the informativity of the data
    ///
    /// FILE is a CSV with a header row (columns by name) or JSON {x0, u0, ad, bd | poles, target,
    /// method, prefilterOrder, noiseStd, start, length, samplingPeriod}. The flags override what
    /// the file suggests. Each gain is validated on data it was not fitted to, its spread is
    /// bootstrapped, and one is recommended, with advice in words.
    Identify(Box<IdentifyArgs>),
    /// Every estimator, without and with the prefilter, on the robot over K seeds
    ///
    /// Median [10 %, 90 %] of δλ(Ad), ΔA, ΔB, δλ(A) and ΔG per solve; by default both seeds vary,
    /// as in Table 2.
    #[command(after_long_help = CONFIG_HELP)]
    Compare(CompareArgs),
    /// The sample records of www/samples/ (CSV)
    Sample(SampleArgs),
    /// Median and 10–90 % band over seeds as the prefilter order or the noise level moves
    ///
    /// The same seeds at every value. Give exactly one of --prefilter-order and --noise-scale.
    #[command(after_long_help = CONFIG_HELP)]
    Sweep(SweepArgs),
    /// Every solve's metrics over K seeds
    #[command(after_long_help = CONFIG_HELP)]
    Montecarlo(MonteCarloArgs),
    /// Each identified gain on the nonlinear robot from a tilt
    ///
    /// No excitation and no noise: whether each gain keeps the robot up, its settling time, its
    /// overshoot, its peak |θb| after 1 s, and whether the model it was designed on predicts
    /// what the robot does ("the model says it is fine, the robot falls").
    #[command(after_long_help = CONFIG_HELP)]
    Validate(ValidateArgs),
    /// Figs. 2–5 of the run as SVG: fig2-noise.svg … fig5-poles.svg
    #[command(after_long_help = CONFIG_HELP)]
    Figures(FiguresArgs),
    /// The full pipeline, result as JSON
    #[command(after_long_help = CONFIG_HELP)]
    Run(RunArgs),
    /// A handout: one self-contained HTML file of the setting
    ///
    /// The link that reproduces the setting, its configuration, Table 2 with the paper's values,
    /// Figs. 2–5 as inline SVG and the diagnostics; with --montecarlo and --validate also the
    /// Monte Carlo summary and every gain on the nonlinear robot. The same file as the page's
    /// "Download report" for the same setting. It loads nothing and prints on A4 or Letter.
    #[command(after_long_help = CONFIG_HELP)]
    Report(ReportArgs),
    /// LQR gains on the nominal model and their closed-loop poles, as a config patch
    ///
    /// Discrete LQR with diagonal weights, the paper's design step (Sec. 4.2): the defaults
    /// reproduce the initial gains of eq. (64). The output {desiredPoles, initialGain} is a
    /// configuration for `ddpp run -`.
    Lqr(LqrArgs),
    /// Lessons for a lecture in the page (docs/lessons.md)
    #[command(subcommand)]
    Lesson(LessonCommand),
    /// Print the default configuration (JSON)
    Defaults,
    /// Print the Table 2 presets (JSON)
    Presets,
    /// Print the robot presets (JSON): parameters, the initial gain each runs with, and its source
    ///
    /// `config` when the default initial gain (eq. (64)) stabilises the preset, `lqr` when an LQR
    /// gain was designed on the preset's nominal model instead (the weights of `ddpp lqr`).
    RobotPresets,
    /// Print a shell completion script
    ///
    /// For example `ddpp completions bash > ~/.local/share/bash-completion/completions/ddpp`,
    /// `ddpp completions zsh > ~/.zfunc/_ddpp` or
    /// `ddpp completions fish > ~/.config/fish/completions/ddpp.fish`.
    Completions(CompletionsArgs),
    /// Print docs/cli.md: every command's help as Markdown
    #[command(hide = true)]
    HelpMarkdown,
}

/// `ddpp lesson`'s commands.
#[derive(Debug, Subcommand)]
pub enum LessonCommand {
    /// Check a lesson file: its format, every step's setting against the link's allow-list, and
    /// (with --claims) every claim against the numbers its step computes
    ///
    /// Prints one line per step; an error names the step and the field
    /// (`step 3: setting.experiment.noiseScale …`) and exits with status 2.
    Check(LessonCheckArgs),
}

/// `ddpp lesson check`.
#[derive(Debug, Args)]
pub struct LessonCheckArgs {
    /// The lesson (JSON; '-' reads standard input)
    #[arg(value_name = "FILE.json", value_hint = ValueHint::FilePath)]
    pub file: String,
    /// Also run every step's setting and check its claims (a step's Monte Carlo takes longer)
    #[arg(long)]
    pub claims: bool,
}

/// Where an experiment command's configuration comes from, and its seeds.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// A configuration file (JSON, any subset of the fields); '-' reads standard input
    #[arg(value_name = "CONFIG.json|-", value_hint = ValueHint::FilePath)]
    pub config: Option<String>,
    /// Start from a Table 2 preset
    #[arg(long, value_name = "ID", value_parser = OneOf::new(|| crate::config::COLUMNS.to_vec(), preset_id))]
    pub preset: Option<String>,
    /// A setting copied from the page's address bar (the whole address or its #hash)
    #[arg(long, value_name = "URL#HASH")]
    pub link: Option<String>,
    /// Run on a robot preset (paper, heavier, smaller-wheels, taller; `ddpp robot-presets` lists
    /// them): its Table 1 parameters, applied after CONFIG.json, --preset and --link, and an LQR
    /// gain designed for it when the initial gain does not stabilise it
    #[arg(long, value_name = "ID", value_parser = OneOf::new(|| crate::robot::PRESET_IDS.to_vec(), robot_preset_id))]
    pub robot: Option<String>,
    /// The excitation and the noise seed; random draws fresh ones and prints them on standard error
    #[arg(long, value_name = "N|random", value_parser = seed, allow_hyphen_values = true)]
    pub seed: Option<Seed>,
    /// The excitation seed alone (N or random)
    #[arg(long, value_name = "N", value_parser = seed, allow_hyphen_values = true)]
    pub seed_excitation: Option<Seed>,
    /// The noise seed alone (N or random)
    #[arg(long, value_name = "N", value_parser = seed, allow_hyphen_values = true)]
    pub seed_noise: Option<Seed>,
}

/// `ddpp table2`.
#[derive(Debug, Args)]
pub struct Table2Args {
    /// Seeds 0 … K−1, each run on all six presets
    #[arg(long, value_name = "K", default_value_t = 100, value_parser = seed_count, allow_hyphen_values = true)]
    pub seeds: usize,
    /// The target (Ad, Bd): the controllable canonical form of the desired poles, or the nominal design
    #[arg(long, value_name = "KIND", default_value = "canonical", value_parser = OneOf::new(|| vec!["canonical", "nominal"], table2_target))]
    pub target: crate::config::TargetKind,
    /// Threads to use (default: every core; the numbers do not depend on it)
    #[arg(long, value_name = "N", value_parser = thread_count, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// JSON instead of the table
    #[arg(long)]
    pub json: bool,
}

/// `ddpp simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// The page's CSV export of the run instead (time, states, measured, u, v, noise)
    #[arg(long)]
    pub csv: bool,
}

/// `ddpp run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
}

/// `ddpp report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// The HTML file to write
    #[arg(long, value_name = "FILE.html", required = true, value_hint = ValueHint::FilePath)]
    pub out: String,
    /// Also a Monte Carlo over K seeds (as `ddpp montecarlo --seeds K`)
    #[arg(long, value_name = "K", value_parser = seed_count, allow_hyphen_values = true)]
    pub montecarlo: Option<usize>,
    /// Which seed the Monte Carlo varies
    #[arg(long, value_name = "SEED", default_value = "noise", requires = "montecarlo", value_parser = OneOf::new(|| vec!["noise", "excitation", "both"], vary))]
    pub vary: Vary,
    /// Also every gain on the nonlinear robot (as `ddpp validate`)
    #[arg(long)]
    pub validate: bool,
    /// Initial tilt of the body θb(0) of the validation, degrees
    #[arg(long, value_name = "DEG", default_value_t = ValidationSettings::default().tilt_deg, requires = "validate", value_parser = number, allow_hyphen_values = true)]
    pub tilt: f64,
    /// Simulated time of the validation, seconds
    #[arg(long, value_name = "S", default_value_t = ValidationSettings::default().horizon, requires = "validate", value_parser = number, allow_hyphen_values = true)]
    pub horizon: f64,
    /// The robot falls when |θb| passes this bound, degrees
    #[arg(long, value_name = "DEG", default_value_t = ValidationSettings::default().bound_deg, requires = "validate", value_parser = number, allow_hyphen_values = true)]
    pub bound: f64,
    /// Threads of the Monte Carlo (default: every core; the numbers do not depend on it)
    #[arg(long, value_name = "N", value_parser = thread_count, allow_hyphen_values = true)]
    pub threads: Option<usize>,
}

/// `ddpp compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// Number of seeds K
    #[arg(long, value_name = "K", default_value_t = 200, value_parser = seed_count, allow_hyphen_values = true)]
    pub seeds: usize,
    /// Which seed the runs vary
    #[arg(long, value_name = "SEED", default_value = "both", value_parser = OneOf::new(|| vec!["noise", "excitation", "both"], vary))]
    pub vary: Vary,
    /// Threads to use (default: every core; the numbers do not depend on it)
    #[arg(long, value_name = "N", value_parser = thread_count, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// JSON instead of the tables
    #[arg(long)]
    pub json: bool,
}

/// `ddpp sweep`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("axis").args(SWEEP_AXES).required(true)))]
pub struct SweepArgs {
    /// Sweep the prefilter order M from FROM to TO (whole numbers, e.g. 1..20)
    #[arg(long, value_name = "FROM..TO", value_parser = order_range, allow_hyphen_values = true)]
    pub prefilter_order: Option<OrderRange>,
    /// Sweep a factor on every noise level over STEPS values spaced logarithmically (default 9), e.g. 0.1..10:13
    #[arg(long, value_name = "LOW..HIGH[:STEPS]", value_parser = noise_range, allow_hyphen_values = true)]
    pub noise_scale: Option<NoiseRange>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// Number of seeds K at every value
    #[arg(long, value_name = "K", default_value_t = 100, value_parser = seed_count, allow_hyphen_values = true)]
    pub seeds: usize,
    /// Threads to use (default: every core; the numbers do not depend on it)
    #[arg(long, value_name = "N", value_parser = thread_count, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// JSON instead of the table
    #[arg(long)]
    pub json: bool,
    /// Also write sweep-prefilter.svg or sweep-noise.svg into DIR
    #[arg(long, value_name = "DIR", value_hint = ValueHint::DirPath)]
    pub svg: Option<String>,
}

/// `ddpp montecarlo`.
#[derive(Debug, Args)]
pub struct MonteCarloArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// Number of seeds K
    #[arg(long, value_name = "K", default_value_t = 200, value_parser = seed_count, allow_hyphen_values = true)]
    pub seeds: usize,
    /// Which seed the runs vary
    #[arg(long, value_name = "SEED", default_value = "noise", value_parser = OneOf::new(|| vec!["noise", "excitation", "both"], vary))]
    pub vary: Vary,
    /// Threads to use (default: every core; the numbers do not depend on it)
    #[arg(long, value_name = "N", value_parser = thread_count, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// JSON instead of the table
    #[arg(long)]
    pub json: bool,
    /// Also write montecarlo.svg and montecarlo-poles.svg into DIR
    #[arg(long, value_name = "DIR", value_hint = ValueHint::DirPath)]
    pub svg: Option<String>,
}

/// `ddpp validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// Initial tilt of the body θb(0), degrees
    #[arg(long, value_name = "DEG", default_value_t = ValidationSettings::default().tilt_deg, value_parser = number, allow_hyphen_values = true)]
    pub tilt: f64,
    /// Simulated time, seconds
    #[arg(long, value_name = "S", default_value_t = ValidationSettings::default().horizon, value_parser = number, allow_hyphen_values = true)]
    pub horizon: f64,
    /// The robot falls when |θb| passes this bound, degrees
    #[arg(long, value_name = "DEG", default_value_t = ValidationSettings::default().bound_deg, value_parser = number, allow_hyphen_values = true)]
    pub bound: f64,
    /// JSON instead of the table
    #[arg(long)]
    pub json: bool,
    /// Also write validation.svg into DIR
    #[arg(long, value_name = "DIR", value_hint = ValueHint::DirPath)]
    pub svg: Option<String>,
}

/// `ddpp figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub experiment: ExperimentArgs,
    /// The directory to write fig2-noise.svg … fig5-poles.svg into
    #[arg(long, value_name = "DIR", required = true, value_hint = ValueHint::DirPath)]
    pub out: String,
}

/// `ddpp lqr`.
#[derive(Debug, Args)]
pub struct LqrArgs {
    /// A configuration file for the robot and the sampling period (JSON); '-' reads standard input
    #[arg(value_name = "CONFIG.json|-", value_hint = ValueHint::FilePath)]
    pub config: Option<String>,
    /// diag(Q1): the weights of θw, θb, θ̇w, θ̇b of subsystem 1 (4 numbers ≥ 0)
    #[arg(long, value_name = "W,W,W,W", default_value_t = Weights(LqrWeights::default().q1), value_parser = weights, allow_hyphen_values = true)]
    pub q1: Weights,
    /// diag(Q2): the weights of φ, φ̇ of subsystem 2 (2 numbers ≥ 0)
    #[arg(long, value_name = "W,W", default_value_t = Weights(LqrWeights::default().q2), value_parser = weights, allow_hyphen_values = true)]
    pub q2: Weights,
    /// R: the weight of each subsystem's input (> 0)
    #[arg(long, value_name = "R", default_value_t = LqrWeights::default().r, value_parser = weight, allow_hyphen_values = true)]
    pub r: f64,
}

/// `ddpp sample`.
#[derive(Debug, Args)]
pub struct SampleArgs {
    /// Which record: the robot run, the two-mass system or the encoder rig
    #[arg(value_name = "SAMPLE", value_parser = OneOf::new(|| vec!["robot", "two-mass", "rig"], sample_name))]
    pub name: SampleName,
    /// The true model (JSON) of two-mass or of rig instead of the record
    #[arg(long)]
    pub truth: bool,
}

/// `ddpp completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell
    #[arg(value_name = "SHELL", value_parser = OneOf::new(|| SHELLS.iter().map(|(n, _)| *n).collect(), shell))]
    pub shell: clap_complete::Shell,
}

/// `ddpp identify`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("validation_source").args(VALIDATION_SOURCES)))]
pub struct IdentifyArgs {
    /// The record: CSV with a header row, or JSON; '-' reads standard input
    #[arg(value_name = "FILE.csv|FILE.json|-", value_hint = ValueHint::FilePath)]
    pub file: String,
    /// The state columns, by name
    #[arg(long, value_name = "COL,COL,…", value_parser = names, help_heading = "Data")]
    pub states: Option<Names>,
    /// The input columns, by name
    #[arg(long, value_name = "COL,…", value_parser = names, help_heading = "Data")]
    pub inputs: Option<Names>,
    /// The time column (none: no time column)
    #[arg(long, value_name = "COL", value_parser = time_column, help_heading = "Data")]
    pub time: Option<TimeColumn>,
    /// The sampling period h, seconds (instead of the one the time column gives)
    #[arg(long = "h", value_name = "SECONDS", value_parser = seconds, allow_hyphen_values = true, help_heading = "Data")]
    pub sampling_period: Option<f64>,
    /// The CSV delimiter (default: detected from the header)
    #[arg(long, value_name = "DELIMITER", value_parser = OneOf::new(|| vec!["comma", "semicolon", "tab"], delimiter), help_heading = "Data")]
    pub delimiter: Option<Delimiter>,
    /// The first row of the window
    #[arg(long, value_name = "I", value_parser = count, allow_hyphen_values = true, help_heading = "Data")]
    pub start: Option<usize>,
    /// The window's number of transitions N
    #[arg(long, value_name = "N", value_parser = count, allow_hyphen_values = true, help_heading = "Data")]
    pub length: Option<usize>,
    /// σ of the measurement noise per state, ? to estimate one
    #[arg(long, value_name = "S,S,…", value_parser = noise_std, allow_hyphen_values = true, help_heading = "Data")]
    pub noise_std: Option<NoiseStd>,
    /// The desired closed-loop poles, complex ones as a+bi
    #[arg(long, value_name = "P,P,…", value_parser = poles, allow_hyphen_values = true, help_heading = "Solve")]
    pub poles: Option<Poles>,
    /// The main solve's estimator
    #[arg(long, value_name = "METHOD", value_parser = OneOf::new(|| crate::solver::METHODS.iter().map(|m| m.name()).collect(), method), help_heading = "Solve")]
    pub method: Option<Method>,
    /// The prefilter order M
    #[arg(long, value_name = "M", value_parser = count, allow_hyphen_values = true, help_heading = "Solve")]
    pub prefilter_order: Option<usize>,
    /// The target (Ad, Bd): the canonical form of the poles, or the model the data give (explicit targets come from a JSON input)
    #[arg(long, value_name = "KIND", value_parser = OneOf::new(|| vec!["canonical", "data"], identify_target), help_heading = "Solve")]
    pub target: Option<IdentifyTarget>,
    /// TLS, Mixed and W-TLS on data scaled to unit RMS per channel (equilibrate) or as recorded (none, the paper's)
    #[arg(long, value_name = "SCALING", value_parser = OneOf::new(|| vec!["none", "equilibrate"], scaling), help_heading = "Solve")]
    pub scaling: Option<ScalingKind>,
    /// The instrumental-variable solve's lag, samples
    #[arg(long, value_name = "L", value_parser = count, allow_hyphen_values = true, help_heading = "Solve")]
    pub instrument_lag: Option<usize>,
    /// Validate on a second record (same columns)
    #[arg(long, value_name = "FILE", value_hint = ValueHint::FilePath, help_heading = "Validation")]
    pub validate: Option<String>,
    /// Validate on a held-out fraction of the window, e.g. 0.3
    #[arg(long, value_name = "FRACTION", value_parser = fraction, allow_hyphen_values = true, help_heading = "Validation")]
    pub holdout: Option<f64>,
    /// Which end of the window is held out
    #[arg(long, value_name = "PART", value_parser = OneOf::new(|| vec!["first", "last"], holdout_part), help_heading = "Validation")]
    pub holdout_part: Option<Part>,
    /// Validate by K-fold cross-validation over the window
    #[arg(long, value_name = "K", value_parser = count, allow_hyphen_values = true, help_heading = "Validation")]
    pub folds: Option<usize>,
    /// No validation
    #[arg(long, help_heading = "Validation")]
    pub no_validation: bool,
    /// The k of the k-step-ahead fit, samples
    #[arg(long, value_name = "K", value_parser = count, allow_hyphen_values = true, help_heading = "Validation")]
    pub horizon: Option<usize>,
    /// Lags of the residuals' whiteness test
    #[arg(long, value_name = "L", value_parser = count, allow_hyphen_values = true, help_heading = "Validation")]
    pub lags: Option<usize>,
    /// Check each gain on every validation model, not only the credible ones
    #[arg(long, help_heading = "Validation")]
    pub all_models: bool,
    /// Block-bootstrap resamples (0: none)
    #[arg(long, value_name = "B", value_parser = count, allow_hyphen_values = true, help_heading = "Bootstrap")]
    pub bootstrap: Option<usize>,
    /// Rows per bootstrap block (default: from the data)
    #[arg(long, value_name = "ROWS", value_parser = count, allow_hyphen_values = true, help_heading = "Bootstrap")]
    pub block_length: Option<usize>,
    /// The bootstrap's seed
    #[arg(long, value_name = "N", value_parser = bootstrap_seed, allow_hyphen_values = true, help_heading = "Bootstrap")]
    pub bootstrap_seed: Option<u32>,
    /// Also write identify-closed-loops.svg and identify-predictions-1.svg … (one per state) into DIR
    #[arg(long, value_name = "DIR", value_hint = ValueHint::DirPath)]
    pub svg: Option<String>,
    /// JSON instead of the report
    #[arg(long)]
    pub json: bool,
}

/// A seed given on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// This seed.
    Fixed(u32),
    /// A fresh seed, drawn when the configuration is read.
    Random,
}

/// `--prefilter-order FROM..TO`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OrderRange {
    /// First order.
    pub from: usize,
    /// Last order (included).
    pub to: usize,
}

/// `--noise-scale LOW..HIGH[:STEPS]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseRange {
    /// Smallest factor.
    pub low: f64,
    /// Largest factor.
    pub high: f64,
    /// Number of factors.
    pub steps: usize,
}

/// Non-negative weights, comma-separated.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights(pub Vec<f64>);

impl std::fmt::Display for Weights {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0.iter().map(|w| Num(*w).to_string()).collect::<Vec<_>>().join(","))
    }
}

/// Column names, comma-separated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names(pub Vec<String>);

/// `--time COL` (`None` for `--time none`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TimeColumn(pub Option<String>);

/// Desired poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Poles(pub Vec<C64>);

/// σ per state, `None` where it is to be estimated.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseStd(pub Vec<Option<f64>>);

/// The records of `ddpp sample`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleName {
    /// www/samples/robot-run.csv.
    Robot,
    /// www/samples/two-mass.csv.
    TwoMass,
    /// www/samples/rig.csv.
    Rig,
}

/// The shells `ddpp completions` writes for.
const SHELLS: [(&str, clap_complete::Shell); 5] = [
    ("bash", clap_complete::Shell::Bash),
    ("zsh", clap_complete::Shell::Zsh),
    ("fish", clap_complete::Shell::Fish),
    ("elvish", clap_complete::Shell::Elvish),
    ("powershell", clap_complete::Shell::PowerShell),
];

/// A value parser for one of a few names: checks with `parse` (our message, which may accept
/// aliases such as `,` for comma) and offers `names` to the help and the shell completions.
#[derive(Clone)]
struct OneOf<T> {
    names: fn() -> Vec<&'static str>,
    parse: fn(&str) -> Result<T, String>,
}

impl<T> OneOf<T> {
    fn new(names: fn() -> Vec<&'static str>, parse: fn(&str) -> Result<T, String>) -> Self {
        OneOf { names, parse }
    }
}

impl<T: Clone + Send + Sync + 'static> TypedValueParser for OneOf<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &clap::Command, arg: Option<&clap::Arg>, value: &OsStr) -> Result<T, clap::Error> {
        self.parse.parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new((self.names)().into_iter().map(PossibleValue::new)))
    }
}

/// `or`-joined names for messages: `a or b`, `a, b or c`.
pub(super) fn either(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

fn seed_count(s: &str) -> Result<usize, String> {
    let max = crate::studies::MAX_SEEDS;
    match s.parse::<usize>() {
        Ok(k) if (1..=max).contains(&k) => Ok(k),
        _ => Err(format!("must be a whole number from 1 to {max} (got \"{s}\")")),
    }
}

fn thread_count(s: &str) -> Result<usize, String> {
    let max = crate::studies::parallel::MAX_THREADS;
    match s.parse::<usize>() {
        Ok(t) if (1..=max).contains(&t) => Ok(t),
        _ => Err(format!("must be a whole number from 1 to {max} (got \"{s}\")")),
    }
}

fn seed(t: &str) -> Result<Seed, String> {
    if t == "random" {
        return Ok(Seed::Random);
    }
    t.parse::<u32>().map(Seed::Fixed).map_err(|_| format!("must be a whole number from 0 to 4294967295, or random (got \"{t}\")"))
}

fn bootstrap_seed(t: &str) -> Result<u32, String> {
    t.trim().parse::<u32>().map_err(|_| format!("must be a whole number from 0 to 4294967295 (got \"{}\")", shorten(t)))
}

fn count(t: &str) -> Result<usize, String> {
    t.trim().parse::<usize>().map_err(|_| format!("must be a whole number (got \"{}\")", shorten(t)))
}

fn number(t: &str) -> Result<f64, String> {
    t.parse::<f64>().map_err(|_| format!("must be a number (got \"{t}\")"))
}

fn seconds(t: &str) -> Result<f64, String> {
    t.trim().parse::<f64>().map_err(|_| format!("must be a number of seconds (got \"{}\")", shorten(t)))
}

fn fraction(t: &str) -> Result<f64, String> {
    t.trim().parse::<f64>().map_err(|_| format!("must be a fraction between 0 and 1, e.g. 0.3 (got \"{}\")", shorten(t)))
}

fn robot_preset_id(id: &str) -> Result<String, String> {
    crate::robot::preset(id).map(|_| id.to_string()).map_err(|e| message_of(&e))
}

fn preset_id(id: &str) -> Result<String, String> {
    crate::config::preset(id).map(|_| id.to_string()).map_err(|e| message_of(&e))
}

fn table2_target(t: &str) -> Result<crate::config::TargetKind, String> {
    match t {
        "canonical" => Ok(crate::config::TargetKind::Canonical),
        "nominal" => Ok(crate::config::TargetKind::Nominal),
        other => Err(format!("must be canonical or nominal (got \"{other}\")")),
    }
}

fn identify_target(t: &str) -> Result<IdentifyTarget, String> {
    match t.trim() {
        "canonical" => Ok(IdentifyTarget::Canonical),
        "data" => Ok(IdentifyTarget::Data),
        other => Err(format!("must be canonical or data (got \"{}\"); explicit targets come from a JSON input", shorten(other))),
    }
}

fn vary(t: &str) -> Result<Vary, String> {
    Vary::parse(t, "").map_err(|e| message_of(&e))
}

fn delimiter(t: &str) -> Result<Delimiter, String> {
    Delimiter::parse(t, "").map_err(|e| message_of(&e))
}

fn method(t: &str) -> Result<Method, String> {
    let t = t.trim();
    crate::solver::METHODS
        .iter()
        .copied()
        .find(|m| m.name() == t)
        .ok_or_else(|| format!("must be one of {} (got \"{}\")", crate::solver::METHODS.map(|m| m.name()).join(", "), shorten(t)))
}

fn holdout_part(t: &str) -> Result<Part, String> {
    match t.trim() {
        "first" => Ok(Part::First),
        "last" => Ok(Part::Last),
        other => Err(format!("must be first or last (got \"{}\")", shorten(other))),
    }
}

fn scaling(t: &str) -> Result<ScalingKind, String> {
    match t.trim() {
        "none" => Ok(ScalingKind::None),
        "equilibrate" => Ok(ScalingKind::Equilibrate),
        other => Err(format!("must be none or equilibrate (got \"{}\")", shorten(other))),
    }
}

fn sample_name(t: &str) -> Result<SampleName, String> {
    match t {
        "robot" => Ok(SampleName::Robot),
        "two-mass" => Ok(SampleName::TwoMass),
        "rig" => Ok(SampleName::Rig),
        other => Err(format!("must be robot, two-mass or rig (got \"{}\")", shorten(other))),
    }
}

fn shell(t: &str) -> Result<clap_complete::Shell, String> {
    SHELLS
        .iter()
        .find(|(name, _)| *name == t)
        .map(|(_, s)| *s)
        .ok_or_else(|| format!("must be {} (got \"{}\")", either(&SHELLS.map(|(n, _)| n)), shorten(t)))
}

/// A comma-separated list of column names (empty entries dropped).
fn names(t: &str) -> Result<Names, String> {
    Ok(Names(t.split(',').map(|t| t.trim().to_string()).filter(|t| !t.is_empty()).collect()))
}

fn time_column(t: &str) -> Result<TimeColumn, String> {
    Ok(TimeColumn(Some(t.trim().to_string()).filter(|s| !s.is_empty() && s != "none")))
}

fn poles(t: &str) -> Result<Poles, String> {
    crate::design::parse_poles(t, "").map(Poles).map_err(|e| message_of(&e))
}

fn noise_std(t: &str) -> Result<NoiseStd, String> {
    t.split(',')
        .map(|v| match v.trim() {
            "?" | "est" | "estimate" => Ok(None),
            x => x.parse::<f64>().map(Some).map_err(|_| format!("must be numbers or ? (estimate), one per state (got \"{}\")", shorten(x))),
        })
        .collect::<Result<_, _>>()
        .map(NoiseStd)
}

/// Splits `FROM..TO[:STEPS]` (also `FROM..=TO`).
fn range_parts(text: &str) -> Result<(&str, &str, Option<&str>), String> {
    let bad = || format!("must look like FROM..TO (with :STEPS for --noise-scale), e.g. 1..20 or 0.1..10:13 (got \"{text}\")");
    let (range, steps) = match text.split_once(':') {
        Some((r, s)) => (r, Some(s.trim())),
        None => (text, None),
    };
    let (a, b) = range.split_once("..").ok_or_else(bad)?;
    let b = b.trim().trim_start_matches('=');
    if a.trim().is_empty() || b.is_empty() {
        return Err(bad());
    }
    Ok((a.trim(), b, steps))
}

fn order_range(text: &str) -> Result<OrderRange, String> {
    let (a, b, steps) = range_parts(text)?;
    let bad = || format!("must be whole numbers FROM..TO, e.g. 1..20 (got \"{text}\")");
    if steps.is_some() {
        return Err(bad());
    }
    Ok(OrderRange { from: a.parse().map_err(|_| bad())?, to: b.parse().map_err(|_| bad())? })
}

fn noise_range(text: &str) -> Result<NoiseRange, String> {
    let (a, b, steps) = range_parts(text)?;
    let bad = || format!("must be numbers LOW..HIGH[:STEPS], e.g. 0.1..10:13 (got \"{text}\")");
    Ok(NoiseRange {
        low: a.parse().map_err(|_| bad())?,
        high: b.parse().map_err(|_| bad())?,
        steps: match steps {
            Some(t) => t.parse().map_err(|_| bad())?,
            None => 9,
        },
    })
}

/// Comma-separated numbers. How many, and their signs, are the design's rule
/// ([`LqrWeights::validate`], which the page meets too).
fn weights(text: &str) -> Result<Weights, String> {
    text.split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map(Weights)
        .map_err(|_| format!("must be comma-separated numbers (got \"{}\")", shorten(text)))
}

/// A number; its sign is the design's rule, as for [`weights`].
fn weight(text: &str) -> Result<f64, String> {
    text.trim().parse::<f64>().map_err(|_| format!("must be a number (got \"{}\")", shorten(text)))
}

/// The message of a core error without its field (the flag takes the field's place).
fn message_of(e: &crate::error::Error) -> String {
    match e {
        crate::error::Error::Invalid { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_definition_passes_clap_s_own_checks() {
        Cli::command().debug_assert();
    }

    #[test]
    fn the_lists_name_what_the_parsers_accept() {
        for m in crate::solver::METHODS {
            assert_eq!(method(m.name()), Ok(m));
        }
        for (name, _) in SHELLS {
            assert!(shell(name).is_ok(), "{name}");
        }
        assert_eq!(shell("tcsh").unwrap_err(), "must be bash, zsh, fish, elvish or powershell (got \"tcsh\")");
        for id in crate::config::COLUMNS {
            assert_eq!(preset_id(id).as_deref(), Ok(id));
        }
    }

    #[test]
    fn ranges_read_as_before() {
        assert_eq!(order_range("1..=20"), Ok(OrderRange { from: 1, to: 20 }));
        assert_eq!(noise_range("0.1..10:13"), Ok(NoiseRange { low: 0.1, high: 10.0, steps: 13 }));
        assert_eq!(noise_range("0.5..2").map(|r| r.steps), Ok(9));
        assert!(order_range("1..3:4").unwrap_err().starts_with("must be whole numbers FROM..TO"));
        assert!(order_range("x").unwrap_err().starts_with("must look like FROM..TO"));
        assert!(noise_range("1..2:x").unwrap_err().starts_with("must be numbers LOW..HIGH[:STEPS]"));
    }

    #[test]
    fn weights_print_as_they_parse() {
        let w = Weights(LqrWeights::default().q1);
        assert_eq!(w.to_string(), "10,50,0,0");
        assert_eq!(weights(&w.to_string()), Ok(w));
        assert_eq!(weights("1,x").unwrap_err(), "must be comma-separated numbers (got \"1,x\")");
        assert_eq!(weight("x").unwrap_err(), "must be a number (got \"x\")");
    }
}
