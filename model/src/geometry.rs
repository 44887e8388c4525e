//! Parameters from geometry: the rigid-body formulas that turn a rig's dimensions and
//! masses into the model's I0, L0, m1, l1 and J1, and the geometry file that describes them.
//!
//! The paper derives Table I this way: the arm is a uniform 65 g rod of 0.1414 m turning
//! about its end, plus the motor's rotor (I0 = ⅓·m·L² + 2.6e-5 kg·m²); the pendulum a
//! uniform 0.295 m rod hanging from its end (l1 = L/2, J1 = m·L²/12).
//!
//! What the model means by each value (see [`crate::Parameters`] and the dynamics): I0 is
//! everything that turns with the arm about the motor axis *except* the pendulum (arm,
//! hub, rotor, anything fixed to the arm such as the pendulum's encoder body); the
//! pendulum enters the arm's rotation as its mass m1 at the pivot (m1·L0²) and at its
//! centre of mass (m1·l1²·sin²θ1). J1 is the pendulum's inertia about its own centre of
//! mass, about the swing axis (parallel to the arm); m1·l1² + J1 is its inertia about the
//! pivot. The model has no term for the pendulum's own inertia about its long axis (for a
//! tube, m·(D² + d²)/8), so none is derived.
//!
//! # The geometry file
//!
//! TOML, SI units. Top-level keys (before the tables):
//!
//! | key | unit | meaning |
//! |---|---|---|
//! | `rotor_inertia` | kg·m² | the motor's rotor about its axis (default 0) |
//! | `hub_inertia` | kg·m² | the hub that holds the arm, about the motor axis (default 0) |
//! | `g` | m/s² | gravitational acceleration (default 9.81) |
//!
//! Tables `[arm]` and `[pendulum]`, each a rod or tube:
//!
//! | key | unit | meaning |
//! |---|---|---|
//! | `length` | m | the rod's length (required) |
//! | `mass` | kg | the rod's mass; or |
//! | `density` | kg/m³ | its material's density (mass = ρ·π/4·(D² − d²)·L; needs `outer_diameter`) |
//! | `outer_diameter` | m | D; absent: a slender rod, its thickness neglected |
//! | `inner_diameter` | m | d, 0 for a solid rod (default), below D for a tube |
//! | `axis` | — | where the joint axis crosses the rod: `"end"` (default) or `"centre"` |
//! | `pivot` | m | `[arm]` only: L0, from the motor axis to the pendulum's pivot along the arm (default: the arm's far end) |
//!
//! and any number of point masses `[[arm.point_mass]]`, `[[pendulum.point_mass]]`:
//!
//! | key | unit | meaning |
//! |---|---|---|
//! | `mass` | kg | the mass (required) |
//! | `distance` | m | from the joint axis along the arm (motor axis) or the pendulum (its pivot; positive towards the rod's far end) (required) |
//! | `name` | — | a label for the derivation comments (e.g. `"encoder"`) |
//!
//! Every mistake (an unknown key, a missing length, both `mass` and `density`, a negative
//! diameter, an inner diameter not below the outer one, …) is a [`GeometryError`] at its
//! line and column.

use crate::error::ModelError;
use crate::parameter_file::line_column;
use crate::params::{PARAMETERS, ParameterId, Parameters, table1};
use crate::scalar::Real;
use serde::Deserialize;
use toml::Spanned;

/// Inertia of a uniform rod or tube about a transverse axis through its centre [kg·m²]:
/// m·((D² + d²)/16 + L²/12), with mass `m` [kg], length `length` L [m], outer and inner
/// diameters `outer` D and `inner` d [m] (0 and 0 for a slender rod).
pub fn rod_inertia_about_centre<T: Real>(m: T, length: T, outer: T, inner: T) -> T {
    m * ((outer * outer + inner * inner) / T::cst(16.0) + length * length / T::cst(12.0))
}

/// Inertia of a uniform rod or tube about a transverse axis through one end [kg·m²]:
/// m·((D² + d²)/16 + L²/3), the centre's by the parallel-axis theorem at L/2 (symbols as in
/// [`rod_inertia_about_centre`]).
pub fn rod_inertia_about_end<T: Real>(m: T, length: T, outer: T, inner: T) -> T {
    parallel_axis(rod_inertia_about_centre(m, length, outer, inner), m, length / T::cst(2.0))
}

