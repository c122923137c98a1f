//! The frozen model: every parameter of the drive as flat SI values, compiled
//! once from a validated spec and never changed by a run.
//!
//! `ModelSpec` is what the outside world (Python) hands over, as JSON or as a
//! struct; `Model::new` checks it and precomputes the derived geometry.

use serde::Deserialize;
use std::f64::consts::PI;
use std::fmt;

use crate::forces::camload::PeriodicTable;
use crate::forces::contact::ContactLaw;
use crate::geometry::tooth::ToothShape;

/// Bad model input: names the item and the value.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError(pub String);

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

fn err<T>(msg: String) -> Result<T, ModelError> {
    Err(ModelError(msg))
}

fn positive(name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        err(format!("{name} = {v}: must be a finite positive number"))
    }
}

fn non_negative(name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        err(format!("{name} = {v}: must be finite and >= 0"))
    }
}

/// `v` scaled to unit length; `name` is reported if it has none.
fn unit(name: &str, v: [f64; 2]) -> Result<[f64; 2], ModelError> {
    let length = (v[0] * v[0] + v[1] * v[1]).sqrt();
    positive(&format!("{name} length"), length)?;
    Ok([v[0] / length, v[1] / length])
}

// ---------------------------------------------------------------- spec ----

/// Radial bushing between neighbouring links (the pin joint with clearance).
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct BushingSpec {
    /// Radial stiffness beyond the clearance [N/m].
    pub stiffness: f64,
    /// Radial clearance [m].
    pub clearance: f64,
    /// Radial damping [N s/m], active once the pin bears.
    pub damping: f64,
    /// Half-width of the band over which the clearance edge is smoothed [m].
    #[serde(default)]
    pub smoothing: f64,
    /// Rotational stiffness between neighbouring links [N m/rad].
    #[serde(default)]
    pub rot_stiffness: f64,
    /// Rotational damping between neighbouring links [N m s/rad].
    #[serde(default)]
    pub rot_damping: f64,
}

/// Shape of one link row, in the link frame: xi along the pitch line (rear pin
/// at -p/2, front pin at +p/2), eta towards the inside of the loop.
#[derive(Deserialize, Clone, Debug)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LinkShapeSpec {
    /// Inverted-tooth link: straight outside flanks through the pins at
    /// `flank_angle` from the eta axis, straight back at eta = -back_offset.
    Silent {
        flank_angle: f64,
        back_offset: f64,
        back_half_length: f64,
        /// Flank segment runs from t_min to t_max along the flank from the pin [m].
        flank_t_min: f64,
        flank_t_max: f64,
    },
    /// Roller chain: a roller of this radius on each pin; plate edges at
    /// eta = -back_offset run on the guides.
    Roller {
        roller_radius: f64,
        back_offset: f64,
        back_half_length: f64,
    },
}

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

/// One harmonic of the crank speed fluctuation: `amplitude * cos(order * phi + phase)`.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct HarmonicSpec {
    pub order: f64,
    /// Speed amplitude [rad/s].
    pub amplitude: f64,
    #[serde(default)]
    pub phase: f64,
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

/// Load torque of a free sprocket, positive when it resists the rotation.
#[derive(Deserialize, Clone, Debug, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LoadSpec {
    #[default]
    None,
    Constant {
        torque: f64,
    },
    /// Torque versus cam angle on a uniform periodic grid over [0, 2 pi).
    Table {
        torque: Vec<f64>,
        phase: f64,
    },
    /// Valve-train tables on a uniform periodic grid over [0, 2 pi):
    /// T = J alpha + 1/2 J' omega^2 + V'.
    ValveTrain {
        j: Vec<f64>,
        dj_dtheta: Vec<f64>,
        dv_dtheta: Vec<f64>,
        phase: f64,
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
}

