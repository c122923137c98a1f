//! The kernel stages as they were before the speed work of issue 10, kept to
//! check that each restructure leaves every bit of the results as it was, and
//! to time old against new in one run (`examples/kernels.rs`). Not used by a
//! run: built for tests and with the `reference` feature.

use std::f64::consts::TAU;

use crate::contact_memory::{guide_feature, tooth_feature};
use crate::contacts::{self, apply_contacts, link_edge, nearest_tooth, sprocket_centre, Sink};
use crate::data::{Against, Data, LinkContact, WHERE_GUIDE, WHERE_TOOTH};
use crate::data::{Extremes, Pins};
use crate::evaluate::{guide_and_sprocket_motion, tensioners};
use crate::forces::bushing;
use crate::geometry::link::LinkShape;
use crate::geometry::pair::{circle_edge, circle_in_arc, edge_on_convex, point_convex_arc, Edge};
use crate::geometry::shoe::place;
use crate::geometry::tooth::{edge_to_world, ToothShape};
use crate::geometry::vec2::{add, dot, fast_atan2, scale, sub};
use crate::geometry::Contact;
use crate::integrate::{self, step_with};
use crate::joints;
use crate::model::Model;
use crate::state::{links, links_mut};

/// A kernel variant: one whole step (as `integrate::step`).
pub type Step = fn(&Model, &mut Data, f64) -> bool;

/// The kernel from the reference to today's, one change at a time, each
/// variant with the stages of the one before and one change more: what
/// `examples/kernels.rs` times against each other.
pub const VARIANTS: &[(&str, Step)] = &[
    ("reference", |m, d, dt| step_with(m, d, dt, evaluate)),
    (
        "detection on slices, last tooth kept (main at 05:27)",
        |m, d, dt| step_with(m, d, dt, with_new_detection),
    ),
    ("two-pass bushings", |m, d, dt| {
        step_with(m, d, dt, with_two_pass_bushings)
    }),
    (
        "kinematics without bounds checks (main at 08:01)",
        |m, d, dt| step_with(m, d, dt, with_bounds_free_kinematics),
    ),
    (
        "flank pairs skip the tooth ends when clear (today)",
        integrate::step,
    ),
];

/// The evaluation with stages `kinematics`, `bushings`, tooth and guide
/// detection given.
#[inline(always)]
fn evaluate_stages(
    m: &Model,
    d: &mut Data,
    kinematics: fn(&Model, &mut Data),
    bushings: fn(&Model, &mut Data),
    tooth: fn(&Model, &mut Data),
    guide: fn(&Model, &mut Data),
) {
    d.extremes.max_stretch = 0.0;
    d.extremes.max_depth_share = 0.0;
    d.extremes.max_depth = 0.0;
    kinematics(m, d);
    bushings(m, d);
    d.contacts.clear();
    tooth(m, d);
    guide(m, d);
    apply_contacts(m, d);
    tensioners(m, d);
    guide_and_sprocket_motion(m, d);
}

fn with_new_detection(m: &Model, d: &mut Data) {
    evaluate_stages(
        m,
        d,
        kinematics,
        bushings,
        detect_tooth_contacts_every_end,
        contacts::detect_guide_contacts,
    );
}

fn with_two_pass_bushings(m: &Model, d: &mut Data) {
    evaluate_stages(
        m,
        d,
        kinematics,
        joints::bushings,
        detect_tooth_contacts_every_end,
        contacts::detect_guide_contacts,
    );
}

fn with_bounds_free_kinematics(m: &Model, d: &mut Data) {
    evaluate_stages(
        m,
        d,
        crate::evaluate::kinematics,
        joints::bushings,
        detect_tooth_contacts_every_end,
        contacts::detect_guide_contacts,
    );
}

