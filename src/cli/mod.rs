//! Command-line options (clap derive): the program and its subcommands here, the options of
//! `identify` in [`identify`] and the log layout every log-reading command shares in
//! [`log_format`].

mod identify;
mod log_format;

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

pub use identify::{IdentifyArgs, SelectArgs};
pub use log_format::LogFormatArgs;

/// The Furuta pendulum test-bed: an FMI 2.0 Co-Simulation and Model Exchange FMU of the rig, its
/// simulation, and the identification of its parameters from logs.
#[derive(Debug, Parser)]
#[command(name = "furuta", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once; boxing would only obscure the options
pub enum Command {
    /// The whole story on built-in defaults: the FMU, the paper's experiment and its figure,
    /// a synthetic rig log, its identification, identified against true parameters.
    Demo(DemoArgs),
    /// Write the FMI 2.0 Co-Simulation and Model Exchange FMU (modelDescription.xml + binaries/linux64/Furuta.so).
    Fmu(FmuArgs),
    /// Simulate an open-loop torque pulse (the paper's experiment by default), or the rig under a
    /// controller (LQR, swing-up), and write CSV.
    Simulate(SimulateArgs),
    /// Identify I0, J1, l1 and the joint friction from rig logs, and a drive's km, Rm (voltage)
    /// or km, wc (current loop) from drive logs.
    Identify(IdentifyArgs),
    /// Which optional model terms (arm spring, bias torque, Stribeck friction) the logs support:
    /// fit every candidate set, predict held-out logs with each, and choose the best prediction
    /// (ties by BIC).
    Select(SelectArgs),
    /// Write a synthetic rig log: chosen parameters, excitation, encoders, noise.
    Synth(SynthArgs),
    /// Design the excitation that identifies chosen parameters best within the rig's limits
    /// (from the Cramér–Rao bound) and write it as a `t,tau` table (a drive rig's command as
    /// `t,voltage` or `t,current_command`).
    Design(DesignArgs),
    /// Plot trajectories (θ0, θ1, τ or a drive's input and current over time) from CSV files, as SVG or PNG.
    Plot(PlotArgs),
    /// Write a self-contained HTML page that shows the rig moving in 3-D (one or two trajectories).
    Animate(AnimateArgs),
    /// Linearize the model at an equilibrium or any state: A, B, C, D, eigenvalues, controllability;
    /// the input is the rig's drive command (torque, current command or voltage).
    Linearize(LinearizeArgs),
    /// How well given parameters predict rig logs they were not fitted on (prediction and
    /// free-run NRMSE, with only the logs' states estimated): cross-validation of a fit.
    Validate(ValidateArgs),
    /// Derive a parameter file (I0, L0, m1, l1, J1) from the rig's geometry: the arm and the
    /// pendulum as rods or tubes, hub and rotor inertias, point masses.
    RigParams(RigParamsArgs),
}

/// Options of `furuta rig-params`.
#[derive(Debug, Args)]
pub struct RigParamsArgs {
    /// Geometry file (TOML, SI units): `[arm]` and `[pendulum]` with `length` [m], `mass` [kg]
    /// or `density` [kg/m³], optional `outer_diameter`/`inner_diameter` [m], `axis` ("end" or
    /// "centre"), `[arm] pivot` [m] (L0); `[[arm.point_mass]]`/`[[pendulum.point_mass]]` with
    /// `mass` [kg] and `distance` [m]; top-level `rotor_inertia`, `hub_inertia` [kg·m²] and `g`
    /// [m/s²] (e.g. resources/rigs/table1-geometry.toml).
    #[arg(value_name = "GEOMETRY.toml")]
    pub geometry: PathBuf,
    /// The parameter file to write (for `simulate`, `fmu`, `identify`, `validate` --params);
    /// standard output if absent or `-`.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Options of `furuta validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Rig logs (CSV or MAT), read as `identify` reads them.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
    /// The parameters to validate (TOML, e.g. written by `identify --params-out`); for logs of a
    /// current or voltage drive, a file of that drive (its km, Rm, limits).
    #[arg(long, value_name = "FILE")]
    pub params: PathBuf,
    /// Integer sample delays (0 to 3) of drive logs, as `identify --delay` takes them (e.g.
    /// `voltage=1,current=1`); default the --params file's `input_delay`, `current_delay` (the
    /// delays `identify --params-out` found), else none.
    #[arg(long, value_name = "NAME=SAMPLES,…")]
    pub delay: Option<String>,
    /// Write the fit quality as JSON: `{"fit": {…}, "logs": [{"path", "fit"}, …]}`, each `fit`
    /// with the keys of `identify`'s.
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
    /// How the logs are laid out.
    #[command(flatten)]
    pub format: LogFormatArgs,
}

