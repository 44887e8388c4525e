//! The walk over the variable table both modelDescription.xml writers share (FMI 2.0 in
//! `description`, FMI 3.0 in `description3`): the root element, the interfaces and their
//! capabilities, the units, the log categories, the default experiment, the variables and
//! ModelStructure's unknowns, in that order, each version spelling them its own way
//! ([`Spelling`]).

use furuta_fmu::{
    Category, Causality, DEFAULT_TOLERANCE, Defaults, Initial, MODEL_IDENTIFIER, Phase, Slot, StartValue, VarType,
    Variable, guid_for, variables_for,
};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use std::borrow::Cow;
use std::io;

/// DefaultExperiment: start time \[s\].
pub(crate) const DEFAULT_START_TIME: f64 = 0.0;
/// DefaultExperiment: stop time \[s\] (the paper's 3 s experiment).
pub(crate) const DEFAULT_STOP_TIME: f64 = 3.0;
/// DefaultExperiment: communication step \[s\].
pub(crate) const DEFAULT_STEP_SIZE: f64 = 1e-3;

/// SI base-unit exponents of a unit: (kg, m, s, A, rad).
pub(crate) struct UnitDef {
    /// The unit's name, as the variables' `unit` attributes spell it.
    pub(crate) name: &'static str,
    /// Exponent of kg.
    pub(crate) kg: i32,
    /// Exponent of m.
    pub(crate) m: i32,
    /// Exponent of s.
    pub(crate) s: i32,
    /// Exponent of A.
    pub(crate) a: i32,
    /// Exponent of rad.
    pub(crate) rad: i32,
}

pub(crate) const UNITS: [UnitDef; 18] = [
    UnitDef { name: "s", kg: 0, m: 0, s: 1, a: 0, rad: 0 },
    UnitDef { name: "rad", kg: 0, m: 0, s: 0, a: 0, rad: 1 },
    UnitDef { name: "rad/s", kg: 0, m: 0, s: -1, a: 0, rad: 1 },
    UnitDef { name: "rad/s2", kg: 0, m: 0, s: -2, a: 0, rad: 1 },
    UnitDef { name: "N.m", kg: 1, m: 2, s: -2, a: 0, rad: 0 },
    UnitDef { name: "N.m.s/rad", kg: 1, m: 2, s: -1, a: 0, rad: -1 },
    UnitDef { name: "N.m/rad", kg: 1, m: 2, s: -2, a: 0, rad: -1 },
    UnitDef { name: "kg.m2", kg: 1, m: 2, s: 0, a: 0, rad: 0 },
    UnitDef { name: "kg", kg: 1, m: 0, s: 0, a: 0, rad: 0 },
    UnitDef { name: "m", kg: 0, m: 1, s: 0, a: 0, rad: 0 },
    UnitDef { name: "m/s2", kg: 0, m: 1, s: -2, a: 0, rad: 0 },
    UnitDef { name: "J", kg: 1, m: 2, s: -2, a: 0, rad: 0 },
    UnitDef { name: "A", kg: 0, m: 0, s: 0, a: 1, rad: 0 },
    UnitDef { name: "V", kg: 1, m: 2, s: -3, a: -1, rad: 0 },
    UnitDef { name: "Ohm", kg: 1, m: 2, s: -3, a: -2, rad: 0 },
    UnitDef { name: "N.m/A", kg: 1, m: 2, s: -2, a: -1, rad: 0 },
    UnitDef { name: "H", kg: 1, m: 2, s: -2, a: -2, rad: 0 },
    UnitDef { name: "A/s", kg: 0, m: 0, s: -1, a: 1, rad: 0 },
];

/// Shortest decimal that reads back as the same `f64`, in xs:double syntax.
pub(crate) fn xml_double(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "INF".into() } else { "-INF".into() };
    }
    let a = v.abs();
    if a == 0.0 || (1e-3..1e7).contains(&a) { format!("{v}") } else { format!("{v:e}") }
}

/// The `description` attribute of fmiModelDescription (FMI 2.0 and 3.0).
pub(crate) const MODEL_DESCRIPTION: &str =
    "Furuta (rotary inverted) pendulum of Antonio-Cruz et al. (2015), eqs. (10)-(11), with joint friction";