/// The evaluation before issue 10: every stage as it was.
pub fn evaluate(m: &Model, d: &mut Data) {
    d.extremes.max_stretch = 0.0;
    d.extremes.max_depth_share = 0.0;
    d.extremes.max_depth = 0.0;
    kinematics(m, d);
    bushings(m, d);
    d.contacts.clear();
    detect_tooth_contacts(m, d);
    detect_guide_contacts(m, d);
    apply_contacts(m, d);
    tensioners(m, d);
    guide_and_sprocket_motion(m, d);
}

/// Pin positions and velocities from the link states; force sums reset to gravity.
/// Inlined: as an outlined call (it has two callers) the tw550 step ran 17 %
/// slower (56 vs 48 ns per link-step).
#[inline(always)]
pub fn kinematics(m: &Model, d: &mut Data) {
    let hp = m.half_pitch;
    let (gx, gy) = (m.gravity[0] * m.link_mass, m.gravity[1] * m.link_mass);
    let l = &m.layout;
    let (xs, ys, _) = links(l, &d.q);
    let (vxs, vys, ws) = links(l, &d.v);
    let (fx, fy, tq, _) = links_mut(l, &mut d.f);
    let p = &mut d.pins;
    for i in 0..m.n_links {
        let (c, s) = (d.cs[i], d.sn[i]);
        let (ax, ay) = (hp * c, hp * s);
        let (x, y, w) = (xs[i], ys[i], ws[i]);
        p.front[i] = [x + ax, y + ay];
        p.rear[i] = [x - ax, y - ay];
        p.front_v[i] = [vxs[i] - w * ay, vys[i] + w * ax];
        p.rear_v[i] = [vxs[i] + w * ay, vys[i] - w * ax];
        fx[i] = gx;
        fy[i] = gy;
        tq[i] = 0.0;
    }
}

/// What the bushing stage reads and writes.
struct Joints<'a> {
    m: &'a Model,
    pins: &'a Pins,
    cs: &'a [f64],
    sn: &'a [f64],
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    tq: &'a mut [f64],
    tension: &'a mut [f64],
    extremes: &'a mut Extremes,
}

/// Bushing between a pin point `pa` (velocity `va`) of body a and the rear pin
/// of link b; returns the radial force and adds the force on b. The caller
/// applies the reaction to a.
#[inline(always)]
fn bushing_on_rear(j: &mut Joints, pa: [f64; 2], va: [f64; 2], b: usize) -> [f64; 2] {
    let m = j.m;
    let dx = pa[0] - j.pins.rear[b][0];
    let dy = pa[1] - j.pins.rear[b][1];
    let r = (dx * dx + dy * dy).sqrt();
    if r < 1e-15 {
        j.tension[b] = 0.0;
        return [0.0, 0.0];
    }
    let inv = 1.0 / r;
    let (ux, uy) = (dx * inv, dy * inv);
    let r_dot = (va[0] - j.pins.rear_v[b][0]) * ux + (va[1] - j.pins.rear_v[b][1]) * uy;
    let f = bushing::radial_force(&m.bushing, r, r_dot);
    let stretch = r - m.bushing.clearance;
    if stretch > j.extremes.max_stretch {
        j.extremes.max_stretch = stretch;
        j.extremes.max_stretch_joint = b;
    }
    // The pin of a pressed forward in the bush of b: a compressed joint,
    // reported as negative tension.
    j.tension[b] = if ux * j.cs[b] + uy * j.sn[b] > 0.0 {
        -f
    } else {
        f
    };
    let (fx, fy) = (f * ux, f * uy);
    j.fx[b] += fx;
    j.fy[b] += fy;
    // Rear pin sits at -half pitch along the link.
    let (ax, ay) = (m.half_pitch * j.cs[b], m.half_pitch * j.sn[b]);
    j.tq[b] += -ax * fy + ay * fx;
    [fx, fy]
}

