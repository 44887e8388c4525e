//! The `--mat` selection syntax: which variable, or which row, column or line of a matrix or
//! 3-D array, holds each channel of a MAT-file log, in MATLAB's 1-based notation
//! (`t=time,tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)`), the variable possibly a field of a
//! struct, nested to any depth, as MATLAB writes it (`t=simout.time`,
//! `theta1=simout.signals.values(:,2)`, an element of a struct array as `sc.signals(2).values`),
//! parsed and printed back.

use crate::IdentError;

/// The channels a MAT-file log can hold: the name in a `--mat` selection and what it is.
/// A channel's default variable is its name (and `time` for `t`).
pub const MAT_CHANNELS: &[(&str, &str)] = &[
    ("t", "time [s]"),
    ("tau", "torque τ [N·m]"),
    ("voltage", "voltage of a voltage drive [V]"),
    ("current_command", "current command of a current drive [A]"),
    ("current", "motor current of a drive log [A]"),
    ("theta0", "arm angle θ0 [rad]"),
    ("theta1", "pendulum angle θ1 [rad]"),
];

/// One index of a selection: `:` (the whole dimension) or a 1-based position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MatIndex {
    /// `:`, every element along the dimension.
    All,
    /// This 1-based position along the dimension.
    At(usize),
}

/// Where one channel is in a MAT-file: a variable (or a field of a struct variable), and
/// optionally one index per dimension (MATLAB's `y(2,:)`), of which at most one may select more
/// than one element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MatSelector {
    /// The variable's name, or the path to a field of a struct as MATLAB writes it: names joined
    /// by `.`, a name before a `.` with one 1-based index for an element of a struct array
    /// (`simout.signals.values`, `sc.signals(2).values`).
    pub variable: String,
    /// The indices, one per dimension; empty for the whole variable (which must be a vector).
    pub indices: Vec<MatIndex>,
}

impl std::fmt::Display for MatSelector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.variable)?;
        if !self.indices.is_empty() {
            let parts: Vec<String> = self
                .indices
                .iter()
                .map(|i| match i {
                    MatIndex::All => ":".to_string(),
                    MatIndex::At(k) => k.to_string(),
                })
                .collect();
            write!(f, "({})", parts.join(","))?;
        }
        Ok(())
    }
}

/// Which variable holds each channel of a MAT-file log (command line: `--mat`). A channel not
/// given is read from the variable of its own name (`t`, else `time`; `tau`; `theta0`;
/// `theta1`); the time is not read with [`TimeBase::Period`](super::super::format::TimeBase::Period) (`--sample-period`).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MatSelection {
    /// The channels given, by name (one of [`MAT_CHANNELS`]), in the order given.
    pub channels: Vec<(String, MatSelector)>,
}

/// The error of an invalid `--mat` value.
fn option_error(message: String) -> IdentError {
    IdentError::InvalidOption { name: "mat".into(), message }
}

/// The known channels, listed for messages.
fn channel_list() -> String {
    MAT_CHANNELS.iter().map(|(n, what)| format!("{n} ({what})")).collect::<Vec<_>>().join(", ")
}