/// Parallel-axis theorem: the inertia [kg·m²] about an axis at distance `distance` d [m]
/// from the centre of mass, of a body of mass `m` [kg] and inertia `inertia_cm` [kg·m²]
/// about the parallel axis through its centre of mass: I_cm + m·d².
pub fn parallel_axis<T: Real>(inertia_cm: T, m: T, distance: T) -> T {
    inertia_cm + m * distance * distance
}

/// Mass [kg] of a rod or tube of density `density` ρ [kg/m³], length `length` L [m],
/// outer and inner diameters `outer` D and `inner` d [m]: ρ·π/4·(D² − d²)·L.
pub fn tube_mass<T: Real>(density: T, length: T, outer: T, inner: T) -> T {
    density * (outer * outer - inner * inner) * length * T::cst(core::f64::consts::FRAC_PI_4)
}

/// Where a joint axis crosses a rod.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// At one end: the rod reaches from the axis to distance L.
    End,
    /// At its centre: the rod reaches from −L/2 to L/2.
    Centre,
}

/// How a rod's mass is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mass {
    /// The mass itself [kg].
    Kilograms(f64),
    /// The material's density [kg/m³]; the mass follows from the dimensions ([`tube_mass`]).
    Density(f64),
}

/// A uniform rod or tube on a joint axis transverse to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rod {
    /// Length L [m].
    pub length: f64,
    /// Outer diameter D [m]; 0 for a slender rod (thickness neglected).
    pub outer_diameter: f64,
    /// Inner diameter d [m]; 0 for a solid rod.
    pub inner_diameter: f64,
    /// Its mass [kg] or density [kg/m³].
    pub mass: Mass,
    /// Where the joint axis crosses it.
    pub axis: Axis,
}

impl Rod {
    /// The rod's mass m [kg].
    pub fn mass(&self) -> f64 {
        match self.mass {
            Mass::Kilograms(m) => m,
            Mass::Density(rho) => tube_mass(rho, self.length, self.outer_diameter, self.inner_diameter),
        }
    }

    /// Distance of its centre of mass from the joint axis, along the rod [m]: L/2 or 0.
    pub fn centre_of_mass(&self) -> f64 {
        match self.axis {
            Axis::End => self.length / 2.0,
            Axis::Centre => 0.0,
        }
    }

    /// Inertia about a transverse axis through its centre of mass [kg·m²].
    pub fn inertia_about_centre(&self) -> f64 {
        rod_inertia_about_centre(self.mass(), self.length, self.outer_diameter, self.inner_diameter)
    }

    /// Inertia about the joint axis [kg·m²].
    pub fn inertia_about_axis(&self) -> f64 {
        parallel_axis(self.inertia_about_centre(), self.mass(), self.centre_of_mass())
    }

    /// The formula of [`Rod::inertia_about_axis`] in words, for derivation comments.
    fn formula(&self) -> &'static str {
        let thick = self.outer_diameter > 0.0;
        match (self.axis, thick) {
            (Axis::End, false) => "m·L²/3",
            (Axis::End, true) => "m·((D²+d²)/16 + L²/3)",
            (Axis::Centre, false) => "m·L²/12",
            (Axis::Centre, true) => "m·((D²+d²)/16 + L²/12)",
        }
    }

    /// The rod's kind and dimensions in words, for derivation comments:
    /// `rod (L = 0.1414 m, slender)`, `tube (L = 0.3 m, D = 0.01 m, d = 0.008 m)`.
    fn describe(&self) -> String {
        let kind = if self.inner_diameter > 0.0 { "tube" } else { "rod" };
        if self.outer_diameter > 0.0 {
            format!(
                "{kind} (L = {} m, D = {} m, d = {} m)",
                val(self.length),
                val(self.outer_diameter),
                val(self.inner_diameter)
            )
        } else {
            format!("{kind} (L = {} m, slender)", val(self.length))
        }
    }

    /// The rod's mass in words: `0.038 kg`, or `ρ·π/4·(D²−d²)·L = 0.0129 kg (ρ = 2700 kg/m³)`.
    fn describe_mass(&self) -> String {
        match self.mass {
            Mass::Kilograms(m) => format!("{} kg", val(m)),
            Mass::Density(rho) => format!("ρ·π/4·(D²−d²)·L = {} kg (ρ = {} kg/m³)", num(self.mass()), val(rho)),
        }
    }
}