// Kept out of `evaluate`: inlined there (with the never-pushing clamp of the
// bushing force) the whole step ran ~17 % slower on tw550.
#[inline(never)]
pub fn bushings(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let hp = m.half_pitch;
    let first = if m.closed { 0 } else { 1 };
    let (_, _, ws) = links(&m.layout, &d.v);
    let (fx, fy, tq, _) = links_mut(&m.layout, &mut d.f);
    let mut j = Joints {
        m,
        pins: &d.pins,
        cs: &d.cs,
        sn: &d.sn,
        fx,
        fy,
        tq,
        tension: &mut d.tension,
        extremes: &mut d.extremes,
    };
    for b in first..n {
        let a = if b == 0 { n - 1 } else { b - 1 };
        let (pa, va) = (j.pins.front[a], j.pins.front_v[a]);
        let f = bushing_on_rear(&mut j, pa, va, b);
        j.fx[a] -= f[0];
        j.fy[a] -= f[1];
        let (ax, ay) = (hp * j.cs[a], hp * j.sn[a]);
        j.tq[a] -= ax * f[1] - ay * f[0];
    }
    if !m.closed {
        match m.anchor {
            Some(p) => {
                bushing_on_rear(&mut j, p, [0.0, 0.0], 0);
            }
            None => j.tension[0] = 0.0,
        }
        let last = n - 1;
        let f = m.end_force;
        j.fx[last] += f[0];
        j.fy[last] += f[1];
        let (ax, ay) = (hp * j.cs[last], hp * j.sn[last]);
        j.tq[last] += ax * f[1] - ay * f[0];
    }
    let (kr, cr) = (m.bushing.rot_stiffness, m.bushing.rot_damping);
    let friction = m.bushing.pin_friction > 0.0 && m.bushing.pin_radius > 0.0 && !d.frictionless;
    if kr > 0.0 || cr > 0.0 || friction {
        let angle = &d.q[m.layout.link_angle.clone()];
        for b in first..n {
            let a = if b == 0 { n - 1 } else { b - 1 };
            // sin of the relative angle: a potential k (1 - cos), no wrap-around.
            let s = j.cs[a] * j.sn[b] - j.sn[a] * j.cs[b];
            let w_rel = ws[b] - ws[a];
            let mut t = -kr * s - cr * w_rel;
            if friction {
                let turn = angle[b] - angle[a];
                t += bushing::pin_friction(&m.bushing, j.tension[b], turn, &mut d.pin_anchor[b]);
            }
            j.tq[b] += t;
            j.tq[a] -= t;
        }
    }
}

/// Record a contact found by detection.
#[inline(always)]
fn found(d: &mut Data, law_depth: f64, kind: u8, body: usize, c: LinkContact) {
    d.extremes
        .note_depth(c.contact.depth, law_depth, kind, body, c.link);
    d.contacts.push(c);
}

