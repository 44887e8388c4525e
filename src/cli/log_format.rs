//! How a log file is laid out: the options shared by every command that reads logs.

use clap::Args;

/// How a log file is laid out (shared by `identify` and `validate`).
#[derive(Debug, Clone, Args)]
pub struct LogFormatArgs {
    /// The log has no header row: give columns by number (1-based).
    #[arg(long)]
    pub no_header: bool,
    /// Field delimiter: `,` `;` `tab` or `space` (one or more spaces or tabs; also `whitespace`).
    /// Default: seen from the first row of numbers: `,` where it has one, else `;`, else tabs,
    /// else spaces.
    #[arg(long, value_name = "D", value_parser = [",", ";", "tab", "space", "whitespace"])]
    pub delimiter: Option<String>,
    /// Time column: a header name, or a 1-based number. Default `t`, or `time` in a log that has
    /// no `t` (FMPy's result files).
    #[arg(long, value_name = "COLUMN", default_value = "t")]
    pub time_column: String,
    /// Seconds per unit of the time column (0.001 for milliseconds).
    #[arg(long, value_name = "S", default_value_t = 1.0, allow_negative_numbers = true)]
    pub time_scale: f64,
    /// No time column: samples are this many seconds apart.
    #[arg(long, value_name = "S", conflicts_with_all = ["time_column", "time_scale"], allow_negative_numbers = true)]
    pub sample_period: Option<f64>,
    /// Largest deviation of a sample interval from the median period, as a fraction of the period.
    /// An interval longer than 1.5 periods (and beyond this) is a gap: the log is read as
    /// separate pieces on either side of it, each with its own initial state.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.02, allow_negative_numbers = true)]
    pub jitter: f64,
    /// Read only the rows at this time or later [s] (in seconds after --time-scale).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub start: Option<f64>,
    /// Read only the rows at this time or earlier [s].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub stop: Option<f64>,
    /// Torque column (name or number).
    #[arg(long, value_name = "COLUMN", default_value = "tau")]
    pub tau_column: String,
    /// Newton-metres per unit of the torque column.
    #[arg(long, value_name = "N.m", default_value_t = 1.0, allow_negative_numbers = true)]
    pub tau_scale: f64,
    /// Which sample interval the torque of a row acts on: `after` its time, [t_k, t_k+1) (a rig
    /// logger's command, `furuta synth`), or `before` it, [t_k−1, t_k): FMPy's result files record
    /// an input with the outputs at the end of the step it acted on, so read them with `before`
    /// (the first row's torque is then unused and the last row dropped).
    #[arg(long, value_name = "WHEN", default_value = "after", value_parser = ["after", "before"])]
    pub tau_acts: String,
    /// Voltage column (name or number) of a voltage drive's log: the log's input is then this
    /// voltage [V]. Without it, a log whose header has no `tau` but `voltage` (or
    /// `current_command`) is read as a voltage (current) drive's log.
    #[arg(long, value_name = "COLUMN", conflicts_with = "tau_column")]
    pub voltage_column: Option<String>,
    /// Volts per unit of the voltage column: 1e-3 for a voltage logged in mV, −1 for a voltage
    /// of the opposite sign to the arm angle θ0.
    #[arg(long, value_name = "V", default_value_t = 1.0, allow_negative_numbers = true)]
    pub voltage_scale: f64,
    /// Column (name or number) of the logged motor current [A] of a drive log; without it, a
    /// drive log's `current` column is read if it has one.
    #[arg(long, value_name = "COLUMN")]
    pub current_column: Option<String>,
    /// Amperes per unit of the logged motor current column: 1e-3 for a current logged in mA,
    /// −1 for a current of the opposite sign to the voltage.
    #[arg(long, value_name = "A", default_value_t = 1.0, allow_negative_numbers = true)]
    pub current_scale: f64,
    /// Arm angle column (name or number).
    #[arg(long, value_name = "COLUMN", default_value = "theta0")]
    pub theta0_column: String,
    /// Pendulum angle column (name or number).
    #[arg(long, value_name = "COLUMN", default_value = "theta1")]
    pub theta1_column: String,
    /// Angles are in degrees (instead of radians).
    #[arg(long)]
    pub degrees: bool,
    /// The arm angle is in raw ×4 (quadrature) counts of an encoder with N lines: 4·N counts per
    /// revolution (the paper's rig and `furuta synth`: 500 lines, 2000 counts/rev).
    #[arg(long, value_name = "N", conflicts_with_all = ["counts0", "cpr0"])]
    pub lines0: Option<u32>,
    /// The pendulum angle is in raw ×4 counts of an encoder with N lines: 4·N counts per
    /// revolution (the paper's rig and `furuta synth`: 1024 lines, 4096 counts/rev).
    #[arg(long, value_name = "N", conflicts_with_all = ["counts1", "cpr1"])]
    pub lines1: Option<u32>,
    /// The arm angle is in raw counts, N per revolution (a ×4-decoded 500-line encoder: 2000).
    #[arg(long, value_name = "N", conflicts_with = "cpr0")]
    pub counts0: Option<u32>,
    /// The pendulum angle is in raw counts, N per revolution (a ×4-decoded 1024-line encoder: 4096).
    #[arg(long, value_name = "N", conflicts_with = "cpr1")]
    pub counts1: Option<u32>,
    /// Deprecated name of --lines0 (encoder lines, not counts per revolution).
    #[arg(long, value_name = "N", hide = true)]
    pub cpr0: Option<u32>,
    /// Deprecated name of --lines1 (encoder lines, not counts per revolution).
    #[arg(long, value_name = "N", hide = true)]
    pub cpr1: Option<u32>,
    /// The recorded pendulum angle is 0 hanging (θ1 = recorded + π).
    #[arg(long)]
    pub theta1_zero_hanging: bool,
    /// The arm angle counts the other way round.
    #[arg(long)]
    pub reverse_theta0: bool,
    /// The pendulum angle counts the other way round.
    #[arg(long)]
    pub reverse_theta1: bool,
    /// The arm was held still (a pendulum drop test): only time and pendulum angle are read.
    #[arg(long)]
    pub arm_locked: bool,
    /// Read the logs as MATLAB Level 5 MAT-files (as a file named `*.mat` is read anyway), the
    /// channels (t, tau or voltage or current_command, current, theta0, theta1) from these
    /// variables, MATLAB-style with 1-based indices, quoted for the shell: `--mat 't=time,tau=u(1,:),theta0=y(1,:),theta1=y(2,:)'`,
    /// `voltage=u(1,:),current=y(3,:)` for a voltage drive's log, a 3-D array as `y_all(2,1,:)`,
    /// a field of a struct by its path as Simulink's To Workspace saves "Structure With Time"
    /// (`t=simout.time,theta1=simout.signals.values(:,3)`, nested to any depth), an element of
    /// a struct array by its index (`ScopeData.signals(2).values(:,1)`). Objects (timeseries)
    /// and MATLAB 7.3 files are not read. A channel not given is read from the variable of its name (`t` or `time`, `tau`,
    /// `voltage`, `current_command`, `current`, `theta0`, `theta1`); with --sample-period there
    /// is no time to read.
    #[arg(long, value_name = "CHANNEL=VARIABLE,…")]
    pub mat: Option<String>,
}
