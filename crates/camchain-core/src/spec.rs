//! The model spec: what the outside world (Python) hands over, as JSON or as a
//! struct, all SI. Each law's own parameters are declared with the law
//! (`forces::*`, `geometry::*`); `Model::new` checks the spec and compiles it.

use serde::Deserialize;

use crate::error::ModelError;
use crate::forces::bushing::BushingSpec;
use crate::forces::camload::LoadSpec;
use crate::forces::contact::ContactLaw;
use crate::forces::drive::HarmonicSpec;
use crate::forces::tensioner::TensionerLawSpec;
use crate::geometry::link::LinkShapeSpec;
use crate::geometry::shoe::ShoeSpec;

#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    pub n_links: usize,
    pub pitch: f64,
    pub link_mass: f64,
    pub link_inertia: f64,
    pub shape: LinkShapeSpec,
    pub bushing: BushingSpec,
    /// Closed loop (a drive) or an open strand (test rigs).
    #[serde(default = "yes")]
    pub closed: bool,
    /// Open strand only: ground point the rear pin of link 0 is bushed to.
    #[serde(default)]
    pub anchor: Option<[f64; 2]>,
    /// Open strand only: constant force on the front pin of the last link [N].
    #[serde(default)]
    pub end_force: [f64; 2],
}

fn yes() -> bool {
    true
}

/// What turns a sprocket or resists it.
#[derive(Deserialize, Clone, Debug)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SprocketMotionSpec {
    /// Prescribed speed (the crank): mean `omega` [rad/s] plus harmonics.
    Driver {
        omega: f64,
        #[serde(default)]
        harmonics: Vec<HarmonicSpec>,
        /// Start-up: the speed rises from rest over this time [s] (0: none).
        #[serde(default)]
        ramp_time: f64,
    },
    /// Free body with inertia and a load torque.
    Free {
        inertia: f64,
        #[serde(default)]
        load: LoadSpec,
        /// Bearing friction: constant [N m] (smoothed sign) and viscous [N m s].
        #[serde(default)]
        friction_torque: f64,
        #[serde(default)]
        viscous_torque: f64,
    },
}

/// Sprocket centre on a spring-loaded slider (tensioning sprocket).
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct SliderSpec {
    /// Unit axis along which the centre moves (spring pushes along +axis).
    pub axis: [f64; 2],
    pub mass: f64,
    pub stiffness: f64,
    /// Spring force at zero slide [N].
    pub preload: f64,
    pub damping: f64,
}

#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct SprocketSpec {
    pub name: String,
    pub teeth: usize,
    pub centre: [f64; 2],
    pub motion: SprocketMotionSpec,
    /// Tooth tip below the pitch circle [m] (silent) and tooth root depth [m].
    pub tip_depth: f64,
    pub root_depth: f64,
    /// Flank clearance per side (tooth thinner than the link V) [m].
    #[serde(default)]
    pub backlash: f64,
    #[serde(default)]
    pub slider: Option<SliderSpec>,
    /// Roller chain: the tooth space as a polyline of (radial offset from the
    /// seated pin, w along the travel) points [m], instead of the ISO 606 seat.
    #[serde(default)]
    pub tooth_outline: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct GuideSpec {
    pub name: String,
    /// None: fixed in the engine. Some: pivots about this world point.
    #[serde(default)]
    pub pivot: Option<[f64; 2]>,
    #[serde(default)]
    pub inertia: f64,
    #[serde(default)]
    pub mass: f64,
    /// Mass centre in the guide frame (gravity torque) [m].
    #[serde(default)]
    pub mass_centre: [f64; 2],
    #[serde(default)]
    pub rot_damping: f64,
    pub shoes: Vec<ShoeSpec>,
}

/// Plunger in a body fixed to the engine, pushing a pad on a pivoting guide.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct TensionerSpec {
    pub name: String,
    pub guide: usize,
    /// Pad point on the guide, guide frame [m].
    pub pad: [f64; 2],
    /// World position of the plunger tip at extension x = 0 [m].
    pub tip_origin: [f64; 2],
    /// Unit axis along which the plunger extends (towards the pad).
    pub axis: [f64; 2],
    pub mass: f64,
    pub stroke: f64,
    pub law: TensionerLawSpec,
}