/// Options of `furuta linearize`.
#[derive(Debug, Args)]
pub struct LinearizeArgs {
    /// Parameter file (TOML); Table I when absent.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Where: `upright` (all zero), `hanging` (theta1 = pi), or NAME=VALUE,… over
    /// theta0, omega0, theta1, omega1 and the input (tau, or the drive's voltage /
    /// current_command; the rest as upright). A drive's motor current, where it is a state
    /// (wc > 0, Lm > 0), is at its equilibrium for that state and input.
    #[arg(long, default_value = "upright", value_name = "STATE")]
    pub at: String,
    /// Keep the smooth Coulomb law's slope fc/eps (d/dω of fc·tanh(ω/eps)) in A. By default it
    /// is dropped, as in the LQR's design: it is the regularisation eps, not the rig.
    #[arg(long)]
    pub coulomb_slope: bool,
    /// Also write the linearization as JSON (names, input, A, B, C, D, eigenvalues as [re, im],
    /// controllability rank).
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
}

/// Options of `furuta plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Trajectory CSV files with a header naming `t` (or `time`) and any of `theta0`, `theta1`,
    /// `tau` (what `furuta simulate`, `furuta synth` and FMPy write; a drive log's `voltage` or
    /// `current_command` and its `current` in panels of their own units), or rig logs as
    /// `identify` reads them (with the same log-format options). Several are overlaid.
    #[arg(required = true, value_name = "CSV")]
    pub inputs: Vec<PathBuf>,
    /// The figure (SVG or PNG, by extension).
    #[arg(short, long, default_value = "trajectory.svg")]
    pub output: PathBuf,
    /// Wrap the angles into [−π, π], each line broken where it crosses ±π; the --errors panels
    /// then show the error of the wrapped angles, the short way round (at most π).
    #[arg(long)]
    pub wrap: bool,
    /// Add panels of |θ − θ_first| of every other input against the first (the paper's Fig. 11).
    #[arg(long)]
    pub errors: bool,
    /// Figure title.
    #[arg(long, default_value = "Furuta pendulum")]
    pub title: String,
    /// How the files are laid out (as for `identify`; a missing torque column is allowed).
    #[command(flatten)]
    pub format: LogFormatArgs,
}

/// Options of `furuta animate`.
#[derive(Debug, Args)]
pub struct AnimateArgs {
    /// Trajectory CSV with a header naming `t` (or `time`), `theta0`, `theta1` [rad] and optionally
    /// `tau` [N·m] (what `furuta simulate`, `furuta synth` and FMPy write), or a rig log as
    /// `identify` reads it (with the same log-format options).
    #[arg(value_name = "TRAJ.csv")]
    pub input: PathBuf,
    /// A second trajectory (e.g. simulated, against a measured first one), on a rig beside the
    /// first, or ghosted over it with `--ghost`.
    #[arg(value_name = "SECOND.csv")]
    pub second: Option<PathBuf>,
    /// The page (one HTML file, no network needed to view it).
    #[arg(short, long, default_value = "pendulum.html")]
    pub output: PathBuf,
    /// Draw the second trajectory translucent on the first one's rig instead of beside it.
    #[arg(long, requires = "second")]
    pub ghost: bool,
    /// Parameter file (TOML) giving the drawn rig's arm length L0 and pendulum length 2·l1;
    /// Table I where absent.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Page title.
    #[arg(long, default_value = "Furuta pendulum")]
    pub title: String,
    /// Most frames embedded per trajectory; longer ones keep every k-th row (the page says so).
    #[arg(long, value_name = "N", default_value_t = 5000, value_parser = clap::value_parser!(u32).range(2..))]
    pub max_frames: u32,
    /// How the files are laid out (as for `identify`; a missing torque column is allowed, and an
    /// arm-locked log is drawn with the arm at rest).
    #[command(flatten)]
    pub format: LogFormatArgs,
}

