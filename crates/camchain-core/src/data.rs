//! Mutable state of a run and its preallocated scratch, apart from the frozen
//! `Model` (MuJoCo's mjData). Positions `q`, velocities `v` and their rates
//! `f` of every body in one layout (`state::Layout`, ranges in `Model::layout`);
//! per-element outputs and the contact list of the last evaluation.

use crate::contact_memory::ContactMemory;
use crate::geometry::Contact;
use crate::model::{Model, SprocketMotion};
use crate::state::{links, Layout};

/// How a run stands. A diverged run keeps its state and records up to the step
/// that failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Running,
    Diverged {
        time: f64,
        element: String,
        detail: String,
    },
}

/// The other body of a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Against {
    /// A tooth of sprocket k.
    Tooth(usize),
    /// A shoe of guide g.
    Guide(usize),
}

/// One contact of a link found by detection, applied afterwards.
#[derive(Clone, Copy, Debug)]
pub struct LinkContact {
    pub link: usize,
    pub against: Against,
    pub contact: Contact,
    /// Which contact of this link and body it is, the same from step to step
    /// while it stays closed (the key of its `ContactMemory`).
    pub feature: u32,
    /// Tangential friction reaches the link (not through a free roller).
    pub friction: bool,
    /// Force on the link [N], filled in when the contact is applied.
    pub force: [f64; 2],
}

/// Pin kinematics of the links (from the state, every evaluation).
#[derive(Clone, Debug)]
pub struct Pins {
    pub front: Vec<[f64; 2]>,
    pub rear: Vec<[f64; 2]>,
    pub front_v: Vec<[f64; 2]>,
    pub rear_v: Vec<[f64; 2]>,
}

/// What a pin joint adds to its two links (bushing stage): force x, y and
/// torque on the rear pin of the link ahead, and the negated reaction on the
/// front pin of the link behind; -0.0 for a term that does not exist.
#[derive(Clone, Copy, Debug)]
pub struct JointTerms {
    pub rear: [f64; 3],
    pub front: [f64; 3],
}

impl JointTerms {
    pub const NONE: JointTerms = JointTerms {
        rear: [-0.0; 3],
        front: [-0.0; 3],
    };
}

/// Where a contact is, for the divergence diagnostic: (kind, body, link).
pub const WHERE_TOOTH: u8 = 1;
pub const WHERE_GUIDE: u8 = 2;
pub const WHERE_PLUNGER: u8 = 3;

/// Where the last evaluation came nearest to breaking (divergence check).
#[derive(Clone, Debug, Default)]
pub struct Extremes {
    /// Largest bushing stretch beyond clearance, and where.
    pub max_stretch: f64,
    pub max_stretch_joint: usize,
    /// The contact nearest its law's detection depth: its depth as a share
    /// of that depth, the depth, and where (`WHERE_*`).
    pub max_depth_share: f64,
    pub max_depth: f64,
    pub max_depth_where: (u8, usize, usize),
}

impl Extremes {
    /// Keep the contact nearest its detection depth `limit` (contact laws may
    /// differ in it), for the divergence check.
    #[inline(always)]
    pub fn note_depth(&mut self, depth: f64, limit: f64, kind: u8, body: usize, link: usize) {
        let share = depth / limit;
        if share > self.max_depth_share {
            self.max_depth_share = share;
            self.max_depth = depth;
            self.max_depth_where = (kind, body, link);
        }
    }
}

#[derive(Clone, Debug)]
pub struct Data {
    pub time: f64,
    pub steps: u64,
    /// Hold drivers at their angle with zero speed (static pre-load).
    pub hold_drivers: bool,
    /// No friction at the contacts and pins (static pre-load, `assembly::relax`).
    pub frictionless: bool,
    pub layout: Layout,

    /// Positions, velocities and rates, laid out by `layout`. For a block of
    /// `Inertia::Mass` the rate is a force, else an acceleration (see `state`).
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub f: Vec<f64>,
    /// cos/sin of the link angles, turned with them in the drift.
    pub cs: Vec<f64>,
    pub sn: Vec<f64>,
    pub pins: Pins,