/// A point mass on the arm or the pendulum.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMass {
    /// A label for derivation comments (e.g. `encoder`), if given.
    pub name: Option<String>,
    /// Its mass [kg].
    pub mass: f64,
    /// Its distance from the joint axis along the body [m] (on the pendulum, positive towards the rod's far end).
    pub distance: f64,
}

impl PointMass {
    /// Its label: the name given, or `point mass at d m`.
    fn label(&self) -> String {
        match &self.name {
            Some(n) => n.clone(),
            None => format!("point mass at {} m", self.distance),
        }
    }
}

/// The arm or the pendulum: a rod or tube and point masses fixed to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The rod or tube.
    pub rod: Rod,
    /// The point masses on it.
    pub point_masses: Vec<PointMass>,
}

impl Body {
    /// Total mass [kg].
    pub fn mass(&self) -> f64 {
        self.rod.mass() + self.point_masses.iter().map(|p| p.mass).sum::<f64>()
    }

    /// Distance of the centre of mass from the joint axis along the body [m].
    pub fn centre_of_mass(&self) -> f64 {
        let moment = self.rod.mass() * self.rod.centre_of_mass()
            + self.point_masses.iter().map(|p| p.mass * p.distance).sum::<f64>();
        moment / self.mass()
    }

    /// Inertia about the joint axis [kg·m²]: the rod's and m·d² of each point mass.
    pub fn inertia_about_axis(&self) -> f64 {
        self.rod.inertia_about_axis() + self.point_masses.iter().map(|p| p.mass * p.distance * p.distance).sum::<f64>()
    }

    /// Inertia about the transverse axis through the body's centre of mass [kg·m²]: each
    /// part's own inertia moved there by the parallel-axis theorem (no difference of large terms).
    pub fn inertia_about_centre(&self) -> f64 {
        let c = self.centre_of_mass();
        let rod = parallel_axis(self.rod.inertia_about_centre(), self.rod.mass(), self.rod.centre_of_mass() - c);
        rod + self.point_masses.iter().map(|p| parallel_axis(0.0, p.mass, p.distance - c)).sum::<f64>()
    }
}

/// A rig described by its geometry: what a geometry file gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// The arm, turning about the motor axis.
    pub arm: Body,
    /// Distance from the motor axis to the pendulum's pivot along the arm, L0 [m].
    pub pivot: f64,
    /// Whether the file gave `pivot` (otherwise it is the arm's far end).
    pub arm_pivot_given: bool,
    /// The pendulum, swinging about its pivot.
    pub pendulum: Body,
    /// The motor's rotor inertia about its axis [kg·m²].
    pub rotor_inertia: f64,
    /// The hub's inertia about the motor axis [kg·m²].
    pub hub_inertia: f64,
    /// Gravitational acceleration g [m/s²], if the file gives it (Table I's 9.81 otherwise).
    pub g: Option<f64>,
}

/// A geometry file that cannot be used: what is wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("geometry file, line {line}, column {column}: {message}")]
pub struct GeometryError {
    /// 1-based line of the problem.
    pub line: usize,
    /// 1-based column of the problem.
    pub column: usize,
    /// What is wrong there.
    pub message: String,
}

/// The model's parameters derived from a [`Geometry`], each derived one with how.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The parameters: derived ones from the geometry, the others (friction, eps) Table I's defaults.
    pub parameters: Parameters,
    /// How each parameter was obtained, in table order (`None`: not from the geometry).
    pub notes: Vec<(ParameterId, Option<String>)>,
}

