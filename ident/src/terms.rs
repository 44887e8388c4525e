//! The optional model terms a fit may add to the paper's model with viscous and Coulomb
//! friction ([`Term`]): an arm spring, a bias torque and Stribeck friction, each a group of the
//! model's parameters (k0; tau_bias; fs0, fs1, vs0, vs1), off (0) unless a fit frees them.
//!
//! [`Terms`] is a set of them: what `furuta identify --terms` fits and what `furuta select`
//! compares ([`Terms::candidates`]: the nested sets from none to all).

use furuta_model::{ParameterId, Parameters};

use crate::ParameterMask;

/// One optional term of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Term {
    /// An arm spring about θ0 = 0: k0 [N·m/rad] (a pendulum encoder's cable).
    Spring,
    /// A constant torque on the arm: tau_bias [N·m] (an amplifier's or a sensor's offset).
    Bias,
    /// Stribeck friction on both joints: fs0, fs1 [N·m] and vs0, vs1 [rad/s].
    Stribeck,
}

impl Term {
    /// Every term, in the order of the parameter table.
    pub const ALL: [Term; 3] = [Term::Spring, Term::Bias, Term::Stribeck];

    /// The term's name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Term::Spring => "spring",
            Term::Bias => "bias",
            Term::Stribeck => "stribeck",
        }
    }

    /// The term called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The model's parameters of the term; with `arm_locked`, those a drop test can inform
    /// (the pendulum's Stribeck pair; none of the arm's).
    pub fn parameters(self, arm_locked: bool) -> &'static [ParameterId] {
        use ParameterId::*;
        match (self, arm_locked) {
            (Term::Spring, false) => &[K0],
            (Term::Bias, false) => &[TauBias],
            (Term::Stribeck, false) => &[Fs0, Fs1, Vs0, Vs1],
            (Term::Stribeck, true) => &[Fs1, Vs1],
            (Term::Spring | Term::Bias, true) => &[],
        }
    }
}

/// A set of optional terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Terms {
    /// Whether each of [`Term::ALL`] is in the set.
    pub on: [bool; 3],
}

impl Terms {
    /// No term: the paper's model with viscous and Coulomb friction.
    pub const NONE: Terms = Terms { on: [false; 3] };

    /// The set of `terms`.
    pub fn of(terms: &[Term]) -> Self {
        let mut set = Self::NONE;
        for &t in terms {
            set.on[t as usize] = true;
        }
        set
    }

    /// Parses a comma-separated list (`spring,bias,stribeck`; `none` or an empty list for none).
    ///
    /// # Errors
    /// A message naming the unknown term and the known ones.
    pub fn parse(list: &str) -> Result<Self, String> {
        let mut set = Self::NONE;
        for item in list.split(',').map(str::trim).filter(|s| !s.is_empty() && *s != "none") {
            let Some(t) = Term::from_name(item) else {
                let known: Vec<&str> = Term::ALL.iter().map(|t| t.name()).collect();
                return Err(format!("`{item}` is not a model term (known: {}, or none)", known.join(", ")));
            };
            set.on[t as usize] = true;
        }
        Ok(set)
    }

    /// Whether `term` is in the set.
    pub fn contains(&self, term: Term) -> bool {
        self.on[term as usize]
    }

    /// The terms of the set, in [`Term::ALL`] order.
    pub fn terms(&self) -> Vec<Term> {
        Term::ALL.into_iter().filter(|&t| self.contains(t)).collect()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.terms().is_empty()
    }

    /// The set's name: `none`, or its terms joined by `+` (`spring+bias`).
    pub fn name(&self) -> String {
        if self.is_empty() {
            return "none".into();
        }
        self.terms().iter().map(|t| t.name()).collect::<Vec<_>>().join("+")
    }

    /// The parameters the set frees (see [`Term::parameters`]).
    pub fn parameters(&self, arm_locked: bool) -> Vec<ParameterId> {
        self.terms().into_iter().flat_map(|t| t.parameters(arm_locked).iter().copied()).collect()
    }

    /// `mask` with the set's parameters freed.
    pub fn free_in(&self, mask: &ParameterMask, arm_locked: bool) -> ParameterMask {
        let mut m = *mask;
        for id in self.parameters(arm_locked) {
            m.set(id, true);
        }
        m
    }