    /// Radial bushing force of joint j (between link j-1 and link j) [N].
    pub tension: Vec<f64>,
    /// Per joint, its radial terms and its turning torque on the link ahead
    /// and (negated) on the link behind: scratch of the bushing stage.
    pub joint_terms: Vec<JointTerms>,
    /// Per joint: pin offset length and direction `[r, ux, uy]` (bushing stage).
    pub joint_axis: Vec<[f64; 3]>,
    pub joint_turn: Vec<[f64; 2]>,
    /// Contacts of the links, in detection order.
    pub contacts: Vec<LinkContact>,
    /// Impact speed and friction anchor of each closed link contact.
    pub memory: ContactMemory,
    /// Pin friction of joint j: the relative angle of its links at which its
    /// anchor holds no torque (NaN: anchor at the next evaluation) [rad].
    pub pin_anchor: Vec<f64>,
    /// Per sprocket and pin (rear pins, then the front pin of the last link):
    /// the tooth nearest the pin at the last detection (u32::MAX: none yet).
    pub last_tooth: Vec<u32>,
    /// Torque of the chain on the sprocket about +z [N m].
    pub sp_chain_torque: Vec<f64>,
    /// Load torque (valve train, constant or table) about +z, J alpha excluded [N m].
    pub sp_load_torque: Vec<f64>,
    /// Force of the chain on the sprocket [N].
    pub sp_force: Vec<[f64; 2]>,
    /// Sum of the normal forces of the chain on the sprocket's teeth [N].
    pub sp_tooth_force: Vec<f64>,
    /// Force of the slider (spring and damper) pushing the sprocket along its axis [N].
    pub sp_slider_force: Vec<f64>,
    pub g_torque: Vec<f64>,
    /// Sum of chain contact normal forces on the guide [N].
    pub g_normal_force: Vec<f64>,
    /// Force of the plunger on the guide pad [N].
    pub pl_force: Vec<f64>,
    /// 1 while the plunger tip touches its pad, else 0.
    pub pl_contact: Vec<f64>,
    /// Hydraulic tensioners: high-pressure chamber pressure (gauge) [Pa] and
    /// open share of the check valve, advanced by `integrate::drift_oil` with
    /// the plunger's drift speed (not first-order blocks of the layout: their
    /// rate would lag the plunger by a step and pump energy into the oil
    /// spring); flows of the last evaluation [m^3/s].
    pub pl_pressure: Vec<f64>,
    pub pl_valve_open: Vec<f64>,
    pub pl_valve_flow: Vec<f64>,
    pub pl_leak_flow: Vec<f64>,
    /// Impact speed of the plunger on its pad and on a stroke stop while in
    /// contact, 0 while open [m/s].
    pub pl_pad_impact: Vec<f64>,
    pub pl_stop_impact: Vec<f64>,
    /// Furthest extension reached (the ratchet's reference) [m].
    pub pl_reached: Vec<f64>,

    pub extremes: Extremes,
    pub status: Status,
}

macro_rules! block {
    ($get:ident, $get_mut:ident, $vec:ident, $range:ident) => {
        pub fn $get(&self) -> &[f64] {
            &self.$vec[self.layout.$range.clone()]
        }
        pub fn $get_mut(&mut self) -> &mut [f64] {
            &mut self.$vec[self.layout.$range.clone()]
        }
    };
}