impl Geometry {
    /// Reads a geometry file (see the [module documentation](self) for its keys and units).
    ///
    /// # Errors
    /// [`GeometryError`] at the line and column of a syntax error, an unknown or repeated
    /// key, a value of the wrong type or out of range, a missing required key, `mass` and
    /// `density` both given, or a pendulum whose centre of mass is not below its pivot.
    pub fn from_toml_str(text: &str) -> Result<Self, GeometryError> {
        let at = &Locator { text };
        let file: FileSpec = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            let message =
                e.message().trim().replace("unknown field", "unknown key").replace("expected one of", "known:");
            GeometryError { line, column, message }
        })?;
        let missing = |table: &str| {
            at.error(
                0..0,
                format!(
                    "no [{table}] table: a geometry file describes the arm ([arm]) and the pendulum ([pendulum]), \
                     each with `length` [m] and `mass` [kg] or `density` [kg/m³]"
                ),
            )
        };
        let arm_spec = file.arm.as_ref().ok_or_else(|| missing("arm"))?;
        let pendulum_spec = file.pendulum.as_ref().ok_or_else(|| missing("pendulum"))?;
        let arm = body(arm_spec, "arm", at)?;
        let pendulum = body(pendulum_spec, "pendulum", at)?;
        if let Some(p) = &pendulum_spec.get_ref().pivot {
            return Err(at.error(
                p.span(),
                "`pivot` belongs in [arm]: it is L0, the distance from the motor axis to the pendulum's pivot".into(),
            ));
        }
        let pivot = match &arm_spec.get_ref().pivot {
            Some(p) => positive(p, "arm", "pivot", "m", at)?,
            None => match arm.rod.axis {
                Axis::End => arm.rod.length,
                Axis::Centre => arm.rod.length / 2.0,
            },
        };
        let l1 = pendulum.centre_of_mass();
        if !(l1 > 0.0) {
            return Err(at.error(
                pendulum_spec.span(),
                format!(
                    "the pendulum's centre of mass is {} m from its pivot: the model needs it away from the pivot \
                     along the pendulum (l1 > 0: towards the rod's far end, where point-mass distances are positive)",
                    val(l1)
                ),
            ));
        }
        let top = |v: &Option<Spanned<f64>>, key: &str, unit: &str| -> Result<Option<f64>, GeometryError> {
            v.as_ref().map(|s| non_negative(s, "", key, unit, at)).transpose()
        };
        let rotor_inertia = top(&file.rotor_inertia, "rotor_inertia", "kg·m²")?.unwrap_or(0.0);
        let hub_inertia = top(&file.hub_inertia, "hub_inertia", "kg·m²")?.unwrap_or(0.0);
        let g = file.g.as_ref().map(|s| positive(s, "", "g", "m/s²", at)).transpose()?;
        let arm_pivot_given = arm_spec.get_ref().pivot.is_some();
        let geometry = Geometry { arm, pivot, arm_pivot_given, pendulum, rotor_inertia, hub_inertia, g };
        // Values each in range can still give an inertia that underflows to 0 or overflows.
        if let Err(e) = geometry.parameters().validate() {
            let span = match e {
                ModelError::InvalidParameter { name: "I0" | "L0", .. } => arm_spec.span(),
                _ => pendulum_spec.span(),
            };
            return Err(at.error(span, format!("the derived {e}")));
        }
        Ok(geometry)
    }

    /// The model's parameters (I0, L0, m1, l1, J1 and g; friction and eps keep their defaults).
    pub fn parameters(&self) -> Parameters {
        self.derive().parameters
    }

    /// The model's parameters and how each was derived.
    pub fn derive(&self) -> Derivation {
        let mut p = table1();
        let arm = &self.arm;
        p.i0 = self.rotor_inertia + self.hub_inertia + arm.inertia_about_axis();
        p.l0 = self.pivot;
        p.m1 = self.pendulum.mass();
        p.l1 = self.pendulum.centre_of_mass();
        p.j1 = self.pendulum.inertia_about_centre();
        p.g = self.g.unwrap_or(PARAMETERS[ParameterId::G.index()].default);

        let about = |rod: &Rod| match rod.axis {
            Axis::End => "about its end",
            Axis::Centre => "about its centre",
        };
        let mut i0 = format!(
            "arm {} {} {} = {} with m = {}",
            arm.rod.describe(),
            about(&arm.rod),
            arm.rod.formula(),
            num(arm.rod.inertia_about_axis()),
            arm.rod.describe_mass()
        );
        for pm in &arm.point_masses {
            i0.push_str(&format!(
                "; + {} m·d² = {} ({} kg at {} m)",
                pm.label(),
                num(pm.mass * pm.distance * pm.distance),
                val(pm.mass),
                val(pm.distance)
            ));
        }
        i0.push_str(&format!("; + rotor {} + hub {}", val(self.rotor_inertia), val(self.hub_inertia)));
        let l0 = if self.arm_pivot_given {
            format!("[arm] pivot = {} m", val(self.pivot))
        } else {
            format!(
                "the pendulum's pivot at the arm's far end ({})",
                if arm.rod.axis == Axis::End { "L" } else { "L/2" }
            )
        };
        let pend = &self.pendulum;
        let kind = if pend.rod.inner_diameter > 0.0 { "tube" } else { "rod" };
        let mut m1 = format!("pendulum {kind} {}", pend.rod.describe_mass());
        let rod_c = match pend.rod.axis {
            Axis::End => "L/2",
            Axis::Centre => "0 (about its centre)",
        };
        let (l1, j1);
        let rod_j = if pend.rod.outer_diameter > 0.0 { "m·((D²+d²)/16 + L²/12)" } else { "m·L²/12" };
        if pend.point_masses.is_empty() {
            l1 = format!("rod's centre at {rod_c}");
            j1 = format!("pendulum {} about its centre {rod_j}", pend.rod.describe());
        } else {
            let mut parts = format!("rod (its centre at {rod_c})");
            for pm in &pend.point_masses {
                m1.push_str(&format!(" + {} {} kg", pm.label(), val(pm.mass)));
                parts.push_str(&format!(", {} at {} m", pm.label(), val(pm.distance)));
            }
            l1 = format!("centre of mass of: {parts}");
            j1 = format!(
                "pendulum {} about its centre {rod_j} = {}, moved to the pendulum's centre of mass \
                 (+ m·(c − l1)²), + each point mass m·(d − l1)²",
                pend.rod.describe(),
                num(pend.rod.inertia_about_centre())
            );
        }
        let g = match self.g {
            Some(_) => "from the geometry file",
            None => "default",
        };
        let notes = ParameterId::ALL
            .into_iter()
            .map(|id| {
                let note = match id {
                    ParameterId::I0 => Some(i0.clone()),
                    ParameterId::L0 => Some(l0.clone()),
                    ParameterId::M1 => Some(m1.clone()),
                    ParameterId::L1 => Some(l1.clone()),
                    ParameterId::J1 => Some(j1.clone()),
                    ParameterId::G => Some(g.to_string()),
                    _ => None,
                };
                (id, note)
            })
            .collect();
        Derivation { parameters: p, notes }
    }

    /// The parameter file of the derived parameters, each line with its unit and how it was
    /// derived; [`crate::ParameterFile::from_toml_str`] reads it back to the same values.
    /// `source` names the geometry in the file's first line.
    pub fn to_parameter_file(&self, source: &str) -> String {
        let d = self.derive();
        let mut s = format!(
            "# Furuta pendulum parameters (SI units), derived from the geometry in {source}\n\
             # by `furuta rig-params`. Friction and eps are not geometric: they keep their defaults.\n"
        );
        for ((info, v), (_, note)) in PARAMETERS.iter().zip(d.parameters.to_array()).zip(&d.notes) {
            let how = note.as_deref().unwrap_or("not geometric: default");
            s.push_str(&format!("{} = {}  # [{}] {}\n", info.name, val(v), info.unit, how));
        }
        s
    }
}

