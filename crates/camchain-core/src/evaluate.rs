//! One force evaluation: kinematics -> contact detection -> forces
//! (bushings, tooth and guide contacts, tensioner, loads, drive) ->
//! accelerations of the free sprockets, guides, plungers and sliders.
//! Link accelerations are the force sums over mass, taken by the integrator.

use std::f64::consts::TAU;

use crate::data::Data;
use crate::forces::bushing;
use crate::forces::camload::{friction_torque, load_torque};
use crate::forces::contact::ContactLaw;
use crate::forces::tensioner::plunger_force;
use crate::geometry::pair::{circle_edge, circle_in_arc, edge_edge, Edge};
use crate::geometry::shoe::place;
use crate::geometry::tooth::{edge_to_world, ToothShape};
use crate::geometry::vec2::{add, cross, dot, fast_atan2, rotate, scale, spin, sub};
use crate::geometry::{pair::point_convex_arc, Contact};
use crate::model::{LinkShape, Model, SprocketMotion};

/// Where a contact is, for the divergence diagnostic: (kind, body, link).
pub const WHERE_TOOTH: u8 = 1;
pub const WHERE_GUIDE: u8 = 2;
pub const WHERE_PLUNGER: u8 = 3;

/// The other body of a contact: its velocity field and where its reaction goes.
struct Body {
    centre: [f64; 2],
    velocity: [f64; 2],
    omega: f64,
}

/// Apply one contact between link `i` and `body`; returns the force on the link.
#[inline(always)]
fn apply_contact(
    d: &mut Data,
    i: usize,
    c: &Contact,
    body: &Body,
    law: &ContactLaw,
    with_friction: bool,
) -> [f64; 2] {
    let r_link = [c.point[0] - d.x[i], c.point[1] - d.y[i]];
    let v_link = add([d.vx[i], d.vy[i]], spin(d.w[i], r_link));
    let v_body = add(body.velocity, spin(body.omega, sub(c.point, body.centre)));
    let rel = sub(v_link, v_body);
    let n = c.normal;
    let fn_ = law.normal_force(c.depth, -dot(rel, n));
    let mut f = scale(n, fn_);
    if with_friction {
        let t = [-n[1], n[0]];
        let ft = law.friction_force(fn_, dot(rel, t));
        f = add(f, scale(t, ft));
    }
    d.fx[i] += f[0];
    d.fy[i] += f[1];
    d.tq[i] += cross(r_link, f);
    f
}

/// Keep the contact nearest its detection depth `limit` (contact laws may
/// differ in it), for the divergence check.
#[inline(always)]
pub(crate) fn note_depth(d: &mut Data, depth: f64, limit: f64, kind: u8, body: usize, link: usize) {
    let share = depth / limit;
    if share > d.max_depth_share {
        d.max_depth_share = share;
        d.max_depth = depth;
        d.max_depth_where = (kind, body, link);
    }
}

/// Pin positions and velocities from the link states; force sums reset to gravity.
/// Inlined: as an outlined call (it has two callers) the tw550 step ran 17 %
/// slower (56 vs 48 ns per link-step).
#[inline(always)]
pub fn kinematics(m: &Model, d: &mut Data) {
    let hp = m.half_pitch;
    let (gx, gy) = (m.gravity[0] * m.link_mass, m.gravity[1] * m.link_mass);
    for i in 0..m.n_links {
        let (c, s) = (d.cs[i], d.sn[i]);
        let (ax, ay) = (hp * c, hp * s);
        let (x, y, w) = (d.x[i], d.y[i], d.w[i]);
        d.front[i] = [x + ax, y + ay];
        d.rear[i] = [x - ax, y - ay];
        d.front_v[i] = [d.vx[i] - w * ay, d.vy[i] + w * ax];
        d.rear_v[i] = [d.vx[i] + w * ay, d.vy[i] - w * ax];
        d.fx[i] = gx;
        d.fy[i] = gy;
        d.tq[i] = 0.0;
    }
}