/// A guide shoe: an arc, convex towards the chain, in the guide frame (origin at
/// the pivot, or at the world origin for a fixed guide).
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct ShoeSpec {
    pub centre: [f64; 2],
    pub radius: f64,
    /// Direction (rad) from the arc centre to the middle of the shoe.
    pub mid_angle: f64,
    pub half_angle: f64,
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

/// A spring pushing the plunger out: force `preload - rate (x - x_ref)`, never < 0.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
pub struct PlungerSpringSpec {
    pub preload: f64,
    pub rate: f64,
    /// Plunger extension at which the preload is given (installed length) [m].
    pub x_ref: f64,
}

/// The force law of a tensioner. The hydraulic chamber model (DESIGN.md 4.2)
/// is a later law of this enum; it will add a pressure state to `Data`.
#[derive(Deserialize, Clone, Debug)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TensionerLawSpec {
    Spring {
        springs: Vec<PlungerSpringSpec>,
        damping: f64,
    },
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
    pub fn from_json(text: &str) -> Result<ModelSpec, ModelError> {
        serde_json::from_str(text).map_err(|e| ModelError(format!("model spec: {e}")))
    }
}

// ------------------------------------------------------ compiled model ----

#[derive(Clone, Debug)]
pub enum LinkShape {
    Silent {
        /// Front flank in the link frame: point at t = 0, unit direction, unit
        /// outward normal (the rear flank is the mirror xi -> -xi).
        flank_t_min: f64,
        flank_t_max: f64,
        flank_dir: [f64; 2],
        flank_normal: [f64; 2],
        flank_angle: f64,
    },
    Roller {
        roller_radius: f64,
    },
}

#[derive(Clone, Debug)]
pub enum SprocketMotion {
    Driver {
        omega: f64,
        harmonics: Vec<HarmonicSpec>,
    },
    Free {
        inertia: f64,
        load: Load,
        friction_torque: f64,
        viscous_torque: f64,
    },
}

#[derive(Clone, Debug)]
pub enum Load {
    None,
    Constant(f64),
    Table {
        torque: PeriodicTable,
        phase: f64,
    },
    ValveTrain {
        j: PeriodicTable,
        dj: PeriodicTable,
        dv: PeriodicTable,
        phase: f64,
    },
}

#[derive(Clone, Debug)]
pub struct Sprocket {
    pub name: String,
    pub teeth: usize,
    pub pitch_radius: f64,
    pub centre: [f64; 2],
    pub motion: SprocketMotion,
    pub tooth: ToothShape,
    /// cos/sin of k * 2 pi / z for every tooth k.
    pub tooth_cos: Vec<f64>,
    pub tooth_sin: Vec<f64>,
    /// Squared radii between which a pin is tested against this sprocket.
    pub detect_r2_min: f64,
    pub detect_r2_max: f64,
    pub slider: Option<SliderSpec>,
}

impl Sprocket {
    pub fn is_driver(&self) -> bool {
        matches!(self.motion, SprocketMotion::Driver { .. })
    }
}

#[derive(Clone, Debug)]
pub struct Shoe {
    pub centre: [f64; 2],
    pub radius: f64,
    pub mid_dir: [f64; 2],
    pub cos_half: f64,
    /// Distance from the middle of the arc to its ends, 2 R sin(half / 2) [m].
    pub mid_to_end: f64,
}

#[derive(Clone, Debug)]
pub struct Guide {
    pub name: String,
    pub pivot: Option<[f64; 2]>,
    pub inertia: f64,
    pub mass: f64,
    pub mass_centre: [f64; 2],
    pub rot_damping: f64,
    pub shoes: Vec<Shoe>,
}

/// The frozen model. Link parameters are shared by all links (one chain type).
#[derive(Clone, Debug)]
pub struct Model {
    pub n_links: usize,
    pub pitch: f64,
    pub half_pitch: f64,
    pub link_mass: f64,
    pub link_inertia: f64,
    pub shape: LinkShape,
    pub back_offset: f64,
    pub back_half_length: f64,
    pub bushing: BushingSpec,
    pub closed: bool,
    pub anchor: Option<[f64; 2]>,
    pub end_force: [f64; 2],
    pub sense: f64,
    pub sprockets: Vec<Sprocket>,
    pub guides: Vec<Guide>,
    /// As given, with the axis made a unit vector.
    pub tensioners: Vec<TensionerSpec>,
    pub gravity: [f64; 2],
    pub tooth_contact: ContactLaw,
    pub guide_contact: ContactLaw,
    pub plunger_contact: ContactLaw,
    pub initial: InitialSpec,
}

