//! Mutable state of a run and its preallocated scratch, apart from the frozen
//! `Model` (MuJoCo's mjData). Positions, velocities and accelerations of every
//! body; per-joint tension and per-body force sums of the last evaluation.

use crate::model::Model;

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

#[derive(Clone, Debug)]
pub struct Data {
    pub time: f64,
    pub steps: u64,
    /// Hold drivers at their angle with zero speed (static pre-load).
    pub hold_drivers: bool,

    // Links: centre position, angle of the pitch line, velocities.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub phi: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub w: Vec<f64>,
    // Force and torque sums on links (last evaluation).
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub tq: Vec<f64>,
    // Kinematics scratch: cos/sin of link angles, pin positions and velocities.
    pub cs: Vec<f64>,
    pub sn: Vec<f64>,
    pub front: Vec<[f64; 2]>,
    pub rear: Vec<[f64; 2]>,
    pub front_v: Vec<[f64; 2]>,
    pub rear_v: Vec<[f64; 2]>,
    /// Radial bushing force of joint j (between link j-1 and link j) [N].
    pub tension: Vec<f64>,

    // Sprockets.
    pub sp_angle: Vec<f64>,
    pub sp_omega: Vec<f64>,
    pub sp_alpha: Vec<f64>,
    /// Torque of the chain on the sprocket about +z [N m].
    pub sp_chain_torque: Vec<f64>,
    /// Load torque (valve train, constant or table) about +z, J alpha excluded [N m].
    pub sp_load_torque: Vec<f64>,
    pub sp_slide: Vec<f64>,
    pub sp_slide_v: Vec<f64>,
    pub sp_slide_a: Vec<f64>,
    pub sp_force: Vec<[f64; 2]>,

    // Guides.
    pub g_angle: Vec<f64>,
    pub g_omega: Vec<f64>,
    pub g_alpha: Vec<f64>,
    pub g_torque: Vec<f64>,
    /// Sum of chain contact normal forces on the guide [N].
    pub g_normal_force: Vec<f64>,

    // Tensioner plungers.
    pub pl_x: Vec<f64>,
    pub pl_v: Vec<f64>,
    pub pl_a: Vec<f64>,
    /// Force of the plunger on the guide pad [N].
    pub pl_force: Vec<f64>,

    /// Largest bushing stretch beyond clearance in the last evaluation, and where.
    pub max_stretch: f64,
    pub max_stretch_joint: usize,
    /// The contact of the last evaluation nearest its law's detection depth:
    /// its depth as a share of that depth, the depth, and where.
    pub max_depth_share: f64,
    pub max_depth: f64,
    pub max_depth_where: (u8, usize, usize),
    pub status: Status,
}

impl Data {
    pub fn new(m: &Model) -> Data {
        let n = m.n_links;
        let ns = m.sprockets.len();
        let ng = m.guides.len();
        let nt = m.tensioners.len();
        let z = |k: usize| vec![0.0; k];
        let init = &m.initial;
        Data {
            time: 0.0,
            steps: 0,
            hold_drivers: false,
            x: init.link_x.clone(),
            y: init.link_y.clone(),
            phi: init.link_angle.clone(),
            vx: z(n),
            vy: z(n),
            w: z(n),
            fx: z(n),
            fy: z(n),
            tq: z(n),
            cs: init.link_angle.iter().map(|a| a.cos()).collect(),
            sn: init.link_angle.iter().map(|a| a.sin()).collect(),
            front: vec![[0.0; 2]; n],
            rear: vec![[0.0; 2]; n],
            front_v: vec![[0.0; 2]; n],
            rear_v: vec![[0.0; 2]; n],
            tension: z(n),
            sp_angle: init.sprocket_angle.clone(),
            sp_omega: z(ns),
            sp_alpha: z(ns),
            sp_chain_torque: z(ns),
            sp_load_torque: z(ns),
            sp_slide: z(ns),
            sp_slide_v: z(ns),
            sp_slide_a: z(ns),
            sp_force: vec![[0.0; 2]; ns],
            g_angle: init.guide_angle.clone(),
            g_omega: z(ng),
            g_alpha: z(ng),
            g_torque: z(ng),
            g_normal_force: z(ng),
            pl_x: init.plunger_x.clone(),
            pl_v: z(nt),
            pl_a: z(nt),
            pl_force: z(nt),
            max_stretch: 0.0,
            max_stretch_joint: 0,
            max_depth_share: 0.0,
            max_depth: 0.0,
            max_depth_where: (0, 0, 0),
            status: Status::Running,
        }
    }

    /// Recompute the link unit vectors from the angles (after angles are set
    /// from outside; the integrator turns them incrementally).
    pub fn sync_orientation(&mut self) {
        for i in 0..self.phi.len() {
            let (s, c) = self.phi[i].sin_cos();
            self.cs[i] = c;
            self.sn[i] = s;
        }
    }

    /// Kinetic energy of all moving bodies [J] (cam-load inertia J(theta) not included).
    pub fn kinetic_energy(&self, m: &Model) -> f64 {
        let mut e = 0.0;
        for i in 0..m.n_links {
            e += 0.5 * m.link_mass * (self.vx[i].powi(2) + self.vy[i].powi(2))
                + 0.5 * m.link_inertia * self.w[i].powi(2);
        }
        for (k, s) in m.sprockets.iter().enumerate() {
            if let crate::model::SprocketMotion::Free { inertia, .. } = s.motion {
                e += 0.5 * inertia * self.sp_omega[k].powi(2);
            }
            if let Some(sl) = &s.slider {
                e += 0.5 * sl.mass * self.sp_slide_v[k].powi(2);
            }
        }
        for (g, guide) in m.guides.iter().enumerate() {
            e += 0.5 * guide.inertia * self.g_omega[g].powi(2);
        }
        for (t, ten) in m.tensioners.iter().enumerate() {
            e += 0.5 * ten.mass * self.pl_v[t].powi(2);
        }
        e
    }
}
