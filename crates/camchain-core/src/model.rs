//! The frozen model: every parameter of the drive as flat SI values, compiled
//! once from a validated spec (`spec::ModelSpec`) and never changed by a run.

use std::f64::consts::PI;

use crate::error::{all_finite, err, finite, non_negative, positive, unit, ModelError};
use crate::forces::bushing::BushingSpec;
use crate::forces::camload::Load;
use crate::forces::contact::ContactLaw;
use crate::forces::drive::HarmonicSpec;
use crate::forces::hydraulic::Hydraulic;
use crate::forces::tensioner::TensionerLawSpec;
use crate::geometry::link::{LinkGeometry, LinkShape};
use crate::geometry::shoe::Shoe;
use crate::geometry::tooth::{outline_edges, ToothShape};
use crate::geometry::vec2::dot;
use crate::spec::{
    GuideSpec, InitialSpec, ModelSpec, SliderSpec, SprocketMotionSpec, SprocketSpec,
};
use crate::state::{Counts, Layout};

#[derive(Clone, Debug)]
pub enum SprocketMotion {
    Driver {
        omega: f64,
        harmonics: Vec<HarmonicSpec>,
        ramp_time: f64,
    },
    Free {
        inertia: f64,
        load: Load,
        friction_torque: f64,
        viscous_torque: f64,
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
    /// tan of the half tooth pitch less `TOOTH_REUSE_MARGIN`: a pin within
    /// this of its last tooth's centre line keeps that tooth.
    pub sector_tan: f64,
    /// Squared radii between which a pin is tested against this sprocket.
    pub detect_r2_min: f64,
    pub detect_r2_max: f64,
    /// As given, with the axis made a unit vector.
    pub slider: Option<SliderSpec>,
}

impl Sprocket {
    pub fn is_driver(&self) -> bool {
        matches!(self.motion, SprocketMotion::Driver { .. })
    }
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

#[derive(Clone, Debug)]
pub struct Tensioner {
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
    /// The oil chamber of a hydraulic tensioner, compiled (None: spring law).
    pub oil: Option<Hydraulic>,
    /// The plunger contact law (pad and stroke ends) stopping this plunger's mass.
    pub contact: ContactLaw,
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
    pub tensioners: Vec<Tensioner>,
    pub gravity: [f64; 2],
    pub tooth_contact: ContactLaw,
    pub guide_contact: ContactLaw,
    pub initial: InitialSpec,
    /// Where each element's states sit in `Data::q`, `v`, `f`.
    pub layout: Layout,
}

/// Angle [rad] inside a tooth sector's edge beyond which a pin keeps the
/// tooth of its last step: ten times the error of `fast_atan2`, which picks
/// the tooth otherwise, so both choices agree.
pub const TOOTH_REUSE_MARGIN: f64 = 1e-4;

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
        c.bushing.validate()?;
        if spec.travel_sense != 1.0 && spec.travel_sense != -1.0 {
            return err(format!(
                "travel_sense = {}: must be +1 (counter-clockwise) or -1 (clockwise)",
                spec.travel_sense
            ));
        }
        if c.closed && c.anchor.is_some() {
            return err("chain.anchor is only for an open strand (closed = false)".into());
        }
        if let Some(a) = c.anchor {
            all_finite("chain.anchor", &a)?;
        }
        all_finite("chain.end_force", &c.end_force)?;
        all_finite("gravity", &spec.gravity)?;
        let link = LinkGeometry::new(&c.shape)?;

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
            all_finite(name, v)?;
        }
        if init.sprocket_angle.len() != spec.sprockets.len() {
            return err(format!(
                "initial.sprocket_angle has {} values for {} sprockets",
                init.sprocket_angle.len(),
                spec.sprockets.len()
            ));
        }
        all_finite("initial.sprocket_angle", &init.sprocket_angle)?;
        if !init.sprocket_slide.is_empty() && init.sprocket_slide.len() != spec.sprockets.len() {
            return err(format!(
                "initial.sprocket_slide has {} values for {} sprockets",
                init.sprocket_slide.len(),
                spec.sprockets.len()
            ));
        }
        all_finite("initial.sprocket_slide", &init.sprocket_slide)?;

