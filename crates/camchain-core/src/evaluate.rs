//! The stages of a force evaluation beside the bushings (`joints`) and the
//! contacts (`contacts`): pin kinematics, tensioners, and the accelerations
//! of the free sprockets, sliders and guides. Their order is
//! `integrate::evaluate_with`.

use crate::data::{Data, WHERE_PLUNGER};
use crate::forces::camload::{friction_torque, load_torque};
use crate::forces::contact::MIN_IMPACT_SPEED;
use crate::forces::tensioner::plunger_force;
use crate::geometry::vec2::{add, cross, dot, rotate, scale, spin, sub};
use crate::model::{Model, SprocketMotion};
use crate::state::links;

/// Pin positions and velocities from the link states (the bushing stage
/// then starts the link force sums).
/// Inlined: as an outlined call (it has two callers) the tw550 step ran 17 %
/// slower (56 vs 48 ns per link-step).
#[inline(always)]
pub fn kinematics(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let hp = m.half_pitch;
    let l = &m.layout;
    let (xs, ys, _) = links(l, &d.q);
    let (vxs, vys, ws) = links(l, &d.v);
    let (xs, ys, vxs, vys, ws) = (&xs[..n], &ys[..n], &vxs[..n], &vys[..n], &ws[..n]);
    let (cs, sn) = (&d.cs[..n], &d.sn[..n]);
    let p = &mut d.pins;
    let (front, rear) = (&mut p.front[..n], &mut p.rear[..n]);
    let (front_v, rear_v) = (&mut p.front_v[..n], &mut p.rear_v[..n]);
    for i in 0..n {
        let (ax, ay) = (hp * cs[i], hp * sn[i]);
        let (x, y, w) = (xs[i], ys[i], ws[i]);
        front[i] = [x + ax, y + ay];
        rear[i] = [x - ax, y - ay];
        front_v[i] = [vxs[i] - w * ay, vys[i] + w * ax];
        rear_v[i] = [vxs[i] + w * ay, vys[i] - w * ax];
    }
}

/// The impact speed of a plunger contact kept in `memory` (0 while open):
/// the approach `rate` when it closes.
#[inline(always)]
fn impact_speed(memory: &mut f64, rate: f64) -> f64 {
    if *memory == 0.0 {
        *memory = rate.max(MIN_IMPACT_SPEED);
    }
    *memory
}

pub(crate) fn tensioners(m: &Model, d: &mut Data) {
    let l = &m.layout;
    for (t, ten) in m.tensioners.iter().enumerate() {
        let law = &ten.contact;
        let g = ten.guide;
        let guide = &m.guides[g];
        let pivot = guide.pivot.expect("tensioner guide pivots");
        let (sa, ca) = d.q[l.guide_angle.start + g].sin_cos();
        let arm = rotate(ten.pad, ca, sa);
        let pad = add(pivot, arm);
        let pad_v = spin(d.v[l.guide_angle.start + g], arm);
        let (x, v) = (d.q[l.plunger_x.start + t], d.v[l.plunger_x.start + t]);
        let tip = add(ten.tip_origin, scale(ten.axis, x));
        let depth = dot(sub(tip, pad), ten.axis);
        let mut f_pad = 0.0;
        if depth > 0.0 {
            d.extremes
                .note_depth(depth, law.max_depth, WHERE_PLUNGER, t, 0);
            let rate = v - dot(pad_v, ten.axis);
            let impact = impact_speed(&mut d.pl_pad_impact[t], rate);
            f_pad = law.normal_force(depth, rate, impact);
            d.g_torque[g] += cross(arm, scale(ten.axis, f_pad));
        } else {
            d.pl_pad_impact[t] = 0.0;
        }
        let oil_force = match &ten.oil {
            Some(oil) => {
                let p = d.pl_pressure[t];
                let q = oil.flows(p, d.pl_valve_open[t]);
                d.pl_valve_flow[t] = q.valve;
                d.pl_leak_flow[t] = q.leak;
                oil.force(p)
            }
            None => 0.0,
        };
        let mut f =
            plunger_force(&ten.law, x, v, oil_force) - f_pad + ten.mass * dot(m.gravity, ten.axis);
        // Stroke ends (the inner one raised by a ratchet) as stiff stops.
        let floor = ten
            .law
            .ratchet_backlash()
            .map_or(0.0, |b| (d.pl_reached[t] - b).max(0.0));
        if x < floor {
            let impact = impact_speed(&mut d.pl_stop_impact[t], -v);
            f += law.normal_force(floor - x, -v, impact);
        } else if x > ten.stroke {
            let impact = impact_speed(&mut d.pl_stop_impact[t], v);
            f -= law.normal_force(x - ten.stroke, v, impact);
        } else {
            d.pl_stop_impact[t] = 0.0;
        }
        d.pl_force[t] = f_pad;
        d.pl_contact[t] = if f_pad > 0.0 { 1.0 } else { 0.0 };
        d.f[l.plunger_x.start + t] = f / ten.mass;
    }
}

pub(crate) fn guide_and_sprocket_motion(m: &Model, d: &mut Data) {
    let l = &m.layout;
    for (g, guide) in m.guides.iter().enumerate() {
        let k = l.guide_angle.start + g;
        if guide.pivot.is_none() {
            d.f[k] = 0.0;
            continue;
        }
        let (sa, ca) = d.q[k].sin_cos();
        let arm = rotate(guide.mass_centre, ca, sa);
        let tq =
            d.g_torque[g] + cross(arm, scale(m.gravity, guide.mass)) - guide.rot_damping * d.v[k];
        d.f[k] = tq / guide.inertia;
    }
    for (k, sp) in m.sprockets.iter().enumerate() {
        let a = l.sprocket_angle.start + k;
        if let SprocketMotion::Free {
            inertia,
            load,
            friction_torque: tf,
            viscous_torque: tv,
        } = &sp.motion
        {
            let omega = d.v[a];
            let (j_extra, t_load) = load_torque(load, m.sense, d.q[a], omega);
            d.sp_load_torque[k] = t_load;
            let tq = d.sp_chain_torque[k] + t_load + friction_torque(*tf, *tv, omega);
            d.f[a] = tq / (inertia + j_extra);
        } else {
            d.f[a] = 0.0;
        }
        if let Some(sl) = &sp.slider {
            let s = l.sprocket_slide.start + k;
            let f = dot(d.sp_force[k], sl.axis) + sl.preload
                - sl.stiffness * d.q[s]
                - sl.damping * d.v[s]
                + sl.mass * dot(m.gravity, sl.axis);
            d.sp_slider_force[k] = sl.preload - sl.stiffness * d.q[s] - sl.damping * d.v[s];
            d.f[s] = f / sl.mass;
        }
    }
}