/// Bushing between a pin point `pa` (velocity `va`) of body a and the rear pin
/// of link b; returns the radial force and adds the force on b. The caller
/// applies the reaction to a.
#[inline(always)]
fn bushing_on_rear(m: &Model, d: &mut Data, pa: [f64; 2], va: [f64; 2], b: usize) -> [f64; 2] {
    let dx = pa[0] - d.rear[b][0];
    let dy = pa[1] - d.rear[b][1];
    let r = (dx * dx + dy * dy).sqrt();
    if r < 1e-15 {
        d.tension[b] = 0.0;
        return [0.0, 0.0];
    }
    let inv = 1.0 / r;
    let (ux, uy) = (dx * inv, dy * inv);
    let r_dot = (va[0] - d.rear_v[b][0]) * ux + (va[1] - d.rear_v[b][1]) * uy;
    let f = bushing::radial_force(&m.bushing, r, r_dot);
    let stretch = r - m.bushing.clearance;
    if stretch > d.max_stretch {
        d.max_stretch = stretch;
        d.max_stretch_joint = b;
    }
    d.tension[b] = f;
    let (fx, fy) = (f * ux, f * uy);
    d.fx[b] += fx;
    d.fy[b] += fy;
    // Rear pin sits at -half pitch along the link.
    let (ax, ay) = (m.half_pitch * d.cs[b], m.half_pitch * d.sn[b]);
    d.tq[b] += -ax * fy + ay * fx;
    [fx, fy]
}

// Kept out of `evaluate`: inlined there (with the never-pushing clamp of the
// bushing force) the whole step ran ~17 % slower on tw550.
#[inline(never)]
fn bushings(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let hp = m.half_pitch;
    let first = if m.closed { 0 } else { 1 };
    for b in first..n {
        let a = if b == 0 { n - 1 } else { b - 1 };
        let f = bushing_on_rear(m, d, d.front[a], d.front_v[a], b);
        d.fx[a] -= f[0];
        d.fy[a] -= f[1];
        let (ax, ay) = (hp * d.cs[a], hp * d.sn[a]);
        d.tq[a] -= ax * f[1] - ay * f[0];
    }
    if !m.closed {
        match m.anchor {
            Some(p) => {
                bushing_on_rear(m, d, p, [0.0, 0.0], 0);
            }
            None => d.tension[0] = 0.0,
        }
        let last = n - 1;
        let f = m.end_force;
        d.fx[last] += f[0];
        d.fy[last] += f[1];
        let (ax, ay) = (hp * d.cs[last], hp * d.sn[last]);
        d.tq[last] += ax * f[1] - ay * f[0];
    }
    let (kr, cr) = (m.bushing.rot_stiffness, m.bushing.rot_damping);
    if kr > 0.0 || cr > 0.0 {
        for b in first..n {
            let a = if b == 0 { n - 1 } else { b - 1 };
            // sin of the relative angle: a potential k (1 - cos), no wrap-around.
            let s = d.cs[a] * d.sn[b] - d.sn[a] * d.cs[b];
            let t = -kr * s - cr * (d.w[b] - d.w[a]);
            d.tq[b] += t;
            d.tq[a] -= t;
        }
    }
}

/// Link edge in world coordinates from its link-frame description.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn link_edge(
    origin: [f64; 2],
    ex: [f64; 2],
    en: [f64; 2],
    dir: [f64; 2],
    normal: [f64; 2],
    t0: f64,
    t1: f64,
) -> Edge {
    Edge {
        origin,
        dir: add(scale(ex, dir[0]), scale(en, dir[1])),
        normal: add(scale(ex, normal[0]), scale(en, normal[1])),
        t0,
        t1,
    }
}