        let sprockets = spec
            .sprockets
            .iter()
            .enumerate()
            .map(|(i, s)| compile_sprocket(i, s, c.pitch, c.bushing.clearance, &link.shape))
            .collect::<Result<Vec<_>, _>>()?;
        let guides = spec
            .guides
            .iter()
            .enumerate()
            .map(|(i, g)| compile_guide(i, g))
            .collect::<Result<Vec<_>, _>>()?;
        if init.guide_angle.len() != guides.len() {
            return err(format!(
                "initial.guide_angle has {} values for {} guides",
                init.guide_angle.len(),
                guides.len()
            ));
        }
        all_finite("initial.guide_angle", &init.guide_angle)?;
        // Each plunger's pad and stops: the plunger law stopping its mass.
        let plunger_contact = spec.plunger_contact.compiled("plunger_contact")?;
        let mut tensioners = Vec::new();
        for (i, t) in spec.tensioners.iter().enumerate() {
            if t.guide >= guides.len() || guides[t.guide].pivot.is_none() {
                return err(format!(
                    "tensioners[{i}].guide = {}: must name a pivoting guide",
                    t.guide
                ));
            }
            let name = format!("tensioners[{i}]");
            positive(&format!("{name}.mass"), t.mass)?;
            positive(&format!("{name}.stroke"), t.stroke)?;
            all_finite(&format!("{name}.pad"), &t.pad)?;
            all_finite(&format!("{name}.tip_origin"), &t.tip_origin)?;
            t.law.validate(&format!("{name}.law"))?;
            tensioners.push(Tensioner {
                name: t.name.clone(),
                guide: t.guide,
                pad: t.pad,
                tip_origin: t.tip_origin,
                axis: unit(&format!("{name}.axis"), t.axis)?,
                mass: t.mass,
                stroke: t.stroke,
                law: t.law.clone(),
                oil: t.law.oil(&format!("{name}.law"))?,
                contact: plunger_contact.clone().stopping(t.mass),
            });
        }
        if init.plunger_x.len() != tensioners.len() {
            return err(format!(
                "initial.plunger_x has {} values for {} tensioners",
                init.plunger_x.len(),
                tensioners.len()
            ));
        }
        all_finite("initial.plunger_x", &init.plunger_x)?;
        // The damping ceiling of each law (forces::contact) is the peak of an
        // impact of the mass its contacts act on: a link at a pin (guide
        // contacts at the link ends, rollers; the mass of the step rule's
        // contact mode, which then decays at zeta_rest), a plunger on its pad
        // or stops (the arm it meets only lowers the mass). Dt-free: the step
        // rule counts it, it does not set it.
        let m_pin = pin_mass(c.link_mass, c.link_inertia, 0.5 * c.pitch);
        let tooth_contact = spec
            .tooth_contact
            .compiled("tooth_contact")?
            .stopping(m_pin);
        let guide_contact = spec
            .guide_contact
            .compiled("guide_contact")?
            .stopping(m_pin);

        let layout = Layout::new(
            &Counts {
                links: n,
                sprockets: sprockets.len(),
                guides: guides.len(),
                tensioners: tensioners.len(),
            },
            c.link_mass,
            c.link_inertia,
        );
        Ok(Model {
            n_links: n,
            pitch: c.pitch,
            half_pitch: 0.5 * c.pitch,
            link_mass: c.link_mass,
            link_inertia: c.link_inertia,
            shape: link.shape,
            back_offset: link.back_offset,
            back_half_length: link.back_half_length,
            bushing: c.bushing.clone(),
            closed: c.closed,
            anchor: c.anchor,
            end_force: c.end_force,
            sense: spec.travel_sense,
            sprockets,
            guides,
            tensioners,
            gravity: spec.gravity,
            tooth_contact,
            guide_contact,
            initial: spec.initial,
            layout,
        })
    }

    /// Mass of a link as seen at a pin, transverse to the link: the lightest
    /// point of the link an element acts on (sets the stable step).
    pub fn link_pin_mass(&self) -> f64 {
        pin_mass(self.link_mass, self.link_inertia, self.half_pitch)
    }
}

/// Mass of a rigid link (mass, inertia about its centre) at a pin half a
/// pitch from its centre, transverse to it: 1/m_pin = 1/m + (p/2)^2/I.
fn pin_mass(mass: f64, inertia: f64, half_pitch: f64) -> f64 {
    1.0 / (1.0 / mass + half_pitch * half_pitch / inertia)
}

fn compile_guide(i: usize, g: &GuideSpec) -> Result<Guide, ModelError> {
    let name = format!("guides[{i}]");
    if let Some(p) = g.pivot {
        all_finite(&format!("{name}.pivot"), &p)?;
        positive(&format!("{name}.inertia"), g.inertia)?;
    }
    non_negative(&format!("{name}.mass"), g.mass)?;
    all_finite(&format!("{name}.mass_centre"), &g.mass_centre)?;
    non_negative(&format!("{name}.rot_damping"), g.rot_damping)?;
    let shoes = g
        .shoes
        .iter()
        .enumerate()
        .map(|(k, s)| Shoe::new(&format!("{name}.shoes[{k}]"), s))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Guide {
        name: g.name.clone(),
        pivot: g.pivot,
        inertia: g.inertia,
        mass: g.mass,
        mass_centre: g.mass_centre,
        rot_damping: g.rot_damping,
        shoes,
    })
}

