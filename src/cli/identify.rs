//! The options of `furuta identify` and the parsers of its typed values.

use super::LogFormatArgs;
use clap::Args;
use std::path::PathBuf;

/// Options of `furuta identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Rig logs (CSV, or Level 5 MAT files: `*.mat` or `--mat`). Several logs share the physical parameters; each has its own initial state.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
    /// Stages to run: `ls` (least squares), `cls` (+ consistent least squares), `oe` (+ output error).
    #[arg(long, default_value = "oe", value_parser = method_names())]
    pub method: furuta_ident::Method,
    /// Known values, e.g. `m1=0.038,L0=0.1414` (these are also fixed); for drive logs also the
    /// drive's `km`, `Rm`.
    #[arg(long, value_name = "NAME=VALUE,…")]
    pub known: Option<String>,
    /// Integer sample delays (0 to 3) of drive logs, NAME=SAMPLES,…: `voltage` (or
    /// `current_command`) = d: the command logged at row k is applied from t_(k+d) on;
    /// `current` = d: row k logs the motor current of row k − d. E.g. `voltage=1,current=1`.
    /// Default: estimated over 0 to 3 samples: their sum from a logged current (the current
    /// equation of a voltage drive, the loop's current run from the commands of a current
    /// drive), the input delay from the arm equation (the input delay alone without a current);
    /// or the --params file's `input_delay`, `current_delay` where it gives them (as
    /// --params-out writes them). For torque logs `tau` = d, −1 to 3: the torque logged at row k acts from t_(k+d) on (−1:
    /// it acted on [t_(k−1), t_k), as FMPy's result files record an input); default estimated
    /// over −1 to 3 from the arm equation of stage 1, the logged alignment (0) kept unless
    /// another leaves 1 % less residual.
    #[arg(long, value_name = "NAME=SAMPLES,…", allow_hyphen_values = true)]
    pub delay: Option<String>,
    /// Parameter file (TOML) with known values and the starting point; for logs of a current or
    /// voltage drive, one of that drive (its km, Rm, wc start the fit, its i_max, v_max are the
    /// rig's limits), e.g. resources/rigs/qube-servo-2.toml, resources/rigs/table1-current.toml.
    /// A given Lm > 0 is held at 0 by the fit (the quasi-static motor, with a note on the sample
    /// of current delay it shows as) and kept in the result and --params-out. Its encoders
    /// (`cpr0`, `cpr1` [lines]) are the logs' resolution where the logs state none.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Parameters to fit besides the default I0,J1,l1,b0,fc0,b1,fc1 (e.g. `m1`). Drive logs add
    /// the drive's own: km [N·m/A] and Rm [Ω] of a voltage drive with a logged current (Rm alone
    /// without one), km of a current drive, and its loop bandwidth wc [rad/s] where the file's
    /// wc > 0 (wc = 0, the ideal loop, stays ideal).
    #[arg(long, value_name = "NAMES")]
    pub free: Option<String>,
    /// Optional model terms to fit, comma-separated: `spring` (an arm spring k0 [N·m/rad] about
    /// θ0 = 0, a cable's pull), `bias` (a constant torque tau_bias [N·m] on the arm), `stribeck`
    /// (static friction fs0, fs1 [N·m] falling to fc0, fc1 over the speeds vs0, vs1 [rad/s]).
    /// Each starts from the --params file's value (0: off). On arm-locked logs only the
    /// pendulum's fs1, vs1. `furuta select` tells which terms the logs support.
    #[arg(long, value_name = "TERMS", value_parser = parse_terms)]
    pub terms: Option<furuta_ident::terms::Terms>,
    /// Parameters to keep fixed at their given values (e.g. `fc1,b1`); for drive logs also the
    /// drive's `km` or `Rm`, held at the parameter file's value.
    #[arg(long, value_name = "NAMES")]
    pub fix: Option<String>,
    /// Shooting horizons of the output-error stage [s], shortest first (e.g. `0.3,1`).
    #[arg(long, value_name = "S,…", allow_hyphen_values = true)]
    pub horizons: Option<String>,
    /// Unlogged disturbance torque on the arm that the fit allows between shooting segments:
    /// `none` (the segments join exactly), `auto` (estimated from the logs, the default) or
    /// its standard deviation per sample [N·m] (e.g. `5e-4`).
    #[arg(long, value_name = "none|auto|N·m", allow_hyphen_values = true, value_parser = ProcessNoiseParser)]
    pub process_noise: Option<furuta_ident::oe::ProcessNoise>,
    /// Each log's pendulum zero offset c1 [rad], θ1 as logged = θ1 + c1: `auto` (estimated per
    /// log in every stage, the default: an encoder counts from wherever it was zeroed, so its
    /// count edges sit at any phase to the hanging rest), `none` (the log's zero is exact) or a
    /// value in rad given for every log (e.g. `0.0087`, half a degree). The arm needs none: θ0
    /// enters no torque.
    #[arg(long, value_name = "auto|none|RAD", allow_hyphen_values = true, value_parser = parse_theta1_offset)]
    pub theta1_offset: Option<furuta_ident::Theta1OffsetMode>,
    /// Iteration limit of each horizon's Levenberg–Marquardt solve of the output-error stage. A
    /// fit that reaches it has not converged: its status says so, it exits 3 and writes no
    /// --params-out.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_iterations: u64,
    /// Write the fit as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the fitted parameters as a parameter file for `simulate --params` and `fmu --params`:
    /// the whole rig, every key of --params the fit did not estimate kept (encoders, the drive,
    /// its limits and Lm, eps), the drive logs' delays as `input_delay`, `current_delay` [samples].
    #[arg(long, value_name = "FILE")]
    pub params_out: Option<PathBuf>,
    /// Plot measured and simulated angles and their errors of every log, each log's panels
    /// titled with its path (SVG, or PNG by extension; may be repeated). Up to 4 logs share one
    /// figure, one under the other; more get a figure each, named after FILE with the log's
    /// number and name (fit.png → fit-1-run_a.png, fit-2-run_b.png, …).
    #[arg(long, value_name = "FILE")]
    pub plot: Vec<PathBuf>,
    /// Profile likelihood of these fitted parameters (e.g. `fc1,b1`), a drive's km, Rm or wc
    /// among them where the fit of drive logs estimates them: each one's 95 % interval from the
    /// likelihood ratio (χ²₁ = 3.84), in the table and the JSON (`interval95`). Each point of a
    /// profile is a refit of the output-error stage (the default method), through the drive for
    /// drive logs. A parameter the fit does not estimate on its own (km of a voltage log without
    /// a logged current) is skipped with a note; the fit and its outputs are written.
    #[arg(long, value_name = "NAMES")]
    pub profile: Option<String>,
    /// Plot the likelihood-ratio statistic of each --profile parameter against its value, with
    /// the 3.84 line and the interval (SVG, or PNG by extension).
    #[arg(long, value_name = "FILE")]
    pub plot_profile: Option<PathBuf>,
    /// No progress display.
    #[arg(short, long)]
    pub quiet: bool,
    /// How the logs are laid out.
    #[command(flatten)]
    pub format: LogFormatArgs,
}

