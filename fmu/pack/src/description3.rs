//! The FMI 3.0 modelDescription.xml writer (fmi3ModelDescription.xsd).
//!
//! The same variable table as the FMI 2.0 description ([`furuta_fmu::variables_for`]) and the
//! same GUID, written as FMI 3.0 spells them: `instantiationToken`, `Float64`/`Int32`
//! variables, a `derivative` attribute that names the state's value reference, and a
//! ModelStructure of `Output`, `ContinuousStateDerivative` and `InitialUnknown` elements whose
//! `dependencies` are value references (FMI 3.0 §2.4.8). Which unknowns are listed, and their
//! dependencies, are those of the FMI 2.0 description ([`Variable::dependencies`]).

use crate::walk::{self, Spelling, min_attribute, start_attribute};
use furuta_fmu::{Defaults, VarType, Variable};
use quick_xml::Writer;
use quick_xml::events::{BytesStart, Event};
use std::borrow::Cow;
use std::io;

/// How FMI 3.0 spells the description: `instantiationToken`, the shared capabilities before
/// each interface's own, `Float64`/`Int32` elements, and ModelStructure's `Output`,
/// `ContinuousStateDerivative` and `InitialUnknown` elements naming variables by value reference.
const FMI3: Spelling = Spelling {
    fmi_version: "3.0",
    token_attribute: "instantiationToken",
    root_tail: &[],
    shared: &[
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("providesDirectionalDerivatives", "true"),
        ("providesAdjointDerivatives", "true"),
    ],
    shared_first: true,
    model_exchange: &[("needsCompletedIntegratorStep", "false"), ("providesEvaluateDiscreteStates", "false")],
    co_simulation: &[
        ("canHandleVariableCommunicationStepSize", "true"),
        ("maxOutputDerivativeOrder", "0"),
        ("providesIntermediateUpdate", "false"),
        ("mightReturnEarlyFromDoStep", "false"),
        ("canReturnEarlyAfterIntermediateUpdate", "false"),
        ("hasEventMode", "false"),
        ("providesEvaluateDiscreteStates", "false"),
    ],
    category_description: |c| Cow::Owned(c.description().replace("fmi2", "fmi3")),
    write_variable,
    lists: [(None, "Output"), (None, "ContinuousStateDerivative"), (None, "InitialUnknown")],
    reference: ("valueReference", |v| v.value_reference as usize),
};

/// The FMI 3.0 element (and type) name of a variable of base type `ty`.
pub fn fmi3_type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// FMI 3.0 modelDescription.xml for an FMU whose parameters and encoder resolutions start at
/// `defaults`, with Model Exchange and Co-Simulation.
pub fn model_description_fmi3(defaults: impl Into<Defaults>) -> String {
    let bytes = walk::write(&FMI3, &defaults.into()).unwrap_or_default();
    // Everything written is UTF-8 text from Rust strings.
    String::from_utf8(bytes).unwrap_or_default()
}

fn write_variable(w: &mut Writer<Vec<u8>>, v: &Variable, params: &Defaults) -> io::Result<()> {
    let vr = v.value_reference.to_string();
    let mut e = BytesStart::new(fmi3_type_name(v.ty)).with_attributes([
        ("name", v.name),
        ("valueReference", vr.as_str()),
        ("description", v.description),
        ("causality", v.causality.as_str()),
        ("variability", v.variability.as_str()),
    ]);
    if let Some(i) = v.initial {
        e.push_attribute(("initial", i.as_str()));
    }
    if let Some(unit) = v.unit {
        e.push_attribute(("unit", unit));
    }
    if let Some(min) = min_attribute(v) {
        e.push_attribute(("min", min.as_str()));
    }
    if let Some(start) = start_attribute(v, params) {
        e.push_attribute(("start", start.as_str()));
    }
    if let Some(state) = v.derivative_of() {
        e.push_attribute(("derivative", state.value_reference.to_string().as_str()));
    }
    w.write_event(Event::Empty(e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use furuta_fmu::Slot;
    use furuta_model::table1;

    #[test]
    fn every_variable_is_written_with_its_fmi3_type_and_value_reference() {
        let xml = model_description_fmi3(table1());
        assert!(xml.contains("fmiVersion=\"3.0\""));
        assert!(xml.contains(&format!("instantiationToken=\"{}\"", furuta_fmu::guid())));
        for v in furuta_fmu::variables() {
            let head =
                format!("<{} name=\"{}\" valueReference=\"{}\"", fmi3_type_name(v.ty), v.name, v.value_reference);
            assert!(xml.contains(&head), "{head}");
        }
        assert!(!xml.contains("<ScalarVariable") && !xml.contains("<Real "));
    }

    #[test]
    fn derivatives_name_their_states_by_value_reference() {
        let xml = model_description_fmi3(table1());
        for v in furuta_fmu::variables().iter().filter(|v| matches!(v.slot, Slot::Derivative(_))) {
            let state = v.derivative_of().unwrap();
            let line = xml.lines().find(|l| l.contains(&format!("name=\"{}\"", v.name))).unwrap();
            assert!(line.contains(&format!("derivative=\"{}\"", state.value_reference)), "{line}");
            let csd = format!("<ContinuousStateDerivative valueReference=\"{}\"", v.value_reference);
            assert!(xml.contains(&csd), "{csd}");
        }
    }

    #[test]
    fn structure_lists_the_same_unknowns_as_the_fmi2_description() {
        let xml3 = model_description_fmi3(table1());
        let xml2 = crate::description::model_description(table1());
        let count = |xml: &str, tag: &str| xml.matches(tag).count();
        let s2 = &xml2[xml2.find("<ModelStructure>").unwrap()..];
        let between = |s: &str, a: &str, b: &str| s[s.find(a).unwrap()..s.find(b).unwrap()].matches("<Unknown").count();
        assert_eq!(count(&xml3, "<Output "), between(s2, "<Outputs>", "</Outputs>"));
        assert_eq!(count(&xml3, "<ContinuousStateDerivative "), between(s2, "<Derivatives>", "</Derivatives>"));
        assert_eq!(count(&xml3, "<InitialUnknown "), between(s2, "<InitialUnknowns>", "</InitialUnknowns>"));
    }
}