/// Initial positions (from the assembly in Python); velocities start at zero
/// unless set by `assembly::set_belt_velocity`.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    pub link_x: Vec<f64>,
    pub link_y: Vec<f64>,
    pub link_angle: Vec<f64>,
    pub sprocket_angle: Vec<f64>,
    #[serde(default)]
    pub guide_angle: Vec<f64>,
    #[serde(default)]
    pub plunger_x: Vec<f64>,
    /// Slide of each sprocket along its slider (empty: all 0, the drawn centres).
    #[serde(default)]
    pub sprocket_slide: Vec<f64>,
}

#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    pub chain: ChainSpec,
    /// +1: the chain travels counter-clockwise round the loop, -1: clockwise.
    pub travel_sense: f64,
    #[serde(default)]
    pub sprockets: Vec<SprocketSpec>,
    #[serde(default)]
    pub guides: Vec<GuideSpec>,
    #[serde(default)]
    pub tensioners: Vec<TensionerSpec>,
    #[serde(default)]
    pub gravity: [f64; 2],
    pub tooth_contact: ContactLaw,
    pub guide_contact: ContactLaw,
    /// Plunger tip on the guide pad and the plunger stroke stops.
    pub plunger_contact: ContactLaw,
    pub initial: InitialSpec,
}

impl ModelSpec {
    /// Parse the JSON spec. Non-finite numbers as Python writes them (`NaN`,
    /// `Infinity`, `-Infinity`; not JSON) are refused naming their field.
    pub fn from_json(text: &str) -> Result<ModelSpec, ModelError> {
        let marked = mark_non_finite(text);
        if marked.len() != text.len() {
            let value: serde_json::Value = serde_json::from_str(&marked)
                .map_err(|e| ModelError(format!("model spec: {e}")))?;
            if let Some((path, token)) = find_marked(&value, String::new()) {
                return Err(ModelError(format!(
                    "model spec: {path} = {token}: must be a finite number"
                )));
            }
        }
        serde_json::from_str(text).map_err(|e| ModelError(format!("model spec: {e}")))
    }
}

/// Marks a non-finite token in `mark_non_finite`'s output (a string no name holds).
const MARK: &str = "\\u0000non-finite:";

/// `text` with each bare `NaN`, `Infinity`, `-Infinity` (outside strings)
/// turned into the string `"\u0000non-finite:<token>"`.
fn mark_non_finite(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let (mut in_string, mut escaped) = (false, false);
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if in_string {
            in_string = escaped || c != '"';
            escaped = !escaped && c == '\\';
        } else if c == '"' {
            in_string = true;
        } else if let Some(token) = ["NaN", "Infinity", "-Infinity"]
            .into_iter()
            .find(|t| rest.starts_with(t))
        {
            out.push('"');
            out.push_str(MARK);
            out.push_str(token);
            out.push('"');
            rest = &rest[token.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// Path (`chain.link_mass`, `initial.link_x[3]`) and token of the first marked value.
fn find_marked(value: &serde_json::Value, path: String) -> Option<(String, String)> {
    use serde_json::Value;
    match value {
        Value::String(s) => s
            .strip_prefix("\u{0}non-finite:")
            .map(|token| (path, token.to_string())),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, v)| find_marked(v, format!("{path}[{i}]"))),
        Value::Object(map) => map.iter().find_map(|(k, v)| {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            find_marked(v, p)
        }),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_number_is_refused_naming_its_field() {
        let text = r#"{"chain": {"n_links": 3, "pitch": NaN, "name": "a \"NaN\" Infinity"},
            "initial": {"link_x": [0.0, -Infinity]}}"#;
        let e = ModelSpec::from_json(text).unwrap_err().0;
        assert!(e.starts_with("model spec: chain.pitch = NaN"), "{e}");
        let e = ModelSpec::from_json(r#"{"initial": {"link_x": [0.0, -Infinity]}}"#)
            .unwrap_err()
            .0;
        assert_eq!(
            e,
            "model spec: initial.link_x[1] = -Infinity: must be a finite number"
        );
        // Inside a string the tokens are text.
        let quoted = r#"{"a": "NaN \" Infinity"}"#;
        assert_eq!(mark_non_finite(quoted), quoted);
    }
}