/// Options of `furuta design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The excitation table to write: `t,tau`, each row's torque [N·m] held until the next
    /// (`t,voltage` [V] or `t,current_command` [A] for a drive rig; for `simulate --input`,
    /// `synth --input` and an FMPy input table).
    #[arg(short, long, value_name = "CSV")]
    pub output: PathBuf,
    /// Also write the report as JSON (predicted standard errors, limits reached).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// The rig's parameter file (TOML), its `cpr0`/`cpr1` the encoder lines; Table I with 500
    /// and 1024 lines where absent. With a current or voltage `drive` the design is the drive's
    /// command (limited by --max-command), its km, Rm or wc fitted too as identify fits them.
    #[arg(long, value_name = "FILE", conflicts_with = "from_fit")]
    pub params: Option<PathBuf>,
    /// Design at a fit's parameters and noise estimates (the JSON of `identify --json`); a drive
    /// fit's drive too, its command limited by --max-command.
    #[arg(long, value_name = "FIT.json")]
    pub from_fit: Option<PathBuf>,
    /// Log length [s].
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Sample rate [Hz] of the log, and of the table.
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub rate: f64,
    /// Largest torque |τ| [N·m] (default 0.1), of a torque-drive rig.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "max_command")]
    pub max_torque: Option<f64>,
    /// Largest command of a drive rig (--params with a `drive`): current command [A] or
    /// voltage [V]. Default: the drive's i_max or v_max, where the file gives one.
    #[arg(long, value_name = "A|V", allow_negative_numbers = true)]
    pub max_command: Option<f64>,
    /// Largest arm speed |θ̇0| [rad/s] of the simulated response (a design keeps within 90 % of
    /// it, of --arm-range and of the swing --keep-hanging allows, for the torque noise).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub max_arm_speed: f64,
    /// The arm's range MIN,MAX [rad] (the arm starts at 0), e.g. where cables or end stops limit it.
    #[arg(long, default_value = "-3,3", value_name = "MIN,MAX", allow_hyphen_values = true)]
    pub arm_range: String,
    /// Keep the pendulum from swinging over the top.
    #[arg(long)]
    pub keep_hanging: bool,
    /// Parameters to learn best, or `all` (of I0,J1,l1,b0,fc0,b1,fc1): those of I0,J1,l1,b0,fc0,b1,fc1
    /// not named, fitted too, are nuisance; a named parameter outside them is fitted as well.
    #[arg(long, default_value = "b1,fc1", value_name = "NAMES|all")]
    pub target: String,
    /// `d`: minimise log det of the targets' covariance; `a`: the sum of their relative variances.
    #[arg(long, default_value = "d", value_parser = ["d", "a"])]
    pub criterion: String,
    /// `multisine` (amplitudes and phases of the band's sines) or `steps` (that sum held over
    /// each --hold: piecewise constant); either faded in over the first second (a quarter of a shorter log).
    #[arg(long, default_value = "multisine", value_parser = ["multisine", "steps"])]
    pub signal: String,
    /// Hold period [s] of `--signal steps`.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub hold: f64,
    /// Lowest frequency [Hz] of the signal's band.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub f_min: f64,
    /// Highest frequency [Hz] of the signal's band.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub f_max: f64,
    /// Number of sines in the band.
    #[arg(long, default_value_t = 20)]
    pub count: usize,
    /// Standard deviation of the unlogged torque noise [N·m]. Default: the fit's estimate
    /// (--from-fit), else 1e-3.
    #[arg(long, value_name = "N·m", allow_negative_numbers = true)]
    pub torque_noise: Option<f64>,
    /// Evaluations of the criterion the optimiser may spend.
    #[arg(long, default_value_t = 150)]
    pub evaluations: usize,
    /// Seed of the optimiser.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Largest fraction [0–1] of the samples at which the simulated arm may be held by its
    /// Coulomb friction (|θ̇0| < 2ε), where the bound the design optimises overstates what the log
    /// tells (the arm encoder's count stays put, and its quantisation error with it, which the
    /// bound counts as a new error at every sample); candidates above it are penalised. Default: none. On a rig with arm friction
    /// (fc0 > 0), steps at `--max-held 0.05` keep the arm moving: on table1-friction.toml, steps
    /// held 0.05 s identify fc1 to 0.29 % RMS with it and 0.40 % without, b1 to 0.94 % and 0.96 %.
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub max_held: Option<f64>,
}