impl MatSelection {
    /// Parses a selection such as `t=time,tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)`.
    ///
    /// # Errors
    /// [`IdentError::InvalidOption`] (`mat`) for an item without `=`, a channel that is not one
    /// of [`MAT_CHANNELS`] (the message lists them) or given twice, an empty variable name,
    /// unbalanced parentheses, or an index that is neither `:` nor a whole number from 1.
    pub fn parse(text: &str) -> Result<Self, IdentError> {
        let mut items = Vec::new();
        let (mut depth, mut start) = (0i32, 0);
        for (i, c) in text.char_indices() {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                ',' if depth == 0 => {
                    items.push(&text[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        items.push(&text[start..]);
        let mut channels: Vec<(String, MatSelector)> = Vec::new();
        for item in items.into_iter().map(str::trim).filter(|s| !s.is_empty()) {
            let Some((name, selector)) = item.split_once('=') else {
                return Err(option_error(format!(
                    "`{item}` is not CHANNEL=VARIABLE (e.g. theta1=y(2,:)); the channels are {}",
                    channel_list()
                )));
            };
            let name = name.trim();
            if !MAT_CHANNELS.iter().any(|(n, _)| *n == name) {
                return Err(option_error(format!(
                    "unknown channel `{name}` in `{item}`; the channels are {}",
                    channel_list()
                )));
            }
            if channels.iter().any(|(n, _)| n == name) {
                return Err(option_error(format!("channel `{name}` is given twice")));
            }
            let selector = parse_selector(selector.trim(), item)?;
            channels.push((name.to_string(), selector));
        }
        if channels.is_empty() {
            return Err(option_error(format!(
                "no channel given: give CHANNEL=VARIABLE, e.g. theta1=y(2,:); the channels are {}",
                channel_list()
            )));
        }
        Ok(Self { channels })
    }

    /// The selector given for `channel`, if any.
    pub fn get(&self, channel: &str) -> Option<&MatSelector> {
        self.channels.iter().find(|(n, _)| n == channel).map(|(_, s)| s)
    }
}

/// One step of a selector's path: a variable's or field's name, and the 1-based element of a
/// struct array to go on from (`None`: the struct must be 1×1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct PathStep<'a> {
    /// The name.
    pub(super) name: &'a str,
    /// The element, `signals(2)`: 1-based, counting down the columns.
    pub(super) element: Option<usize>,
}

/// The steps of a selector's `variable` (`simout.signals(2).values`); `Err` with what is wrong.
pub(super) fn path_steps(path: &str) -> Result<Vec<PathStep<'_>>, String> {
    let parts: Vec<&str> = path.split('.').collect();
    let last = parts.len() - 1;
    parts
        .iter()
        .enumerate()
        .map(|(k, part)| {
            let (name, element) = match part.split_once('(') {
                None => (*part, None),
                Some((name, rest)) => {
                    let Some(inner) = rest.strip_suffix(')') else {
                        return Err(format!(
                            "`{part}`: an element's index is one number in parentheses, as in signals(2)"
                        ));
                    };
                    if k == last {
                        return Err(format!("`{part}`: the indices of a channel come last, after the field's name"));
                    }
                    match inner.trim().parse::<usize>() {
                        Ok(i) if i >= 1 => (name, Some(i)),
                        _ => {
                            return Err(format!(
                                "`{part}`: an element of a struct array is one whole number from 1, as in signals(2)"
                            ));
                        }
                    }
                }
            };
            let name = name.trim();
            if name.is_empty() || name.contains([')', '(', '=', ' ', ':', ',']) {
                return Err(if parts.len() > 1 {
                    format!("`{path}`: `{name}` is not a field or variable name (a path is NAME.FIELD.FIELD…)")
                } else {
                    format!("`{name}` is not a variable name")
                });
            }
            Ok(PathStep { name, element })
        })
        .collect()
}

/// Parses `name` or `name(i,j,…)`, the name possibly a path into a struct
/// (`simout.signals.values(:,2)`; `item` is the whole `channel=…` for messages).
fn parse_selector(s: &str, item: &str) -> Result<MatSelector, IdentError> {
    if s.matches('(').count() != s.matches(')').count() {
        return Err(option_error(format!("`{item}`: the indices must end with `)`, as in y(2,:)")));
    }
    // The channel's indices: the parentheses at the end, after the path's last `.`.
    let (variable, indices) = match s.strip_suffix(')') {
        Some(head) => match head.rfind('(') {
            Some(open) if !head[open..].contains('.') => (s[..open].trim(), Some(&head[open + 1..])),
            _ => return Err(option_error(format!("`{item}`: the indices must end with `)`, as in y(2,:)"))),
        },
        None => (s, None),
    };
    if variable.is_empty() {
        return Err(option_error(format!("`{item}`: `{variable}` is not a variable name")));
    }
    path_steps(variable).map_err(|m| option_error(format!("`{item}`: {m}")))?;
    let indices = match indices {
        None => Vec::new(),
        Some(inner) => inner
            .split(',')
            .map(str::trim)
            .map(|i| match i {
                ":" => Ok(MatIndex::All),
                _ => match i.parse::<usize>() {
                    Ok(k) if k >= 1 => Ok(MatIndex::At(k)),
                    Ok(_) => Err(option_error(format!("`{item}`: indices start at 1, as in MATLAB"))),
                    Err(_) => {
                        Err(option_error(format!("`{item}`: index `{i}` is neither `:` nor a whole number from 1")))
                    }
                },
            })
            .collect::<Result<_, _>>()?,
    };
    Ok(MatSelector { variable: variable.to_string(), indices })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selections_parse_and_print_back() {
        let s = MatSelection::parse("t=time, tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)").unwrap();
        let shown: Vec<String> = s.channels.iter().map(|(n, s)| format!("{n}={s}")).collect();
        assert_eq!(shown.join(","), "t=time,tau=u(1,:),theta0=y(1,:),theta1=y_all(2,1,:)");
        // Paths into structs, an element of a struct array on the way.
        let s = MatSelection::parse("t=simout.time,theta1=sc.signals(2).values(:,1),theta0=a.b.c.d").unwrap();
        let shown: Vec<String> = s.channels.iter().map(|(n, s)| format!("{n}={s}")).collect();
        assert_eq!(shown.join(","), "t=simout.time,theta1=sc.signals(2).values(:,1),theta0=a.b.c.d");
        let steps = path_steps(&s.channels[1].1.variable).unwrap();
        assert_eq!(steps[1], PathStep { name: "signals", element: Some(2) });
        assert_eq!(steps[2], PathStep { name: "values", element: None });
        for bad in [
            "omega0=u",
            "t",
            "t=y(0,:)",
            "t=y(1,:",
            "t=a,t=b",
            "t=y(x,:)",
            "",
            "t=simout..time",
            "t=.time",
            "t=simout.",
            "t=s(0).time",
            "t=s(:).time",
            "t=s(1,2).time",
            "t=s.time(1).x(2",
        ] {
            assert!(matches!(MatSelection::parse(bad), Err(IdentError::InvalidOption { .. })), "{bad}");
        }
    }
}