    /// The candidates a selection compares within this set: every subset, smallest first
    /// (none; each term; each pair; all), in [`Term::ALL`] order within a size. Each
    /// candidate nests the smaller ones it contains, so that cost, AIC and BIC compare.
    pub fn candidates(&self) -> Vec<Terms> {
        let terms = self.terms();
        let n = terms.len();
        let mut out: Vec<Terms> = (0u32..1 << n)
            .map(|bits| Terms::of(&(0..n).filter(|i| bits & (1 << i) != 0).map(|i| terms[i]).collect::<Vec<_>>()))
            .collect();
        out.sort_by_key(|t| (t.terms().len(), t.terms()));
        out
    }
}

/// Each joint's Stribeck parameters (static torque, speed) and its Coulomb torque, arm first:
/// fs ≥ fc where the term is on.
pub const STRIBECK: [(ParameterId, ParameterId, ParameterId); 2] =
    [(ParameterId::Fs0, ParameterId::Vs0, ParameterId::Fc0), (ParameterId::Fs1, ParameterId::Vs1, ParameterId::Fc1)];

/// The starting point of a fit that frees a Stribeck pair whose static torque is 0 (the term
/// off): the joint's friction read so far as one Coulomb torque c (stage 2's, or the given
/// one) is split into fc = 0.7·c and fs = 1.5·c, a fall that the first iterations can move
/// either way (at fs = fc exactly the speed would have no effect, and no derivative); with c =
/// 0, fs starts at `floor` [N·m]. The speed starts at its given value (default 0.1 rad/s).
pub fn stribeck_start(p: &mut Parameters, mask: &ParameterMask, floor: [f64; 2]) {
    for (j, (fs, _, fc)) in STRIBECK.into_iter().enumerate() {
        if mask.is_free(fs) && p[fs] == 0.0 {
            let c = p[fc].max(0.0);
            if c > 0.0 {
                if mask.is_free(fc) {
                    p[fc] = 0.7 * c;
                }
                p[fs] = 1.5 * c;
            } else {
                p[fs] = floor[j];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_name_and_free_their_parameters() {
        let t = Terms::parse("stribeck, spring").unwrap();
        assert_eq!(t.name(), "spring+stribeck");
        assert_eq!(Terms::parse("none").unwrap(), Terms::NONE);
        assert_eq!(Terms::parse("").unwrap().name(), "none");
        let err = Terms::parse("spring,cable").unwrap_err();
        assert!(err.contains("`cable`") && err.contains("stribeck"), "{err}");
        let mask = t.free_in(&ParameterMask::default(), false);
        for id in [ParameterId::K0, ParameterId::Fs0, ParameterId::Vs1] {
            assert!(mask.is_free(id), "{id}");
        }
        assert!(!mask.is_free(ParameterId::TauBias));
        assert_eq!(t.parameters(true), vec![ParameterId::Fs1, ParameterId::Vs1]);
    }

    #[test]
    fn candidates_are_every_subset_smallest_first() {
        let all = Terms::parse("spring,bias,stribeck").unwrap();
        let names: Vec<String> = all.candidates().iter().map(Terms::name).collect();
        assert_eq!(
            names,
            [
                "none",
                "spring",
                "bias",
                "stribeck",
                "spring+bias",
                "spring+stribeck",
                "bias+stribeck",
                "spring+bias+stribeck"
            ]
        );
        assert_eq!(Terms::NONE.candidates(), vec![Terms::NONE]);
    }

    #[test]
    fn a_stribeck_start_splits_the_coulomb_torque() {
        let mut p = furuta_model::table1();
        p.fc0 = 2e-3;
        let mask = Terms::of(&[Term::Stribeck]).free_in(&ParameterMask::default(), false);
        stribeck_start(&mut p, &mask, [1e-4, 5e-5]);
        assert!((p.fc0 - 1.4e-3).abs() < 1e-15 && (p.fs0 - 3e-3).abs() < 1e-15);
        assert_eq!((p.fc1, p.fs1), (0.0, 5e-5));
        p.validate().unwrap();
    }
}