/// Bushing stretch beyond the clearance at which a run is declared diverged,
/// as a fraction of the pitch: a real chain breaks long before.
pub const DIVERGED_STRETCH_PER_PITCH: f64 = 0.1;

impl Model {
    pub fn from_json(text: &str) -> Result<Model, ModelError> {
        Model::new(ModelSpec::from_json(text)?)
    }

    pub fn new(spec: ModelSpec) -> Result<Model, ModelError> {
        let c = &spec.chain;
        let least = if c.closed { 3 } else { 1 };
        if c.n_links < least {
            return err(format!(
                "chain.n_links = {}: a {} needs at least {least}",
                c.n_links,
                if c.closed { "closed loop" } else { "strand" }
            ));
        }
        positive("chain.pitch", c.pitch)?;
        positive("chain.link_mass", c.link_mass)?;
        positive("chain.link_inertia", c.link_inertia)?;
        positive("chain.bushing.stiffness", c.bushing.stiffness)?;
        non_negative("chain.bushing.clearance", c.bushing.clearance)?;
        non_negative("chain.bushing.damping", c.bushing.damping)?;
        non_negative("chain.bushing.smoothing", c.bushing.smoothing)?;
        if c.bushing.smoothing > c.bushing.clearance {
            // The band would reach below zero offset: a force with no direction.
            return err(format!(
                "chain.bushing.smoothing = {} m: must not exceed chain.bushing.clearance = {} m",
                c.bushing.smoothing, c.bushing.clearance
            ));
        }
        non_negative("chain.bushing.rot_stiffness", c.bushing.rot_stiffness)?;
        non_negative("chain.bushing.rot_damping", c.bushing.rot_damping)?;
        if spec.travel_sense != 1.0 && spec.travel_sense != -1.0 {
            return err(format!(
                "travel_sense = {}: must be +1 (counter-clockwise) or -1 (clockwise)",
                spec.travel_sense
            ));
        }
        if c.closed && c.anchor.is_some() {
            return err("chain.anchor is only for an open strand (closed = false)".into());
        }
        let (shape, back_offset, back_half_length) = match &c.shape {
            LinkShapeSpec::Silent {
                flank_angle,
                back_offset,
                back_half_length,
                flank_t_min,
                flank_t_max,
            } => {
                if !(*flank_angle > 0.0 && *flank_angle < PI / 2.0) {
                    return err(format!(
                        "chain.shape.flank_angle = {flank_angle} rad: must lie in (0, pi/2)"
                    ));
                }
                non_negative("chain.shape.flank_t_min", *flank_t_min)?;
                if flank_t_max <= flank_t_min {
                    return err(format!(
                        "chain.shape.flank_t_max = {flank_t_max} must exceed flank_t_min = {flank_t_min}"
                    ));
                }
                let (s, co) = flank_angle.sin_cos();
                (
                    LinkShape::Silent {
                        flank_t_min: *flank_t_min,
                        flank_t_max: *flank_t_max,
                        flank_dir: [-s, co],
                        flank_normal: [co, s],
                        flank_angle: *flank_angle,
                    },
                    *back_offset,
                    *back_half_length,
                )
            }
            LinkShapeSpec::Roller {
                roller_radius,
                back_offset,
                back_half_length,
            } => {
                positive("chain.shape.roller_radius", *roller_radius)?;
                (
                    LinkShape::Roller {
                        roller_radius: *roller_radius,
                    },
                    *back_offset,
                    *back_half_length,
                )
            }
        };
        positive("chain.shape.back_half_length", back_half_length)?;

        let n = c.n_links;
        let init = &spec.initial;
        for (name, v) in [
            ("initial.link_x", &init.link_x),
            ("initial.link_y", &init.link_y),
            ("initial.link_angle", &init.link_angle),
        ] {
            if v.len() != n {
                return err(format!(
                    "{name} has {} values, chain has {n} links",
                    v.len()
                ));
            }
        }
        if init.sprocket_angle.len() != spec.sprockets.len() {
            return err(format!(
                "initial.sprocket_angle has {} values for {} sprockets",
                init.sprocket_angle.len(),
                spec.sprockets.len()
            ));
        }

        let mut sprockets = Vec::new();
        for (i, s) in spec.sprockets.iter().enumerate() {
            sprockets.push(compile_sprocket(i, s, c.pitch, &shape)?);
        }
        let mut guides = Vec::new();
        for (i, g) in spec.guides.iter().enumerate() {
            if g.pivot.is_some() {
                positive(&format!("guides[{i}].inertia"), g.inertia)?;
            }
            let mut shoes = Vec::new();
            for (k, s) in g.shoes.iter().enumerate() {
                positive(&format!("guides[{i}].shoes[{k}].radius"), s.radius)?;
                if !(s.half_angle > 0.0 && s.half_angle < PI) {
                    return err(format!(
                        "guides[{i}].shoes[{k}].half_angle = {}: must lie in (0, pi)",
                        s.half_angle
                    ));
                }
                shoes.push(Shoe {
                    centre: s.centre,
                    radius: s.radius,
                    mid_dir: [s.mid_angle.cos(), s.mid_angle.sin()],
                    cos_half: s.half_angle.cos(),
                    mid_to_end: 2.0 * s.radius * (0.5 * s.half_angle).sin(),
                });
            }
            guides.push(Guide {
                name: g.name.clone(),
                pivot: g.pivot,
                inertia: g.inertia,
                mass: g.mass,
                mass_centre: g.mass_centre,
                rot_damping: g.rot_damping,
                shoes,
            });
        }
        if init.guide_angle.len() != guides.len() {
            return err(format!(
                "initial.guide_angle has {} values for {} guides",
                init.guide_angle.len(),
                guides.len()
            ));
        }
        let mut tensioners = Vec::new();
        for (i, t) in spec.tensioners.iter().enumerate() {
            if t.guide >= guides.len() || guides[t.guide].pivot.is_none() {
                return err(format!(
                    "tensioners[{i}].guide = {}: must name a pivoting guide",
                    t.guide
                ));
            }
            positive(&format!("tensioners[{i}].mass"), t.mass)?;
            positive(&format!("tensioners[{i}].stroke"), t.stroke)?;
            tensioners.push(TensionerSpec {
                axis: unit(&format!("tensioners[{i}].axis"), t.axis)?,
                ..t.clone()
            });
        }
        if init.plunger_x.len() != tensioners.len() {
            return err(format!(
                "initial.plunger_x has {} values for {} tensioners",
                init.plunger_x.len(),
                tensioners.len()
            ));
        }
        spec.tooth_contact.validate("tooth_contact")?;
        spec.guide_contact.validate("guide_contact")?;
        spec.plunger_contact.validate("plunger_contact")?;

        Ok(Model {
            n_links: n,
            pitch: c.pitch,
            half_pitch: 0.5 * c.pitch,
            link_mass: c.link_mass,
            link_inertia: c.link_inertia,
            shape,
            back_offset,
            back_half_length,
            bushing: c.bushing.clone(),
            closed: c.closed,
            anchor: c.anchor,
            end_force: c.end_force,
            sense: spec.travel_sense,
            sprockets,
            guides,
            tensioners,
            gravity: spec.gravity,
            tooth_contact: spec.tooth_contact,
            guide_contact: spec.guide_contact,
            plunger_contact: spec.plunger_contact,
            initial: spec.initial,
        })
    }