/// A computed value for comments: six significant digits.
fn num(x: f64) -> String {
    format!("{x:.5e}")
}

/// A value exactly (the shortest decimal that reads back to it), in plain notation from
/// 0.001 to 10⁴ and in exponent notation otherwise.
fn val(x: f64) -> String {
    if x == 0.0 || (1e-3..1e4).contains(&x.abs()) { format!("{x:?}") } else { format!("{x:e}") }
}

/// The geometry file as read, every value with where it stands.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    g: Option<Spanned<f64>>,
    rotor_inertia: Option<Spanned<f64>>,
    hub_inertia: Option<Spanned<f64>>,
    arm: Option<Spanned<BodySpec>>,
    pendulum: Option<Spanned<BodySpec>>,
}

/// An `[arm]` or `[pendulum]` table as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BodySpec {
    length: Option<Spanned<f64>>,
    mass: Option<Spanned<f64>>,
    density: Option<Spanned<f64>>,
    outer_diameter: Option<Spanned<f64>>,
    inner_diameter: Option<Spanned<f64>>,
    axis: Option<Spanned<String>>,
    pivot: Option<Spanned<f64>>,
    #[serde(default)]
    point_mass: Vec<Spanned<PointSpec>>,
}

/// A `[[arm.point_mass]]` or `[[pendulum.point_mass]]` entry as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointSpec {
    name: Option<String>,
    mass: Option<Spanned<f64>>,
    distance: Option<Spanned<f64>>,
}