/// Options of `furuta synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Output CSV: t,tau,theta0,theta1 (torque drive), t,voltage,theta0,theta1 (voltage drive),
    /// t,current_command,theta0,theta1 (current drive), with --current-column a `current` column
    /// [A] after them; standard output if absent or `-`.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Parameter file (TOML) of the simulated rig; Table I where absent. Its `drive` sets what
    /// the excitation is: the torque [N·m], the current command [A] or the voltage [V]
    /// (clamped at ±i_max / ±v_max by the model; the log holds the command before the clamp).
    /// E.g. resources/rigs/qube-servo-2.toml (a voltage drive).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Parameter values overriding the file, e.g. `I0=6e-4,b0=4e-4`; the drive's too (`km=0.05,wc=200`).
    #[arg(long, value_name = "NAME=VALUE,…")]
    pub set: Option<String>,
    /// Play this input table instead of an --excitation: `t,tau` (`t,voltage` or
    /// `t,current_command` for a drive's command), each row's value held until the next, as
    /// `furuta design` writes it; sampled at the log's times.
    #[arg(long, value_name = "CSV", conflicts_with_all = ["excitation", "amplitude", "width", "period", "f_min", "f_max"])]
    pub input: Option<PathBuf>,
    /// Excitation: `pulse`, `pulse-train`, `multisine`, `chirp`, or `none`.
    #[arg(long, default_value = "multisine", value_parser = ["pulse", "pulse-train", "multisine", "chirp", "none"])]
    pub excitation: String,
    /// Amplitude of the excitation in the drive's unit: torque [N·m], voltage [V] or current
    /// command [A] (RMS for a multisine, peak otherwise). Default from the drive: 0.05 N·m on a
    /// torque rig; 0.2 × v_max [V] or 0.2 × i_max [A] on a drive rig (2 V on the QUBE-Servo 2's
    /// ±10 V), or the command of 0.05 N·m (0.05·Rm/km V, 0.05/km A) where the file gives no limit.
    #[arg(long, allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Pulse length [s] (pulse), pulse width [s] (pulse train).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub width: f64,
    /// Pulse-train period [s], or chirp sweep length [s].
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub period: f64,
    /// Lowest frequency [Hz] of a multisine or chirp.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub f_min: f64,
    /// Highest frequency [Hz] of a multisine or chirp.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub f_max: f64,
    /// Log length [s]. Default 10, or the last time of the --input table.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Sample rate [Hz].
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub rate: f64,
    /// Arm encoder lines per revolution, decoded ×4 (4·N steps per revolution); 0 for exact
    /// angles. Default: the parameter file's `cpr0`, else 500. `--cpr0` is an old spelling of it.
    #[arg(long, alias = "cpr0", value_name = "N")]
    pub lines0: Option<u32>,
    /// Pendulum encoder lines per revolution, decoded ×4 (4·N steps per revolution); 0 for exact
    /// angles. Default: the parameter file's `cpr1`, else 1024. `--cpr1` is an old spelling of it.
    #[arg(long, alias = "cpr1", value_name = "N")]
    pub lines1: Option<u32>,
    /// Standard deviation of the unlogged torque noise [N·m] (a disturbance torque on the arm,
    /// with any drive).
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub torque_noise: f64,
    /// Add a `current` column (current or voltage drive): the motor current i [A], for a
    /// voltage drive i = (clamp(v, ±v_max) − km·θ̇0)/Rm (with Lm > 0 the state of
    /// Lm di/dt = clamp(v, ±v_max) − Rm·i − km·θ̇0 from rest), for a current drive
    /// clamp(u, ±i_max) (with wc > 0 the loop's current from rest), with white noise of
    /// --current-noise.
    #[arg(long)]
    pub current_column: bool,
    /// Standard deviation of the white noise on the logged current [A] (with --current-column).
    #[arg(long, default_value_t = 3e-3, allow_negative_numbers = true, value_name = "A")]
    pub current_noise: f64,
    /// Integer sample delays (0 to 3) of a drive log, NAME=SAMPLES,…: `voltage` (or
    /// `current_command`, the drive's input) = d: the command logged at row k is applied from
    /// t_(k+d) on (0 before t_d); `current` = d: row k logs the motor current of row k − d,
    /// sampled d samples earlier (the first d rows log row 0's). E.g. `voltage=1,current=1`.
    #[arg(long, value_name = "NAME=SAMPLES,…")]
    pub delay: Option<String>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A drop test: arm held still, no torque (any --excitation but the default is refused), released from --theta1.
    #[arg(long)]
    pub arm_locked: bool,
    /// Initial pendulum angle θ1 [rad] (0 upright, π hanging).
    #[arg(long, default_value_t = std::f64::consts::PI, allow_negative_numbers = true)]
    pub theta1: f64,
    /// Initial arm angle θ0 [rad]. Where it and --theta1 sit within an encoder count decides
    /// what the first motion reads: the defaults, 0 and π, sit on the edge of a count.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta0: f64,
    /// Phase of the arm encoder's count edges, a fraction of a count in [0, 1): the edges sit at
    /// (k + F)·Δ0 from the arm's zero. Default: drawn from --seed, as a real incremental
    /// encoder counts from wherever it was powered up.
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub encoder_phase0: Option<f64>,
    /// Phase of the pendulum encoder's count edges, a fraction of a count in [0, 1), from its
    /// zero. Default: drawn from --seed. 0 puts an edge on the hanging rest (as every log of
    /// earlier versions).
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub encoder_phase1: Option<f64>,
    /// The pendulum zeroed this far off hanging [deg]: the logger takes θ1 = π + DEG for
    /// hanging, so the log holds θ1 − DEG (what `identify` estimates as the log's θ1 offset,
    /// with the encoder's phase). Default 0.
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta1_zero: f64,
}