    /// Mass of a link as seen at a pin, transverse to the link: the lightest
    /// point of the link an element acts on (sets the stable step).
    pub fn link_pin_mass(&self) -> f64 {
        1.0 / (1.0 / self.link_mass + self.half_pitch * self.half_pitch / self.link_inertia)
    }
}

fn compile_sprocket(
    i: usize,
    s: &SprocketSpec,
    pitch: f64,
    shape: &LinkShape,
) -> Result<Sprocket, ModelError> {
    if s.teeth < 6 {
        return err(format!(
            "sprockets[{i}] '{}': teeth = {}: need at least 6",
            s.name, s.teeth
        ));
    }
    let z = s.teeth as f64;
    let pitch_radius = pitch / (2.0 * (PI / z).sin());
    positive(&format!("sprockets[{i}].root_depth"), s.root_depth)?;
    non_negative(&format!("sprockets[{i}].tip_depth"), s.tip_depth)?;
    non_negative(&format!("sprockets[{i}].backlash"), s.backlash)?;
    match &s.motion {
        SprocketMotionSpec::Driver { omega, .. } => {
            if !omega.is_finite() {
                return err(format!("sprockets[{i}].omega = {omega}: must be finite"));
            }
        }
        SprocketMotionSpec::Free {
            inertia,
            friction_torque,
            viscous_torque,
            ..
        } => {
            positive(&format!("sprockets[{i}] '{}'.inertia", s.name), *inertia)?;
            non_negative(&format!("sprockets[{i}].friction_torque"), *friction_torque)?;
            non_negative(&format!("sprockets[{i}].viscous_torque"), *viscous_torque)?;
        }
    }
    let motion = match &s.motion {
        SprocketMotionSpec::Driver { omega, harmonics } => SprocketMotion::Driver {
            omega: *omega,
            harmonics: harmonics.clone(),
        },
        SprocketMotionSpec::Free {
            inertia,
            load,
            friction_torque,
            viscous_torque,
        } => SprocketMotion::Free {
            inertia: *inertia,
            load: compile_load(i, load)?,
            friction_torque: *friction_torque,
            viscous_torque: *viscous_torque,
        },
    };
    let tooth = ToothShape::new(
        shape,
        pitch_radius,
        s.teeth,
        s.tip_depth,
        s.root_depth,
        s.backlash,
    )
    .map_err(|m| ModelError(format!("sprockets[{i}] '{}': {m}", s.name)))?;
    let step = 2.0 * PI / z;
    let tooth_cos = (0..s.teeth).map(|k| (k as f64 * step).cos()).collect();
    let tooth_sin = (0..s.teeth).map(|k| (k as f64 * step).sin()).collect();
    let r_min = (pitch_radius - 2.0 * s.root_depth).max(0.0);
    let r_max = pitch_radius + 0.5 * pitch;
    let slider = match &s.slider {
        Some(sl) => {
            positive(&format!("sprockets[{i}].slider.mass"), sl.mass)?;
            non_negative(&format!("sprockets[{i}].slider.stiffness"), sl.stiffness)?;
            Some(SliderSpec {
                axis: unit(&format!("sprockets[{i}].slider.axis"), sl.axis)?,
                ..sl.clone()
            })
        }
        None => None,
    };
    Ok(Sprocket {
        name: s.name.clone(),
        teeth: s.teeth,
        pitch_radius,
        centre: s.centre,
        motion,
        tooth,
        tooth_cos,
        tooth_sin,
        detect_r2_min: r_min * r_min,
        detect_r2_max: r_max * r_max,
        slider,
    })
}

fn compile_load(i: usize, load: &LoadSpec) -> Result<Load, ModelError> {
    let table = |name: &str, v: &[f64]| {
        PeriodicTable::new(v.to_vec())
            .map_err(|m| ModelError(format!("sprockets[{i}].load.{name}: {m}")))
    };
    Ok(match load {
        LoadSpec::None => Load::None,
        LoadSpec::Constant { torque } => Load::Constant(*torque),
        LoadSpec::Table { torque, phase } => Load::Table {
            torque: table("torque", torque)?,
            phase: *phase,
        },
        LoadSpec::ValveTrain {
            j,
            dj_dtheta,
            dv_dtheta,
            phase,
        } => {
            if j.iter().any(|&v| v < 0.0) {
                return err(format!("sprockets[{i}].load.j: inertia must be >= 0"));
            }
            Load::ValveTrain {
                j: table("j", j)?,
                dj: table("dj_dtheta", dj_dtheta)?,
                dv: table("dv_dtheta", dv_dtheta)?,
                phase: *phase,
            }
        }
    })
}