pub fn detect_tooth_contacts(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let sense = m.sense;
    let max_depth = m.tooth_contact.max_depth;
    for (k, sp) in m.sprockets.iter().enumerate() {
        let (centre, _) = sprocket_centre(m, &d.q, &d.v, k);
        let (sphi, cphi) = d.q[m.layout.sprocket_angle.start + k].sin_cos();
        let z = sp.teeth;
        let per_tooth = z as f64 / TAU;
        let mut pair = [Contact::default(); 4];
        // Pins: the rear pin of every link, plus the front pin of the last
        // link of an open strand.
        let n_pins = if m.closed { n } else { n + 1 };
        for j in 0..n_pins {
            let pin = if j < n {
                d.pins.rear[j]
            } else {
                d.pins.front[n - 1]
            };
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
            let end_pin = usize::from(j >= n);
            let (ck, sk) = (sp.tooth_cos[kk], sp.tooth_sin[kk]);
            let eu = [cphi * ck - sphi * sk, sphi * ck + cphi * sk];
            let ew = [-sense * eu[1], sense * eu[0]];
            match (&sp.tooth, &m.shape) {
                (
                    ToothShape::Silent { behind, ahead, tip },
                    LinkShape::Silent {
                        flank_t_min,
                        flank_t_max,
                        flank_dir,
                        flank_normal,
                        ..
                    },
                ) => {
                    let land = edge_to_world(tip, centre, eu, ew);
                    let flanks = [
                        edge_to_world(behind, centre, eu, ew),
                        edge_to_world(ahead, centre, eu, ew),
                    ];
                    let has_behind = m.closed || j > 0;
                    let has_ahead = j < n;
                    let links = [(j + n - 1) % n, j];
                    for (side, &i) in links.iter().enumerate() {
                        if (side == 0 && !has_behind) || (side == 1 && !has_ahead) {
                            continue;
                        }
                        let ex = [d.cs[i], d.sn[i]];
                        let en = [-sense * d.sn[i], sense * d.cs[i]];
                        let (link, facing) = if side == 0 {
                            (
                                link_edge(
                                    d.pins.front[i],
                                    ex,
                                    en,
                                    *flank_dir,
                                    *flank_normal,
                                    *flank_t_min,
                                    *flank_t_max,
                                ),
                                0,
                            )
                        } else {
                            (
                                link_edge(
                                    d.pins.rear[i],
                                    ex,
                                    en,
                                    [-flank_dir[0], flank_dir[1]],
                                    [-flank_normal[0], flank_normal[1]],
                                    *flank_t_min,
                                    *flank_t_max,
                                ),
                                1,
                            )
                        };
                        let others = [&land, &flanks[1 - facing]];
                        let nc = edge_on_convex(
                            &link,
                            &flanks[facing],
                            others,
                            max_depth,
                            false,
                            &mut pair,
                        );
                        for c in &pair[..nc] {
                            let entry = LinkContact {
                                link: i,
                                against: Against::Tooth(k),
                                contact: *c,
                                feature: tooth_feature(kk, side, c.vertex as usize),
                                friction: true,
                                force: [0.0, 0.0],
                            };
                            found(d, max_depth, WHERE_TOOTH, k, entry);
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
                    let hits = [
                        circle_in_arc(
                            pin,
                            *roller_radius,
                            seat,
                            *seat_radius,
                            inward,
                            *cos_half_seat,
                            max_depth,
                        ),
                        circle_edge(
                            pin,
                            *roller_radius,
                            &edge_to_world(behind, centre, eu, ew),
                            max_depth,
                        ),
                        circle_edge(
                            pin,
                            *roller_radius,
                            &edge_to_world(ahead, centre, eu, ew),
                            max_depth,
                        ),
                    ];
                    // The roller belongs to the link ahead (the last link for the end pin).
                    let i = j.min(n - 1);
                    for (piece, c) in hits.iter().enumerate() {
                        let Some(c) = c else { continue };
                        // A free roller: no friction torque reaches the link.
                        let entry = LinkContact {
                            link: i,
                            against: Against::Tooth(k),
                            contact: *c,
                            feature: tooth_feature(kk, end_pin, piece),
                            friction: false,
                            force: [0.0, 0.0],
                        };
                        found(d, max_depth, WHERE_TOOTH, k, entry);
                    }
                }
                (ToothShape::Outline { edges }, LinkShape::Roller { roller_radius }) => {
                    let i = j.min(n - 1);
                    for (piece, e) in edges.iter().enumerate() {
                        let edge = edge_to_world(e, centre, eu, ew);
                        if let Some(c) = circle_edge(pin, *roller_radius, &edge, max_depth) {
                            let entry = LinkContact {
                                link: i,
                                against: Against::Tooth(k),
                                contact: c,
                                feature: tooth_feature(kk, end_pin, piece),
                                friction: false,
                                force: [0.0, 0.0],
                            };
                            found(d, max_depth, WHERE_TOOTH, k, entry);
                        }
                    }
                }
                _ => unreachable!("tooth shape is compiled from the link shape"),
            }
        }
    }
}

pub fn detect_guide_contacts(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let sense = m.sense;
    let max_depth = m.guide_contact.max_depth;
    let (b, lb) = (m.back_offset, m.back_half_length);
    for (g, guide) in m.guides.iter().enumerate() {
        let (sa, ca) = d.q[m.layout.guide_angle.start + g].sin_cos();
        let origin = guide.pivot.unwrap_or([0.0, 0.0]);
        for (shoe_i, shoe) in guide.shoes.iter().enumerate() {
            let s = place(origin, shoe, ca, sa);
            // Links whose centre is further than two pitches beyond the
            // shoe ends from its middle cannot touch it.
            let mid = add(s.centre, scale(s.mid_dir, s.radius));
            let reach = shoe.mid_to_end + 2.0 * m.pitch;
            let reach2 = reach * reach;
            // A shoe end can only meet the back of a link whose centre is this close.
            let near2 = (lb + b + max_depth).powi(2);
            for i in 0..n {
                let (x, y) = (d.q[i], d.q[n + i]);
                if (x - mid[0]).powi(2) + (y - mid[1]).powi(2) > reach2 {
                    continue;
                }
                let ex = [d.cs[i], d.sn[i]];
                // Back of the plate: outward of the pitch line.
                let back = [x + sense * b * d.sn[i], y - sense * b * d.cs[i]];
                let entry = |c: Contact, point: usize| LinkContact {
                    link: i,
                    against: Against::Guide(g),
                    contact: c,
                    feature: guide_feature(shoe_i, point),
                    friction: true,
                    force: [0.0, 0.0],
                };
                for (corner, sign) in [(0, -1.0), (1, 1.0)] {
                    let p = add(back, scale(ex, sign * lb));
                    if let Some(c) =
                        point_convex_arc(p, s.centre, s.radius, s.mid_dir, s.cos_half, max_depth)
                    {
                        found(d, max_depth, WHERE_GUIDE, g, entry(c, corner));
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
                for (e, end) in s.ends.into_iter().enumerate() {
                    if (x - end[0]).powi(2) + (y - end[1]).powi(2) > near2 {
                        continue;
                    }
                    if let Some(depth) = back_edge.depth_of(end, max_depth) {
                        let c = Contact {
                            point: end,
                            normal: en,
                            depth,
                            vertex: 0,
                        };
                        found(d, max_depth, WHERE_GUIDE, g, entry(c, 2 + e));
                    }
                }
            }
        }
    }
}

/// Tooth detection as in main at 08:01, every end of a flank pair tested.
pub fn detect_tooth_contacts_every_end(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let sense = m.sense;
    let max_depth = m.tooth_contact.max_depth;
    // Local views: nothing below reloads through `d` after a contact is pushed.
    let Data {
        ref q,
        ref v,
        ref cs,
        ref sn,
        ref pins,
        ref mut contacts,
        ref mut extremes,
        ref mut last_tooth,
        ..
    } = *d;
    let (cs, sn) = (&cs[..n], &sn[..n]);
    let (rear, front) = (&pins.rear[..n], &pins.front[..n]);
    let mut sink = Sink { contacts, extremes };
    let n_pins = if m.closed { n } else { n + 1 };
    for (k, sp) in m.sprockets.iter().enumerate() {
        let (centre, _) = sprocket_centre(m, q, v, k);
        let (sphi, cphi) = q[m.layout.sprocket_angle.start + k].sin_cos();
        let last = &mut last_tooth[k * (n + 1)..k * (n + 1) + n_pins];
        let mut pair = [Contact::default(); 4];
        // Pins: the rear pin of every link, plus the front pin of the last
        // link of an open strand.
        for (j, last) in last.iter_mut().enumerate() {
            let pin = if j < n { rear[j] } else { front[n - 1] };
            let rel = sub(pin, centre);
            let r2 = dot(rel, rel);
            if r2 < sp.detect_r2_min || r2 > sp.detect_r2_max {
                continue;
            }
            let (tooth_k, eu) = nearest_tooth(sp, rel, cphi, sphi, last);
            let end_pin = usize::from(j >= n);
            let ew = [-sense * eu[1], sense * eu[0]];
            match (&sp.tooth, &m.shape) {
                (
                    ToothShape::Silent { behind, ahead, tip },
                    LinkShape::Silent {
                        flank_t_min,
                        flank_t_max,
                        flank_dir,
                        flank_normal,
                        ..
                    },
                ) => {
                    let land = edge_to_world(tip, centre, eu, ew);
                    let flanks = [
                        edge_to_world(behind, centre, eu, ew),
                        edge_to_world(ahead, centre, eu, ew),
                    ];
                    let has_behind = m.closed || j > 0;
                    let has_ahead = j < n;
                    let links = [if j == 0 { n - 1 } else { j - 1 }, j];
                    for (side, &i) in links.iter().enumerate() {
                        if (side == 0 && !has_behind) || (side == 1 && !has_ahead) {
                            continue;
                        }
                        let ex = [cs[i], sn[i]];
                        let en = [-sense * sn[i], sense * cs[i]];
                        let (link, facing) = if side == 0 {
                            (
                                link_edge(
                                    front[i],
                                    ex,
                                    en,
                                    *flank_dir,
                                    *flank_normal,
                                    *flank_t_min,
                                    *flank_t_max,
                                ),
                                0,
                            )
                        } else {
                            (
                                link_edge(
                                    rear[i],
                                    ex,
                                    en,
                                    [-flank_dir[0], flank_dir[1]],
                                    [-flank_normal[0], flank_normal[1]],
                                    *flank_t_min,
                                    *flank_t_max,
                                ),
                                1,
                            )
                        };
                        let others = [&land, &flanks[1 - facing]];
                        let nc = edge_on_convex(
                            &link,
                            &flanks[facing],
                            others,
                            max_depth,
                            false,
                            &mut pair,
                        );
                        for c in &pair[..nc] {
                            let entry = LinkContact {
                                link: i,
                                against: Against::Tooth(k),
                                contact: *c,
                                feature: tooth_feature(tooth_k, side, c.vertex as usize),
                                friction: true,
                                force: [0.0, 0.0],
                            };
                            sink.found(max_depth, WHERE_TOOTH, k, entry);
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
                    let hits = [
                        circle_in_arc(
                            pin,
                            *roller_radius,
                            seat,
                            *seat_radius,
                            inward,
                            *cos_half_seat,
                            max_depth,
                        ),
                        circle_edge(
                            pin,
                            *roller_radius,
                            &edge_to_world(behind, centre, eu, ew),
                            max_depth,
                        ),
                        circle_edge(
                            pin,
                            *roller_radius,
                            &edge_to_world(ahead, centre, eu, ew),
                            max_depth,
                        ),
                    ];
                    // The roller belongs to the link ahead (the last link for the end pin).
                    let i = j.min(n - 1);
                    for (piece, c) in hits.iter().enumerate() {
                        let Some(c) = c else { continue };
                        // A free roller: no friction torque reaches the link.
                        let entry = LinkContact {
                            link: i,
                            against: Against::Tooth(k),
                            contact: *c,
                            feature: tooth_feature(tooth_k, end_pin, piece),
                            friction: false,
                            force: [0.0, 0.0],
                        };
                        sink.found(max_depth, WHERE_TOOTH, k, entry);
                    }
                }
                (ToothShape::Outline { edges }, LinkShape::Roller { roller_radius }) => {
                    let i = j.min(n - 1);
                    for (piece, e) in edges.iter().enumerate() {
                        let edge = edge_to_world(e, centre, eu, ew);
                        if let Some(c) = circle_edge(pin, *roller_radius, &edge, max_depth) {
                            let entry = LinkContact {
                                link: i,
                                against: Against::Tooth(k),
                                contact: c,
                                feature: tooth_feature(tooth_k, end_pin, piece),
                                friction: false,
                                force: [0.0, 0.0],
                            };
                            sink.found(max_depth, WHERE_TOOTH, k, entry);
                        }
                    }
                }
                _ => unreachable!("tooth shape is compiled from the link shape"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::integrate::{prepare_with, step_with};
    use crate::{Model, Simulation};

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Old and new kernels from one relaxed start at belt speed, every state,
    /// rate and tension bit compared after every step.
    fn side_by_side(spec: &str, steps: usize) {
        let model = Model::from_json(spec).unwrap();
        let mut sim = Simulation::new(model, None, None);
        sim.relax(500.0, 300, 1e-3);
        sim.set_belt_velocity();
        let new = run_both(&sim, steps);
        assert!(!new.contacts.is_empty());
    }

    /// Both kernels from the state of `sim`, compared after every step; the
    /// new kernel's last state.
    fn run_both(sim: &Simulation, steps: usize) -> crate::Data {
        let (m, dt) = (&sim.model, sim.dt);
        let (mut new, mut old) = (sim.data.clone(), sim.data.clone());
        prepare_with(m, &mut new, crate::evaluate::evaluate);
        prepare_with(m, &mut old, super::evaluate);
        for k in 0..steps {
            assert!(step_with(m, &mut new, dt, crate::evaluate::evaluate));
            assert!(step_with(m, &mut old, dt, super::evaluate));
            assert!(
                same(&new.q, &old.q)
                    && same(&new.v, &old.v)
                    && same(&new.f, &old.f)
                    && same(&new.tension, &old.tension),
                "kernels differ at step {k}"
            );
        }
        new
    }

    /// An open strand of n links along x under gravity, its rear end on an
    /// anchor (or free), pulled at the front end, with rotational stiffness,
    /// damping and pin friction, plucked sideways.
    fn strand(n: usize, anchor: bool) -> Simulation {
        let p = 6.35e-3;
        let law = serde_json::json!({"normal": {"kind": "hunt_crossley",
            "stiffness": 1e8, "exponent": 1.0, "restitution": 1.0}});
        let mut chain = serde_json::json!({
            "n_links": n, "pitch": p, "link_mass": 2.2e-3, "link_inertia": 1.54e-8,
            "closed": false, "end_force": [300.0, 20.0],
            "shape": {"kind": "silent", "flank_angle": 0.5, "back_offset": 2e-3,
                      "back_half_length": 3e-3, "flank_t_min": 0.3e-3, "flank_t_max": 4e-3},
            "bushing": {"stiffness": 5e7, "clearance": 2e-5, "damping": 50.0,
                        "smoothing": 1e-6, "rot_stiffness": 0.05, "rot_damping": 1e-5,
                        "pin_friction": 0.1, "pin_radius": 1.3e-3}});
        if anchor {
            chain["anchor"] = serde_json::json!([0.0, 0.0]);
        }
        let spec = serde_json::json!({
            "chain": chain, "travel_sense": 1.0, "gravity": [1.5, -9.81],
            "tooth_contact": law, "guide_contact": law, "plunger_contact": law,
            "initial": {
                "link_x": (0..n).map(|i| (i as f64 + 0.5) * (p + 2e-5)).collect::<Vec<_>>(),
                "link_y": vec![0.0; n], "link_angle": vec![0.0; n], "sprocket_angle": []},
        });
        let mut sim = Simulation::new(Model::from_json(&spec.to_string()).unwrap(), None, None);
        for i in 0..n {
            sim.data.vy_mut()[i] = 0.5 * (i as f64 * 0.7).sin();
            sim.data.w_mut()[i] = 20.0 * (i as f64 * 1.3).cos();
        }
        sim
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_open_strands() {
        for n in [1, 2, 3, 24] {
            for anchor in [true, false] {
                run_both(&strand(n, anchor), 2000);
            }
        }
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_tw550() {
        side_by_side(include_str!("../tests/specs/tw550.json"), 1500);
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_tw550_hydraulic_with_pin_friction() {
        side_by_side(include_str!("../tests/specs/tw550_hydraulic.json"), 1500);
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_a_roller_chain() {
        side_by_side(include_str!("../tests/specs/roller.json"), 1500);
    }

    #[test]
    fn new_kernel_equals_the_reference_step_for_step_on_two_sprocket_drives() {
        side_by_side(include_str!("../tests/specs/two_sprocket_40.json"), 1500);
        side_by_side(include_str!("../tests/specs/two_sprocket_132.json"), 1000);
        side_by_side(include_str!("../tests/specs/two_sprocket_528.json"), 400);
    }
}