/// Options of `furuta select`: those of `furuta identify` (its --terms the candidates'
/// terms, all three by default) and the held-out logs.
#[derive(Debug, Args)]
pub struct SelectArgs {
    /// Held-out rig logs that each candidate's fit predicts (read as the fitted logs are): the
    /// choice is the best prediction of these.
    #[arg(long = "validate", required = true, num_args = 1.., value_name = "LOG")]
    pub held_out: Vec<PathBuf>,
    /// The fit's options, as `furuta identify` takes them; --terms gives the terms whose every
    /// combination is a candidate (default `spring,bias,stribeck`: eight candidates), --json the
    /// candidates' table and --params-out the chosen candidate's parameter file.
    #[command(flatten)]
    pub identify: IdentifyArgs,
}

/// The values of `--method`: the identification's method names, each read as its [`furuta_ident::Method`].
fn method_names() -> impl clap::builder::TypedValueParser<Value = furuta_ident::Method> {
    use clap::builder::TypedValueParser;
    use furuta_ident::Method;
    clap::builder::PossibleValuesParser::new(Method::ALL.map(Method::name))
        .try_map(|name| Method::from_name(&name).ok_or("not a method name"))
}

/// `--process-noise`: `none`, `auto` or a standard deviation [N·m], read by
/// [`furuta_ident::oe::ProcessNoise`]'s `FromStr`; a bad value is the program's own error line
/// (`error: --process-noise: …`), not clap's `invalid value` wording.
#[derive(Clone)]
struct ProcessNoiseParser;

impl clap::builder::TypedValueParser for ProcessNoiseParser {
    type Value = furuta_ident::oe::ProcessNoise;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<Self::Value, clap::Error> {
        let text = clap::builder::StringValueParser::new().parse_ref(cmd, arg, value)?;
        text.parse()
            .map_err(|e| clap::Error::raw(clap::error::ErrorKind::ValueValidation, format!("--process-noise: {e}\n")))
    }
}

/// `--terms`: a comma-separated list of model terms.
pub(crate) fn parse_terms(text: &str) -> Result<furuta_ident::terms::Terms, String> {
    furuta_ident::terms::Terms::parse(text)
}

/// `--theta1-offset`: `auto`, `none` or a value in rad.
fn parse_theta1_offset(text: &str) -> Result<furuta_ident::Theta1OffsetMode, String> {
    text.parse()
}
