//! A simulated trajectory as CSV, the one layout `simulate` and `demo` write.

/// A simulated trajectory as CSV (`t,tau,` then every state by its name: `theta0,omega0,theta1,omega1`, SI units), through the
/// identification crate's one CSV writer: times to the nanosecond, values exact.
pub fn trajectory_csv(tr: &furuta_model::Trajectory) -> String {
    trajectory_csv_with_input(tr, "tau", None)
}

/// [`trajectory_csv`] with the input column called `input` (`voltage`, `current_command` for a
/// drive's command), and the motor current `current` [A] at each sample as a last column
/// `current` when given.
pub fn trajectory_csv_with_input(tr: &furuta_model::Trajectory, input: &str, current: Option<&[f64]>) -> String {
    columns(tr, input, current, None)
}

/// [`trajectory_csv_with_input`] with the torque on the arm τ [N·m] at each sample as a last
/// column `tau`: the closed loop through a drive.
pub fn trajectory_csv_with_torque(
    tr: &furuta_model::Trajectory,
    input: &str,
    current: Option<&[f64]>,
    torque: &[f64],
) -> String {
    columns(tr, input, current, Some(torque))
}

/// The CSV of the trajectory with the input column `input`, and the optional columns
/// `current` [A] and `tau` [N·m] last.
fn columns(tr: &furuta_model::Trajectory, input: &str, current: Option<&[f64]>, torque: Option<&[f64]>) -> String {
    use furuta_model::{N_STATES, state::STATES};
    /// A row: time, input, the states and the current, of which the first `.1` values are written.
    struct Row([f64; 4 + N_STATES], usize);
    impl AsRef<[f64]> for Row {
        fn as_ref(&self) -> &[f64] {
            &self.0[..self.1]
        }
    }
    let mut header: Vec<&str> = ["t", input].into_iter().chain(STATES.iter().map(|s| s.name)).collect();
    if current.is_some() {
        header.push("current");
    }
    if torque.is_some() {
        header.push("tau");
    }
    let rows = tr.t.iter().zip(&tr.tau).zip(&tr.x).enumerate().map(|(k, ((&t, &u), x))| {
        let mut row = Row([0.0; 4 + N_STATES], 2 + N_STATES);
        row.0[0] = t;
        row.0[1] = u;
        row.0[2..2 + N_STATES].copy_from_slice(x);
        if let Some(&i) = current.and_then(|c| c.get(k)) {
            row.0[row.1] = i;
            row.1 += 1;
        }
        if let Some(&tau) = torque.and_then(|c| c.get(k)) {
            row.0[row.1] = tau;
            row.1 += 1;
        }
        row
    });
    furuta_ident::csv_out::time_series(&header, rows)
}