/// Locates messages in the geometry file's text.
struct Locator<'a> {
    /// The file's text.
    text: &'a str,
}

impl Locator<'_> {
    /// An error with `message` at the start of `span`.
    fn error(&self, span: core::ops::Range<usize>, message: String) -> GeometryError {
        let (line, column) = line_column(self.text, span.start);
        GeometryError { line, column, message }
    }

    /// The 1-based line of the start of `span`.
    fn line(&self, span: core::ops::Range<usize>) -> usize {
        line_column(self.text, span.start).0
    }
}

/// `key` of `[table]` (top level when empty), for messages.
fn key_name(table: &str, key: &str) -> String {
    if table.is_empty() { format!("`{key}`") } else { format!("[{table}] `{key}`") }
}

/// The value if finite, else an error at it.
fn finite(v: &Spanned<f64>, table: &str, key: &str, unit: &str, at: &Locator) -> Result<f64, GeometryError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(at.error(v.span(), format!("{} = {}: must be a finite number of {unit}", key_name(table, key), val(x))))
    }
}

/// The value if finite and > 0, else an error at it.
fn positive(v: &Spanned<f64>, table: &str, key: &str, unit: &str, at: &Locator) -> Result<f64, GeometryError> {
    let x = finite(v, table, key, unit, at)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(at.error(v.span(), format!("{} = {} {unit}: must be > 0", key_name(table, key), val(x))))
    }
}

/// The value if finite and ≥ 0, else an error at it.
fn non_negative(v: &Spanned<f64>, table: &str, key: &str, unit: &str, at: &Locator) -> Result<f64, GeometryError> {
    let x = finite(v, table, key, unit, at)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(at.error(v.span(), format!("{} = {} {unit}: must be >= 0", key_name(table, key), val(x))))
    }
}