/// `<UnitDefinitions>` (the same element in FMI 2.0 and 3.0): each unit of [`UNITS`] a
/// variable of `table` uses, with its exponents of the SI base units kg, m, s, A and rad.
pub(crate) fn write_unit_definitions(w: &mut Writer<Vec<u8>>, table: &[Variable]) -> io::Result<()> {
    w.write_event(Event::Start(BytesStart::new("UnitDefinitions")))?;
    for u in UNITS.iter().filter(|u| table.iter().any(|v| v.unit == Some(u.name))) {
        w.write_event(Event::Start(BytesStart::new("Unit").with_attributes([("name", u.name)])))?;
        let mut base = BytesStart::new("BaseUnit");
        for (name, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("A", u.a), ("rad", u.rad)] {
            if e != 0 {
                base.push_attribute((name, e.to_string().as_str()));
            }
        }
        w.write_event(Event::Empty(base))?;
        w.write_event(Event::End(BytesEnd::new("Unit")))?;
    }
    w.write_event(Event::End(BytesEnd::new("UnitDefinitions")))
}

/// `<DefaultExperiment>` (FMI 2.0 and 3.0): start time, stop time \[s\], relative tolerance
/// and communication step size \[s\] of the paper's experiment.
pub(crate) fn write_default_experiment(w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let (start, stop, step, tol) = (
        xml_double(DEFAULT_START_TIME),
        xml_double(DEFAULT_STOP_TIME),
        xml_double(DEFAULT_STEP_SIZE),
        xml_double(DEFAULT_TOLERANCE),
    );
    w.write_event(Event::Empty(BytesStart::new("DefaultExperiment").with_attributes([
        ("startTime", start.as_str()),
        ("stopTime", stop.as_str()),
        ("tolerance", tol.as_str()),
        ("stepSize", step.as_str()),
    ])))
}

/// The attributes of an element, in the order written.
pub(crate) type Attributes = &'static [(&'static str, &'static str)];

/// How one FMI version spells what [`write`] walks: everything in which the FMI 2.0 and 3.0
/// descriptions differ.
pub(crate) struct Spelling {
    /// fmiModelDescription's `fmiVersion`.
    pub fmi_version: &'static str,
    /// The attribute of fmiModelDescription that carries the GUID (`guid`, `instantiationToken`).
    pub token_attribute: &'static str,
    /// The attributes of fmiModelDescription after `variableNamingConvention`.
    pub root_tail: Attributes,
    /// The capabilities both interfaces share.
    pub shared: Attributes,
    /// Whether the shared capabilities come before each interface's own (FMI 3.0) or after
    /// them (FMI 2.0's schema order).
    pub shared_first: bool,
    /// The ModelExchange element's own attributes.
    pub model_exchange: Attributes,
    /// The CoSimulation element's own attributes.
    pub co_simulation: Attributes,
    /// A log category's description.
    pub category_description: fn(Category) -> Cow<'static, str>,
    /// Writes one variable of ModelVariables with its start value from the defaults.
    pub write_variable: fn(&mut Writer<Vec<u8>>, &Variable, &Defaults) -> io::Result<()>,
    /// ModelStructure's three lists (the outputs, the state derivatives, the initial unknowns):
    /// the element that groups each (FMI 2.0) or none (FMI 3.0), and the element of one unknown.
    pub lists: [(Option<&'static str>, &'static str); 3],
    /// The attribute by which an unknown and its dependencies name variables (`index`,
    /// `valueReference`), and the number it gives a variable.
    pub reference: (&'static str, fn(&Variable) -> usize),
}

/// The modelDescription.xml of an FMU packed with `params`, in `spelling`.
pub(crate) fn write(spelling: &Spelling, params: &Defaults) -> io::Result<Vec<u8>> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let guid = guid_for(params);
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("furuta-fmu {version}");
    let root = BytesStart::new("fmiModelDescription").with_attributes(
        [
            ("fmiVersion", spelling.fmi_version),
            ("modelName", MODEL_IDENTIFIER),
            (spelling.token_attribute, guid.as_str()),
            ("description", MODEL_DESCRIPTION),
            ("version", version),
            ("generationTool", tool.as_str()),
            ("variableNamingConvention", "flat"),
        ]
        .into_iter()
        .chain(spelling.root_tail.iter().copied()),
    );
    w.write_event(Event::Start(root))?;