/// Options of `furuta demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder for everything the demo writes (created if missing; written whole or left as it was).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Pack this FMU library instead of the one built into this program (a libfuruta_fmu.so of another build).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
}

/// Options of `furuta fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    /// Where to write the FMU.
    #[arg(short, long, default_value = "Furuta.fmu")]
    pub output: PathBuf,
    /// Parameter file (TOML) whose values become the FMU's start values and defaults
    /// (its `cpr0`/`cpr1`, encoder lines per revolution, those of the encoder outputs).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Pack this FMU library instead of the one built into this program (a libfuruta_fmu.so of another build).
    #[arg(long, value_name = "FILE")]
    pub library: Option<PathBuf>,
    /// Print the FMU's variables as a Markdown table (from the variable table in the code) and
    /// exit; with `--params`, those of the FMU that file gives (its drive, its start values);
    /// with `--fmi-version 3`, with FMI 3.0's type names (Float64, Int32).
    #[arg(long)]
    pub variables: bool,
    /// FMI version of the FMU: 2 (FMI 2.0) or 3 (FMI 3.0), both with Co-Simulation and Model
    /// Exchange and the same library.
    #[arg(long, value_name = "VERSION", default_value = "2", value_parser = ["2", "3"])]
    pub fmi_version: String,
}