fn tooth_contacts(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let sense = m.sense;
    for (k, sp) in m.sprockets.iter().enumerate() {
        let centre = match &sp.slider {
            Some(sl) => add(sp.centre, scale(sl.axis, d.sp_slide[k])),
            None => sp.centre,
        };
        let centre_v = match &sp.slider {
            Some(sl) => scale(sl.axis, d.sp_slide_v[k]),
            None => [0.0, 0.0],
        };
        let body = Body {
            centre,
            velocity: centre_v,
            omega: d.sp_omega[k],
        };
        let (sphi, cphi) = d.sp_angle[k].sin_cos();
        let z = sp.teeth;
        let per_tooth = z as f64 / TAU;
        let mut torque = 0.0;
        let mut force = [0.0, 0.0];
        let mut contacts = [Contact::default(); 4];
        let law = &m.tooth_contact;
        // Pins: the rear pin of every link, plus the front pin of the last
        // link of an open strand.
        let n_pins = if m.closed { n } else { n + 1 };
        for j in 0..n_pins {
            let pin = if j < n { d.rear[j] } else { d.front[n - 1] };
            let rel = sub(pin, centre);
            let r2 = dot(rel, rel);
            if r2 < sp.detect_r2_min || r2 > sp.detect_r2_max {
                continue;
            }
            // Nearest tooth from the pin's angle in the sprocket frame.
            let bu = rel[0] * cphi + rel[1] * sphi;
            let bw = -rel[0] * sphi + rel[1] * cphi;
            let mut kk = (fast_atan2(bw, bu) * per_tooth + 0.5 + z as f64) as usize;
            while kk >= z {
                kk -= z;
            }
            let (ck, sk) = (sp.tooth_cos[kk], sp.tooth_sin[kk]);
            let eu = [cphi * ck - sphi * sk, sphi * ck + cphi * sk];
            let ew = [-sense * eu[1], sense * eu[0]];
            match (&sp.tooth, &m.shape) {
                (
                    ToothShape::Silent { behind, ahead },
                    LinkShape::Silent {
                        flank_t_min,
                        flank_t_max,
                        flank_dir,
                        flank_normal,
                        ..
                    },
                ) => {
                    let has_behind = m.closed || j > 0;
                    let has_ahead = j < n;
                    let links = [(j + n - 1) % n, j];
                    for (side, &i) in links.iter().enumerate() {
                        if (side == 0 && !has_behind) || (side == 1 && !has_ahead) {
                            continue;
                        }
                        let ex = [d.cs[i], d.sn[i]];
                        let en = [-sense * d.sn[i], sense * d.cs[i]];
                        let (link, tooth) = if side == 0 {
                            (
                                link_edge(
                                    d.front[i],
                                    ex,
                                    en,
                                    *flank_dir,
                                    *flank_normal,
                                    *flank_t_min,
                                    *flank_t_max,
                                ),
                                edge_to_world(behind, centre, eu, ew),
                            )
                        } else {
                            (
                                link_edge(
                                    d.rear[i],
                                    ex,
                                    en,
                                    [-flank_dir[0], flank_dir[1]],
                                    [-flank_normal[0], flank_normal[1]],
                                    *flank_t_min,
                                    *flank_t_max,
                                ),
                                edge_to_world(ahead, centre, eu, ew),
                            )
                        };
                        let nc = edge_edge(&link, &tooth, law.max_depth, &mut contacts);
                        for c in &contacts[..nc] {
                            note_depth(d, c.depth, law.max_depth, WHERE_TOOTH, k, i);
                            let f = apply_contact(d, i, c, &body, law, true);
                            force = sub(force, f);
                            torque -= cross(sub(c.point, centre), f);
                        }
                    }
                }
                (
                    ToothShape::Roller {
                        seat_centre,
                        seat_radius,
                        cos_half_seat,
                        behind,
                        ahead,
                    },
                    LinkShape::Roller { roller_radius },
                ) => {
                    let map = |v: [f64; 2]| add(centre, add(scale(eu, v[0]), scale(ew, v[1])));
                    let seat = map(*seat_centre);
                    let inward = scale(eu, -1.0);
                    let found = [
                        circle_in_arc(
                            pin,
                            *roller_radius,
                            seat,
                            *seat_radius,
                            inward,
                            *cos_half_seat,
                            law.max_depth,
                        ),
                        circle_edge(
                            pin,
                            *roller_radius,
                            &edge_to_world(behind, centre, eu, ew),
                            law.max_depth,
                        ),
                        circle_edge(
                            pin,
                            *roller_radius,
                            &edge_to_world(ahead, centre, eu, ew),
                            law.max_depth,
                        ),
                    ];
                    // The roller belongs to the link ahead (the last link for the end pin).
                    let i = j.min(n - 1);
                    for c in found.iter().flatten() {
                        note_depth(d, c.depth, law.max_depth, WHERE_TOOTH, k, i);
                        // A free roller: no friction torque reaches the link.
                        let f = apply_contact(d, i, c, &body, law, false);
                        force = sub(force, f);
                        torque -= cross(sub(c.point, centre), f);
                    }
                }
                _ => unreachable!("tooth shape is compiled from the link shape"),
            }
        }
        d.sp_chain_torque[k] = torque;
        d.sp_force[k] = force;
    }
}