impl Data {
    pub fn new(m: &Model) -> Data {
        let n = m.n_links;
        let ns = m.sprockets.len();
        let ng = m.guides.len();
        let nt = m.tensioners.len();
        let z = |k: usize| vec![0.0; k];
        let l = &m.layout;
        let init = &m.initial;
        let mut q = z(l.len);
        for (range, v) in [
            (&l.link_x, &init.link_x),
            (&l.link_y, &init.link_y),
            (&l.link_angle, &init.link_angle),
            (&l.sprocket_angle, &init.sprocket_angle),
            (&l.guide_angle, &init.guide_angle),
            (&l.plunger_x, &init.plunger_x),
            (&l.sprocket_slide, &init.sprocket_slide),
        ] {
            if !v.is_empty() || range.is_empty() {
                q[range.clone()].copy_from_slice(v);
            }
        }
        Data {
            time: 0.0,
            steps: 0,
            hold_drivers: false,
            frictionless: false,
            layout: l.clone(),
            q,
            v: z(l.len),
            f: z(l.len),
            cs: init.link_angle.iter().map(|a| a.cos()).collect(),
            sn: init.link_angle.iter().map(|a| a.sin()).collect(),
            pins: Pins {
                front: vec![[0.0; 2]; n],
                rear: vec![[0.0; 2]; n],
                front_v: vec![[0.0; 2]; n],
                rear_v: vec![[0.0; 2]; n],
            },
            tension: z(n),
            joint_terms: vec![JointTerms::NONE; n],
            joint_axis: vec![[0.0; 3]; n],
            joint_turn: vec![[-0.0; 2]; n],
            contacts: Vec::with_capacity(4 * n),
            memory: ContactMemory::new(n),
            pin_anchor: vec![f64::NAN; n],
            last_tooth: vec![u32::MAX; ns * (n + 1)],
            sp_chain_torque: z(ns),
            sp_load_torque: z(ns),
            sp_force: vec![[0.0; 2]; ns],
            sp_tooth_force: z(ns),
            sp_slider_force: z(ns),
            g_torque: z(ng),
            g_normal_force: z(ng),
            pl_force: z(nt),
            pl_contact: z(nt),
            pl_pressure: m
                .tensioners
                .iter()
                .map(|t| t.oil.map_or(0.0, |o| o.supply_pressure))
                .collect(),
            pl_valve_open: z(nt),
            pl_valve_flow: z(nt),
            pl_leak_flow: z(nt),
            pl_pad_impact: z(nt),
            pl_stop_impact: z(nt),
            pl_reached: init.plunger_x.clone(),
            extremes: Extremes::default(),
            status: Status::Running,
        }
    }

    block!(x, x_mut, q, link_x);
    block!(y, y_mut, q, link_y);
    block!(phi, phi_mut, q, link_angle);
    block!(vx, vx_mut, v, link_x);
    block!(vy, vy_mut, v, link_y);
    block!(w, w_mut, v, link_angle);
    block!(sp_angle, sp_angle_mut, q, sprocket_angle);
    block!(sp_omega, sp_omega_mut, v, sprocket_angle);
    block!(sp_slide, sp_slide_mut, q, sprocket_slide);
    block!(sp_slide_v, sp_slide_v_mut, v, sprocket_slide);
    block!(g_angle, g_angle_mut, q, guide_angle);
    block!(g_omega, g_omega_mut, v, guide_angle);
    block!(pl_x, pl_x_mut, q, plunger_x);
    block!(pl_v, pl_v_mut, v, plunger_x);

    /// Recompute the link unit vectors from the angles (after angles are set
    /// from outside; the integrator turns them incrementally).
    pub fn sync_orientation(&mut self) {
        let r = self.layout.link_angle.clone();
        for (i, a) in self.q[r].iter().enumerate() {
            let (s, c) = a.sin_cos();
            self.cs[i] = c;
            self.sn[i] = s;
        }
    }

    /// Kinetic energy of all moving bodies [J] (cam-load inertia J(theta) not included).
    pub fn kinetic_energy(&self, m: &Model) -> f64 {
        let mut e = 0.0;
        let (vx, vy, w) = links(&self.layout, &self.v);
        for i in 0..m.n_links {
            e += 0.5 * m.link_mass * (vx[i].powi(2) + vy[i].powi(2))
                + 0.5 * m.link_inertia * w[i].powi(2);
        }
        for (k, s) in m.sprockets.iter().enumerate() {
            if let SprocketMotion::Free { inertia, .. } = s.motion {
                e += 0.5 * inertia * self.sp_omega()[k].powi(2);
            }
            if let Some(sl) = &s.slider {
                e += 0.5 * sl.mass * self.sp_slide_v()[k].powi(2);
            }
        }
        for (g, guide) in m.guides.iter().enumerate() {
            e += 0.5 * guide.inertia * self.g_omega()[g].powi(2);
        }
        for (t, ten) in m.tensioners.iter().enumerate() {
            e += 0.5 * ten.mass * self.pl_v()[t].powi(2);
        }
        e
    }
}