    let interface = |name, own: Attributes| {
        let head = [("modelIdentifier", MODEL_IDENTIFIER), ("needsExecutionTool", "false")];
        let (first, second) = if spelling.shared_first { (spelling.shared, own) } else { (own, spelling.shared) };
        BytesStart::new(name)
            .with_attributes(head.into_iter().chain(first.iter().copied()).chain(second.iter().copied()))
    };
    w.write_event(Event::Empty(interface("ModelExchange", spelling.model_exchange)))?;
    w.write_event(Event::Empty(interface("CoSimulation", spelling.co_simulation)))?;

    let table = variables_for(params.drive);
    write_unit_definitions(&mut w, table)?;

    w.write_event(Event::Start(BytesStart::new("LogCategories")))?;
    for c in Category::ALL {
        let description = (spelling.category_description)(c);
        w.write_event(Event::Empty(
            BytesStart::new("Category").with_attributes([("name", c.name()), ("description", description.as_ref())]),
        ))?;
    }
    w.write_event(Event::End(BytesEnd::new("LogCategories")))?;

    write_default_experiment(&mut w)?;

    w.write_event(Event::Start(BytesStart::new("ModelVariables")))?;
    for v in table {
        (spelling.write_variable)(&mut w, v, params)?;
    }
    w.write_event(Event::End(BytesEnd::new("ModelVariables")))?;

    w.write_event(Event::Start(BytesStart::new("ModelStructure")))?;
    let is_derivative = |v: &Variable| matches!(v.slot, Slot::Derivative(_));
    let outputs = table.iter().filter(|v| v.causality == Causality::Output);
    let derivatives = table.iter().filter(|v| is_derivative(v));
    let initial = table
        .iter()
        .filter(|v| v.initial == Some(Initial::Calculated) && (v.causality == Causality::Output || is_derivative(v)));
    let [outputs_list, derivatives_list, initial_list] = spelling.lists;
    for ((group, element), unknowns, phase) in [
        (outputs_list, outputs.collect::<Vec<_>>(), Phase::Continuous),
        (derivatives_list, derivatives.collect(), Phase::Continuous),
        (initial_list, initial.collect(), Phase::Initialization),
    ] {
        if let Some(group) = group {
            w.write_event(Event::Start(BytesStart::new(group)))?;
        }
        for v in unknowns {
            write_unknown(&mut w, spelling.reference, element, v, phase)?;
        }
        if let Some(group) = group {
            w.write_event(Event::End(BytesEnd::new(group)))?;
        }
    }
    w.write_event(Event::End(BytesEnd::new("ModelStructure")))?;

    w.write_event(Event::End(BytesEnd::new("fmiModelDescription")))?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}

/// One unknown of ModelStructure: `element` naming `v` and its dependencies in `phase` by
/// `reference` (attribute name and number).
fn write_unknown(
    w: &mut Writer<Vec<u8>>,
    (attribute, number): (&'static str, fn(&Variable) -> usize),
    element: &str,
    v: &Variable,
    phase: Phase,
) -> io::Result<()> {
    let own = number(v).to_string();
    let dependencies =
        v.dependencies(phase).unwrap_or_default().iter().map(|k| number(k).to_string()).collect::<Vec<_>>().join(" ");
    w.write_event(Event::Empty(
        BytesStart::new(element).with_attributes([(attribute, own.as_str()), ("dependencies", dependencies.as_str())]),
    ))
}

/// The `min` attribute of `v`, if it has a lower bound: a double for a Real, an integer otherwise.
pub(crate) fn min_attribute(v: &Variable) -> Option<String> {
    v.min.map(|min| match v.ty {
        VarType::Real => xml_double(min),
        _ => format!("{}", min as i64),
    })
}

/// The `start` attribute of `v` in an FMU packed with `params`, if it has a start value.
pub(crate) fn start_attribute(v: &Variable, params: &Defaults) -> Option<String> {
    match v.start(params) {
        Some(StartValue::Real(s)) => Some(xml_double(s)),
        Some(StartValue::Integer(s)) => Some(s.to_string()),
        None => None,
    }
}