fn guide_contacts(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let sense = m.sense;
    let law = &m.guide_contact;
    let (b, lb) = (m.back_offset, m.back_half_length);
    for (g, guide) in m.guides.iter().enumerate() {
        let (sa, ca) = d.g_angle[g].sin_cos();
        let pivot = guide.pivot.unwrap_or([0.0, 0.0]);
        let body = Body {
            centre: pivot,
            velocity: [0.0, 0.0],
            omega: d.g_omega[g],
        };
        let mut torque = 0.0;
        let mut normal_sum = 0.0;
        for shoe in &guide.shoes {
            let s = place(guide, shoe, ca, sa);
            // Links whose centre is further than two pitches beyond the
            // shoe ends from its middle cannot touch it.
            let mid = add(s.centre, scale(s.mid_dir, s.radius));
            let reach = shoe.mid_to_end + 2.0 * m.pitch;
            let reach2 = reach * reach;
            // A shoe end can only meet the back of a link whose centre is this close.
            let near2 = (lb + b + law.max_depth).powi(2);
            for i in 0..n {
                if (d.x[i] - mid[0]).powi(2) + (d.y[i] - mid[1]).powi(2) > reach2 {
                    continue;
                }
                let ex = [d.cs[i], d.sn[i]];
                // Back of the plate: outward of the pitch line.
                let back = [d.x[i] + sense * b * d.sn[i], d.y[i] - sense * b * d.cs[i]];
                for sign in [-1.0, 1.0] {
                    let p = add(back, scale(ex, sign * lb));
                    if let Some(c) = point_convex_arc(
                        p,
                        s.centre,
                        s.radius,
                        s.mid_dir,
                        s.cos_half,
                        law.max_depth,
                    ) {
                        note_depth(d, c.depth, law.max_depth, WHERE_GUIDE, g, i);
                        let f = apply_contact(d, i, &c, &body, law, true);
                        normal_sum += dot(f, c.normal);
                        torque -= cross(sub(c.point, pivot), f);
                    }
                }
                // A shoe end under the middle of a plate back, which the
                // corner test above cannot see.
                let en = [-sense * d.sn[i], sense * d.cs[i]];
                let back_edge = Edge {
                    origin: back,
                    dir: ex,
                    normal: scale(en, -1.0),
                    t0: -lb,
                    t1: lb,
                };
                for end in s.ends {
                    if (d.x[i] - end[0]).powi(2) + (d.y[i] - end[1]).powi(2) > near2 {
                        continue;
                    }
                    if let Some(depth) = back_edge.depth_of(end, law.max_depth) {
                        let c = Contact {
                            point: end,
                            normal: en,
                            depth,
                        };
                        note_depth(d, depth, law.max_depth, WHERE_GUIDE, g, i);
                        let f = apply_contact(d, i, &c, &body, law, true);
                        normal_sum += dot(f, c.normal);
                        torque -= cross(sub(c.point, pivot), f);
                    }
                }
            }
        }
        d.g_torque[g] = torque;
        d.g_normal_force[g] = normal_sum;
    }
}

