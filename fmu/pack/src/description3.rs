//! The FMI 3.0 modelDescription.xml writer (fmi3ModelDescription.xsd).
//!
//! The same variable table as the FMI 2.0 description ([`furuta_fmu::variables_for`]) and the
//! same GUID, written as FMI 3.0 spells them: `instantiationToken`, `Float64`/`Int32`
//! variables, a `derivative` attribute that names the state's value reference, and a
//! ModelStructure of `Output`, `ContinuousStateDerivative` and `InitialUnknown` elements whose
//! `dependencies` are value references (FMI 3.0 §2.4.8). Which unknowns are listed, and their
//! dependencies, are those of the FMI 2.0 description ([`Variable::dependencies`]).

use crate::description::{MODEL_DESCRIPTION, write_default_experiment, write_unit_definitions, xml_double};
use furuta_fmu::{
    Category, Causality, Defaults, Initial, MODEL_IDENTIFIER, Phase, Slot, StartValue, VarType, Variable, guid_for,
    variables_for,
};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use std::io;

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
    let bytes = write(&defaults.into()).unwrap_or_default();
    // Everything written is UTF-8 text from Rust strings.
    String::from_utf8(bytes).unwrap_or_default()
}

fn write(params: &Defaults) -> io::Result<Vec<u8>> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let token = guid_for(params);
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("furuta-fmu {version}");
    let root = BytesStart::new("fmiModelDescription").with_attributes([
        ("fmiVersion", "3.0"),
        ("modelName", MODEL_IDENTIFIER),
        ("instantiationToken", token.as_str()),
        ("description", MODEL_DESCRIPTION),
        ("version", version),
        ("generationTool", tool.as_str()),
        ("variableNamingConvention", "flat"),
    ]);
    w.write_event(Event::Start(root))?;

    let shared = [
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("providesDirectionalDerivatives", "true"),
        ("providesAdjointDerivatives", "true"),
    ];
    let interface = |name, own: &[(&'static str, &'static str)]| {
        let head = [("modelIdentifier", MODEL_IDENTIFIER), ("needsExecutionTool", "false")];
        BytesStart::new(name).with_attributes(head.into_iter().chain(shared).chain(own.iter().copied()))
    };
    w.write_event(Event::Empty(interface(
        "ModelExchange",
        &[("needsCompletedIntegratorStep", "false"), ("providesEvaluateDiscreteStates", "false")],
    )))?;
    w.write_event(Event::Empty(interface(
        "CoSimulation",
        &[
            ("canHandleVariableCommunicationStepSize", "true"),
            ("maxOutputDerivativeOrder", "0"),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
            ("hasEventMode", "false"),
            ("providesEvaluateDiscreteStates", "false"),
        ],
    )))?;

    let table = variables_for(params.drive);
    write_unit_definitions(&mut w, table)?;

    w.write_event(Event::Start(BytesStart::new("LogCategories")))?;
    for c in Category::ALL {
        let description = c.description().replace("fmi2", "fmi3");
        w.write_event(Event::Empty(
            BytesStart::new("Category").with_attributes([("name", c.name()), ("description", description.as_str())]),
        ))?;
    }
    w.write_event(Event::End(BytesEnd::new("LogCategories")))?;

    write_default_experiment(&mut w)?;

    w.write_event(Event::Start(BytesStart::new("ModelVariables")))?;
    for v in table {
        write_variable(&mut w, v, params)?;
    }
    w.write_event(Event::End(BytesEnd::new("ModelVariables")))?;

    w.write_event(Event::Start(BytesStart::new("ModelStructure")))?;
    let is_derivative = |v: &Variable| matches!(v.slot, Slot::Derivative(_));
    for v in table.iter().filter(|v| v.causality == Causality::Output) {
        write_unknown(&mut w, "Output", v, Phase::Continuous)?;
    }
    for v in table.iter().filter(|v| is_derivative(v)) {
        write_unknown(&mut w, "ContinuousStateDerivative", v, Phase::Continuous)?;
    }
    for v in table
        .iter()
        .filter(|v| v.initial == Some(Initial::Calculated) && (v.causality == Causality::Output || is_derivative(v)))
    {
        write_unknown(&mut w, "InitialUnknown", v, Phase::Initialization)?;
    }
    w.write_event(Event::End(BytesEnd::new("ModelStructure")))?;

    w.write_event(Event::End(BytesEnd::new("fmiModelDescription")))?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}

fn write_unknown(w: &mut Writer<Vec<u8>>, element: &str, v: &Variable, phase: Phase) -> io::Result<()> {
    let vr = v.value_reference.to_string();
    let dependencies = v
        .dependencies(phase)
        .unwrap_or_default()
        .iter()
        .map(|k| k.value_reference.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    w.write_event(Event::Empty(
        BytesStart::new(element)
            .with_attributes([("valueReference", vr.as_str()), ("dependencies", dependencies.as_str())]),
    ))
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
    if let Some(min) = v.min {
        let min = match v.ty {
            VarType::Real => xml_double(min),
            _ => format!("{}", min as i64),
        };
        e.push_attribute(("min", min.as_str()));
    }
    match v.start(params) {
        Some(StartValue::Real(s)) => e.push_attribute(("start", xml_double(s).as_str())),
        Some(StartValue::Integer(s)) => e.push_attribute(("start", s.to_string().as_str())),
        None => {}
    }
    if let Some(state) = v.derivative_of() {
        e.push_attribute(("derivative", state.value_reference.to_string().as_str()));
    }
    w.write_event(Event::Empty(e))
}

#[cfg(test)]
mod tests {
    use super::*;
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
        let xml2 = crate::model_description(table1());
        let count = |xml: &str, tag: &str| xml.matches(tag).count();
        let s2 = &xml2[xml2.find("<ModelStructure>").unwrap()..];
        let between = |s: &str, a: &str, b: &str| s[s.find(a).unwrap()..s.find(b).unwrap()].matches("<Unknown").count();
        assert_eq!(count(&xml3, "<Output "), between(s2, "<Outputs>", "</Outputs>"));
        assert_eq!(count(&xml3, "<ContinuousStateDerivative "), between(s2, "<Derivatives>", "</Derivatives>"));
        assert_eq!(count(&xml3, "<InitialUnknown "), between(s2, "<InitialUnknowns>", "</InitialUnknowns>"));
    }
}