/// Options of `furuta simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Output CSV file (t,tau,theta0,omega0,theta1,omega1; with a drive, `voltage` or
    /// `current_command` in place of tau, and a last column `current` [A] where the motor
    /// current is a state: a current loop with wc > 0, a motor with Lm > 0, and with
    /// --controller a last column `tau`, the torque [N·m] the drive makes); standard output
    /// if absent or `-`.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Parameter file (TOML); Table I where absent. Its `drive` (torque, current, voltage)
    /// says what --amplitude is.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Replay the input of this rig log, held over each sample, on the log's time grid: its
    /// torque `tau` (t, tau, theta0, theta1, as `identify` reads by default), or the `voltage`
    /// / `current_command` of a drive log, which needs --params of that drive; or an input
    /// table `t,tau` (as `furuta design` writes, from hanging at rest). The initial angles
    /// are the log's first row unless --theta0/--theta1 are given. A drive log's command acts
    /// the --params file's `input_delay` samples after its row (the logger's delay).
    #[arg(long, value_name = "LOG", conflicts_with_all = ["amplitude", "duration", "stop", "step"])]
    pub input: Option<PathBuf>,
    /// Pulse torque τ [N·m]; with a drive in --params, the pulse's current command [A]
    /// (drive = "current") or voltage [V] (drive = "voltage").
    #[arg(long, default_value_t = 0.17, allow_negative_numbers = true)]
    pub amplitude: f64,
    /// Pulse length [s]; the pulse acts on [0, duration).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub duration: f64,
    /// Stop time [s] (default 3 s; 10 s with --controller swing-up).
    #[arg(long, allow_negative_numbers = true)]
    pub stop: Option<f64>,
    /// Output step [s].
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub step: f64,
    /// Integrator tolerance (relative and absolute).
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Initial arm angle θ0 [rad] (default 0, or the first of an --input log).
    #[arg(long, allow_negative_numbers = true)]
    pub theta0: Option<f64>,
    /// Initial arm rate θ̇0 [rad/s].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub omega0: f64,
    /// Initial pendulum angle θ1 [rad], 0 upright (default π, hanging, or the first of an --input log;
    /// 0.1 rad off upright with --controller lqr).
    #[arg(long, allow_negative_numbers = true)]
    pub theta1: Option<f64>,
    /// Initial pendulum rate θ̇1 [rad/s].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub omega1: f64,
    /// Close the loop: `lqr` balances the pendulum upright (a discrete-time LQR on the
    /// linearisation at upright; starts 0.1 rad off upright unless --theta1 is given),
    /// `swing-up` swings it up from hanging by Åström and Furuta's energy control and hands
    /// over to the LQR within 0.35 rad of upright (back to swinging beyond 0.7 rad). The
    /// controller is sampled at --controller-rate, its input held between samples; a summary
    /// goes to standard error. On a drive rig (--params with `drive = "current"|"voltage"`) the
    /// input is the drive's command: the LQR is designed on it, the swing-up's torque turned
    /// into it (i = tau/km; v = Rm tau/km + km omega0), every command limited to the drive's
    /// i_max or v_max, the summary giving the peak command and the share of samples at that
    /// limit. Not with --input, --amplitude or --duration.
    #[arg(
        long,
        value_name = "CONTROLLER",
        value_parser = clap::builder::PossibleValuesParser::new(["lqr", "swing-up"]),
        conflicts_with_all = ["input", "amplitude", "duration"]
    )]
    pub controller: Option<String>,
    /// The controller's torque limit τ_max [N·m]: |tau| <= this everywhere on a torque rig; on a
    /// drive rig it limits the torque the swing-up asks for (the command limit is the drive's
    /// i_max or v_max).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true, requires = "controller")]
    pub max_torque: f64,
    /// The controller's sample rate [Hz] (the LQR is designed for it).
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true, requires = "controller")]
    pub controller_rate: f64,
}