fn compile_sprocket(
    i: usize,
    s: &SprocketSpec,
    pitch: f64,
    clearance: f64,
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
    all_finite(&format!("sprockets[{i}].centre"), &s.centre)?;
    positive(&format!("sprockets[{i}].root_depth"), s.root_depth)?;
    non_negative(&format!("sprockets[{i}].tip_depth"), s.tip_depth)?;
    non_negative(&format!("sprockets[{i}].backlash"), s.backlash)?;
    let motion = match &s.motion {
        SprocketMotionSpec::Driver {
            omega,
            harmonics,
            ramp_time,
        } => {
            finite(&format!("sprockets[{i}].omega"), *omega)?;
            non_negative(&format!("sprockets[{i}].ramp_time"), *ramp_time)?;
            for (h, hs) in harmonics.iter().enumerate() {
                let name = format!("sprockets[{i}].harmonics[{h}]");
                positive(&format!("{name}.order"), hs.order)?;
                finite(&format!("{name}.amplitude"), hs.amplitude)?;
                finite(&format!("{name}.phase"), hs.phase)?;
            }
            SprocketMotion::Driver {
                omega: *omega,
                harmonics: harmonics.clone(),
                ramp_time: *ramp_time,
            }
        }
        SprocketMotionSpec::Free {
            inertia,
            load,
            friction_torque,
            viscous_torque,
        } => {
            positive(&format!("sprockets[{i}] '{}'.inertia", s.name), *inertia)?;
            non_negative(&format!("sprockets[{i}].friction_torque"), *friction_torque)?;
            non_negative(&format!("sprockets[{i}].viscous_torque"), *viscous_torque)?;
            SprocketMotion::Free {
                inertia: *inertia,
                load: Load::new(&format!("sprockets[{i}].load"), load)?,
                friction_torque: *friction_torque,
                viscous_torque: *viscous_torque,
            }
        }
    };
    let tooth = match (&s.tooth_outline, shape) {
        (None, _) => ToothShape::new(
            shape,
            pitch_radius,
            s.teeth,
            s.tip_depth,
            s.root_depth,
            s.backlash,
        ),
        (Some(points), LinkShape::Roller { .. }) => {
            outline_edges(pitch_radius, points).map(|edges| ToothShape::Outline { edges })
        }
        (Some(_), LinkShape::Silent { .. }) => Err(
            "tooth_outline is for roller chains (a silent chain's teeth follow its links' \
                 flanks)"
                .to_string(),
        ),
    }
    .map_err(|m| ModelError(format!("sprockets[{i}] '{}': {m}", s.name)))?;
    let step = 2.0 * PI / z;
    let tooth_cos = (0..s.teeth).map(|k| (k as f64 * step).cos()).collect();
    let tooth_sin = (0..s.teeth).map(|k| (k as f64 * step).sin()).collect();
    let r_min = (pitch_radius - 2.0 * s.root_depth).max(0.0);
    // A silent link's flanks reach flank_t_max from the pin (the flank behind
    // it from the next pin, off by at most the clearance and the stretch a
    // run allows): a pin riding that high over a tooth tip corner can touch it.
    let reach = match (&tooth, shape) {
        (ToothShape::Silent { tip, .. }, LinkShape::Silent { flank_t_max, .. }) => {
            dot(tip.origin, tip.origin).sqrt()
                + flank_t_max
                + clearance.max(0.0)
                + DIVERGED_STRETCH_PER_PITCH * pitch
        }
        _ => 0.0,
    };
    let r_max = (pitch_radius + 0.5 * pitch).max(reach);
    let slider = match &s.slider {
        Some(sl) => {
            let name = format!("sprockets[{i}].slider");
            positive(&format!("{name}.mass"), sl.mass)?;
            non_negative(&format!("{name}.stiffness"), sl.stiffness)?;
            finite(&format!("{name}.preload"), sl.preload)?;
            non_negative(&format!("{name}.damping"), sl.damping)?;
            Some(SliderSpec {
                axis: unit(&format!("{name}.axis"), sl.axis)?,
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
        sector_tan: (PI / z - TOOTH_REUSE_MARGIN).tan(),
        detect_r2_min: r_min * r_min,
        detect_r2_max: r_max * r_max,
        slider,
    })
}