/// The body of an `[arm]` or `[pendulum]` table, checked.
fn body(spec: &Spanned<BodySpec>, table: &str, at: &Locator) -> Result<Body, GeometryError> {
    let s = spec.get_ref();
    let length = match &s.length {
        Some(v) => positive(v, table, "length", "m", at)?,
        None => return Err(at.error(spec.span(), format!("[{table}] has no `length` [m]"))),
    };
    let outer = s.outer_diameter.as_ref().map(|v| positive(v, table, "outer_diameter", "m", at)).transpose()?;
    let inner = s.inner_diameter.as_ref().map(|v| non_negative(v, table, "inner_diameter", "m", at)).transpose()?;
    if let (Some(v), Some(d)) = (&s.inner_diameter, inner) {
        match (&s.outer_diameter, outer) {
            (Some(o), Some(big)) if d >= big => {
                let line = at.line(o.span());
                return Err(at.error(
                    v.span(),
                    format!(
                        "[{table}] `inner_diameter` = {} m is not below `outer_diameter` = {} m (line {line}): \
                         a tube's bore must be smaller than the tube",
                        val(d),
                        val(big)
                    ),
                ));
            }
            (None, _) if d > 0.0 => {
                return Err(at.error(v.span(), format!("[{table}] `inner_diameter` needs `outer_diameter` [m] too")));
            }
            _ => {}
        }
    }
    let mass = match (&s.mass, &s.density) {
        (Some(m), Some(rho)) => {
            let (first, second, later) = if m.span().start < rho.span().start {
                ("mass", "density", rho.span())
            } else {
                ("density", "mass", m.span())
            };
            let line = at.line(if first == "mass" { m.span() } else { rho.span() });
            return Err(at.error(
                later,
                format!(
                    "[{table}] gives both `{first}` (line {line}) and `{second}`: give the mass [kg] or the density \
                     [kg/m³], not both"
                ),
            ));
        }
        (Some(m), None) => Mass::Kilograms(positive(m, table, "mass", "kg", at)?),
        (None, Some(rho)) => {
            let r = positive(rho, table, "density", "kg/m³", at)?;
            if outer.is_none() {
                return Err(at.error(
                    rho.span(),
                    format!("[{table}] `density` needs `outer_diameter` [m] to give the mass (or give `mass` [kg])"),
                ));
            }
            Mass::Density(r)
        }
        (None, None) => {
            return Err(at.error(spec.span(), format!("[{table}] has neither `mass` [kg] nor `density` [kg/m³]")));
        }
    };
    let axis = match &s.axis {
        None => Axis::End,
        Some(a) => match a.get_ref().as_str() {
            "end" => Axis::End,
            "centre" | "center" => Axis::Centre,
            other => {
                return Err(
                    at.error(a.span(), format!("[{table}] `axis` = \"{other}\": must be \"end\" or \"centre\""))
                );
            }
        },
    };
    let rod = Rod { length, outer_diameter: outer.unwrap_or(0.0), inner_diameter: inner.unwrap_or(0.0), mass, axis };
    let point_table = format!("{table}.point_mass");
    let mut point_masses = Vec::with_capacity(s.point_mass.len());
    for pm in &s.point_mass {
        let p = pm.get_ref();
        let (Some(m), Some(d)) = (&p.mass, &p.distance) else {
            let what = if p.mass.is_none() { "`mass` [kg]" } else { "`distance` [m]" };
            return Err(at.error(pm.span(), format!("[[{point_table}]] has no {what}")));
        };
        point_masses.push(PointMass {
            name: p.name.clone(),
            mass: positive(m, &point_table, "mass", "kg", at)?,
            distance: finite(d, &point_table, "distance", "m", at)?,
        });
    }
    Ok(Body { rod, point_masses })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE1: &str = include_str!("../../resources/rigs/table1-geometry.toml");

    #[test]
    fn formulas_agree_with_their_definitions() {
        let (m, l) = (0.065, 0.1414);
        assert!((rod_inertia_about_end(m, l, 0.0, 0.0) - m * l * l / 3.0).abs() < 1e-18);
        assert!((rod_inertia_about_centre(m, l, 0.0, 0.0) - m * l * l / 12.0).abs() < 1e-18);
        // A thin-walled tube of diameter D about its centre: m·(D²/8 + L²/12).
        let d = 0.01;
        let thin = rod_inertia_about_centre(m, l, d, d);
        assert!((thin - m * (d * d / 8.0 + l * l / 12.0)).abs() < 1e-18);
        assert!((tube_mass(2700.0, 1.0, 0.02, 0.0) - 2700.0 * core::f64::consts::PI * 1e-4).abs() < 1e-12);
        assert_eq!(parallel_axis(1.0, 2.0, 3.0), 19.0);
    }

    #[test]
    fn the_papers_dimensions_give_table1() {
        let g = Geometry::from_toml_str(TABLE1).unwrap();
        let p = g.parameters();
        p.validate().unwrap();
        let t = table1();
        assert!((p.i0 - t.i0).abs() < 1e-7, "{}", p.i0);
        assert!((p.j1 - t.j1).abs() < 1e-7, "{}", p.j1);
        assert_eq!((p.l0, p.m1, p.l1, p.g), (t.l0, t.m1, t.l1, t.g));
    }

    #[test]
    fn pendulum_centre_inertia_is_the_pivot_inertia_moved() {
        let text = "[arm]\nlength = 0.1\nmass = 0.1\n[pendulum]\nlength = 0.2\nmass = 0.02\nouter_diameter = 0.01\n\
                    inner_diameter = 0.008\n[[pendulum.point_mass]]\nmass = 0.01\ndistance = 0.25\n";
        let g = Geometry::from_toml_str(text).unwrap();
        let p = g.parameters();
        let pivot = g.pendulum.inertia_about_axis();
        assert!((p.j1 + p.m1 * p.l1 * p.l1 - pivot).abs() < 1e-15 * pivot, "{} {}", p.j1, pivot);
        assert!((p.l1 - (0.02 * 0.1 + 0.01 * 0.25) / 0.03).abs() < 1e-15);
    }
}