fn tensioners(m: &Model, d: &mut Data) {
    let law = &m.plunger_contact;
    for (t, ten) in m.tensioners.iter().enumerate() {
        let g = ten.guide;
        let guide = &m.guides[g];
        let pivot = guide.pivot.expect("tensioner guide pivots");
        let (sa, ca) = d.g_angle[g].sin_cos();
        let arm = rotate(ten.pad, ca, sa);
        let pad = add(pivot, arm);
        let pad_v = spin(d.g_omega[g], arm);
        let (x, v) = (d.pl_x[t], d.pl_v[t]);
        let tip = add(ten.tip_origin, scale(ten.axis, x));
        let depth = dot(sub(tip, pad), ten.axis);
        let mut f_pad = 0.0;
        if depth > 0.0 {
            note_depth(d, depth, law.max_depth, WHERE_PLUNGER, t, 0);
            let rate = v - dot(pad_v, ten.axis);
            f_pad = law.normal_force(depth, rate);
            d.g_torque[g] += cross(arm, scale(ten.axis, f_pad));
        }
        let mut f = plunger_force(&ten.law, x, v) - f_pad + ten.mass * dot(m.gravity, ten.axis);
        // Stroke ends as stiff stops.
        if x < 0.0 {
            f += law.normal_force(-x, -v);
        } else if x > ten.stroke {
            f -= law.normal_force(x - ten.stroke, v);
        }
        d.pl_force[t] = f_pad;
        d.pl_a[t] = f / ten.mass;
    }
}

fn guide_and_sprocket_motion(m: &Model, d: &mut Data) {
    for (g, guide) in m.guides.iter().enumerate() {
        if guide.pivot.is_none() {
            d.g_alpha[g] = 0.0;
            continue;
        }
        let (sa, ca) = d.g_angle[g].sin_cos();
        let arm = rotate(guide.mass_centre, ca, sa);
        let tq = d.g_torque[g] + cross(arm, scale(m.gravity, guide.mass))
            - guide.rot_damping * d.g_omega[g];
        d.g_alpha[g] = tq / guide.inertia;
    }
    for (k, sp) in m.sprockets.iter().enumerate() {
        if let SprocketMotion::Free {
            inertia,
            load,
            friction_torque: tf,
            viscous_torque: tv,
        } = &sp.motion
        {
            let omega = d.sp_omega[k];
            let (j_extra, t_load) = load_torque(load, m.sense, d.sp_angle[k], omega);
            d.sp_load_torque[k] = t_load;
            let tq = d.sp_chain_torque[k] + t_load + friction_torque(*tf, *tv, omega);
            d.sp_alpha[k] = tq / (inertia + j_extra);
        } else {
            d.sp_alpha[k] = 0.0;
        }
        if let Some(sl) = &sp.slider {
            let f = dot(d.sp_force[k], sl.axis) + sl.preload
                - sl.stiffness * d.sp_slide[k]
                - sl.damping * d.sp_slide_v[k]
                + sl.mass * dot(m.gravity, sl.axis);
            d.sp_slide_a[k] = f / sl.mass;
        }
    }
}

/// Evaluate all forces at the current state.
pub fn evaluate(m: &Model, d: &mut Data) {
    d.max_stretch = 0.0;
    d.max_depth_share = 0.0;
    d.max_depth = 0.0;
    kinematics(m, d);
    bushings(m, d);
    tooth_contacts(m, d);
    guide_contacts(m, d);
    tensioners(m, d);
    guide_and_sprocket_motion(m, d);
}
