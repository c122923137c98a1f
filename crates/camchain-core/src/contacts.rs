//! Contacts of the links with sprocket teeth and guide shoes: detection fills
//! `Data::contacts` (pure geometry, local: a pin meets only the tooth nearest
//! it, a link only the shoes it lies over), then the contact law turns each
//! entry into forces on the link and its reaction on the sprocket or guide.

use std::f64::consts::TAU;

use crate::contact_memory::{guide_feature, key, tooth_feature};
use crate::data::{Against, Data, Extremes, LinkContact, WHERE_GUIDE, WHERE_TOOTH};
use crate::forces::contact::MIN_IMPACT_SPEED;
use crate::geometry::link::LinkShape;
use crate::geometry::pair::{
    circle_edge, circle_in_arc, edge_on_convex, point_convex_arc, Convex, Edge,
};
use crate::geometry::shoe::place;
use crate::geometry::tooth::{edge_to_world, ToothShape};
use crate::geometry::vec2::{add, cross, dot, fast_atan2, scale, spin, sub};
use crate::geometry::Contact;
use crate::model::{Model, Sprocket};
use crate::state::{links, links_mut};

/// Link edge in world coordinates from its link-frame description.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn link_edge(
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

/// Centre of sprocket k (moved along its slider) and the centre's velocity.
#[inline(always)]
pub(crate) fn sprocket_centre(m: &Model, q: &[f64], v: &[f64], k: usize) -> ([f64; 2], [f64; 2]) {
    let sp = &m.sprockets[k];
    let s = m.layout.sprocket_slide.start + k;
    match &sp.slider {
        Some(sl) => (add(sp.centre, scale(sl.axis, q[s])), scale(sl.axis, v[s])),
        None => (sp.centre, [0.0, 0.0]),
    }
}

/// Where detection writes: the contact list and the divergence extremes.
struct Sink<'a> {
    pub(crate) contacts: &'a mut Vec<LinkContact>,
    pub(crate) extremes: &'a mut Extremes,
}

impl Sink<'_> {
    #[inline(always)]
    fn found(&mut self, law_depth: f64, kind: u8, body: usize, c: LinkContact) {
        self.extremes
            .note_depth(c.contact.depth, law_depth, kind, body, c.link);
        self.contacts.push(c);
    }
}

/// The tooth of sprocket `sp` nearest a pin at `rel` from its centre (sprocket
/// angle cos/sin `cphi`, `sphi`), and the tooth's radial unit vector. The tooth
/// of the last step is kept while the pin lies inside its sector by a margin
/// far above the error of `fast_atan2`, so the choice is the one `fast_atan2`
/// would make, without it.
#[inline(always)]
fn nearest_tooth(
    sp: &Sprocket,
    rel: [f64; 2],
    cphi: f64,
    sphi: f64,
    last: &mut u32,
) -> (usize, [f64; 2]) {
    let z = sp.teeth;
    let radial = |k: usize| {
        let (ck, sk) = (sp.tooth_cos[k], sp.tooth_sin[k]);
        [cphi * ck - sphi * sk, sphi * ck + cphi * sk]
    };
    let previous = *last as usize;
    if previous < z {
        let eu = radial(previous);
        let u = dot(rel, eu);
        let w = rel[1] * eu[0] - rel[0] * eu[1];
        if w.abs() < u * sp.sector_tan {
            return (previous, eu);
        }
    }
    let bu = rel[0] * cphi + rel[1] * sphi;
    let bw = -rel[0] * sphi + rel[1] * cphi;
    let mut kk = (fast_atan2(bw, bu) * (z as f64 / TAU) + 0.5 + z as f64) as usize;
    while kk >= z {
        kk -= z;
    }
    *last = kk as u32;
    (kk, radial(kk))
}

pub fn detect_tooth_contacts(m: &Model, d: &mut Data) {
    detect_tooth_contacts_testing::<true, _>(m, d, edge_on_convex);
}

/// Tooth detection with `pair` as the test of a link flank against a silent
/// tooth, `SKIP_CLEAR_ENDS` its `skip_clear` (the reference kernels test every
/// end and the flank pairs as they were, `reference::detection`).
#[inline(always)]
pub(crate) fn detect_tooth_contacts_testing<const SKIP_CLEAR_ENDS: bool, P>(
    m: &Model,
    d: &mut Data,
    pair_test: P,
) where
    P: Fn(&Edge, &Edge, &Convex, f64, bool, &mut [Contact; 5]) -> usize,
{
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
        let mut pair = [Contact::default(); 5];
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
                        let front_flank = link_edge(
                            front[i],
                            ex,
                            en,
                            *flank_dir,
                            *flank_normal,
                            *flank_t_min,
                            *flank_t_max,
                        );
                        let rear_flank = link_edge(
                            rear[i],
                            ex,
                            en,
                            [-flank_dir[0], flank_dir[1]],
                            [-flank_normal[0], flank_normal[1]],
                            *flank_t_min,
                            *flank_t_max,
                        );
                        // Side 0: link i's front flank on the tooth's behind flank.
                        let (link, other, facing) = if side == 0 {
                            (&front_flank, &rear_flank, 0)
                        } else {
                            (&rear_flank, &front_flank, 1)
                        };
                        let far = &flanks[1 - facing];
                        let tooth = Convex {
                            facing: &flanks[facing],
                            lines: [&land, far],
                            far_corner: Some(far.at(far.t0)),
                        };
                        let nc =
                            pair_test(link, other, &tooth, max_depth, SKIP_CLEAR_ENDS, &mut pair);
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

pub fn detect_guide_contacts(m: &Model, d: &mut Data) {
    let n = m.n_links;
    let sense = m.sense;
    let max_depth = m.guide_contact.max_depth;
    let (b, lb) = (m.back_offset, m.back_half_length);
    let Data {
        ref q,
        ref cs,
        ref sn,
        ref mut contacts,
        ref mut extremes,
        ..
    } = *d;
    let (xs, ys, _) = links(&m.layout, q);
    let (cs, sn) = (&cs[..n], &sn[..n]);
    let mut sink = Sink { contacts, extremes };
    for (g, guide) in m.guides.iter().enumerate() {
        let (sa, ca) = q[m.layout.guide_angle.start + g].sin_cos();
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
                let (x, y) = (xs[i], ys[i]);
                if (x - mid[0]).powi(2) + (y - mid[1]).powi(2) > reach2 {
                    continue;
                }
                let ex = [cs[i], sn[i]];
                // Back of the plate: outward of the pitch line.
                let back = [x + sense * b * sn[i], y - sense * b * cs[i]];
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
                        sink.found(max_depth, WHERE_GUIDE, g, entry(c, corner));
                    }
                }
                // A shoe end under the middle of a plate back, which the
                // corner test above cannot see.
                let en = [-sense * sn[i], sense * cs[i]];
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
                        sink.found(max_depth, WHERE_GUIDE, g, entry(c, 2 + e));
                    }
                }
            }
        }
    }
}

/// The other body of a contact: its frame, velocity field, where its reaction goes.
struct Body {
    centre: [f64; 2],
    /// cos, sin of its angle.
    rot: [f64; 2],
    velocity: [f64; 2],
    omega: f64,
}

#[inline(always)]
fn body(m: &Model, q: &[f64], v: &[f64], against: Against) -> Body {
    let l = &m.layout;
    let (centre, velocity, a) = match against {
        Against::Tooth(k) => {
            let (centre, velocity) = sprocket_centre(m, q, v, k);
            (centre, velocity, l.sprocket_angle.start + k)
        }
        Against::Guide(g) => (
            m.guides[g].pivot.unwrap_or([0.0, 0.0]),
            [0.0, 0.0],
            l.guide_angle.start + g,
        ),
    };
    let (s, c) = q[a].sin_cos();
    Body {
        centre,
        rot: [c, s],
        velocity,
        omega: v[a],
    }
}

/// World point of `r` in the frame (origin, cos/sin `rot`).
#[inline(always)]
fn to_world(origin: [f64; 2], rot: [f64; 2], r: [f64; 2]) -> [f64; 2] {
    [
        origin[0] + rot[0] * r[0] - rot[1] * r[1],
        origin[1] + rot[1] * r[0] + rot[0] * r[1],
    ]
}

/// Frame coordinates of world point `p`.
#[inline(always)]
fn to_frame(origin: [f64; 2], rot: [f64; 2], p: [f64; 2]) -> [f64; 2] {
    let d = sub(p, origin);
    [
        rot[0] * d[0] + rot[1] * d[1],
        -rot[1] * d[0] + rot[0] * d[1],
    ]
}

/// Forces of every detected contact, in detection order: on the link, and
/// the reaction as force and torque on the sprocket (chain torque) or as
/// normal force and torque on the guide. Each contact's memory gives the
/// impact speed its damping is referenced to and its friction anchor.
pub fn apply_contacts(m: &Model, d: &mut Data) {
    let l = &m.layout;
    d.sp_chain_torque.iter_mut().for_each(|t| *t = 0.0);
    d.sp_force.iter_mut().for_each(|f| *f = [0.0, 0.0]);
    d.sp_tooth_force.iter_mut().for_each(|f| *f = 0.0);
    d.g_torque.iter_mut().for_each(|t| *t = 0.0);
    d.g_normal_force.iter_mut().for_each(|f| *f = 0.0);
    d.memory.next_evaluation();
    let (xs, ys, _) = links(l, &d.q);
    let (vxs, vys, ws) = links(l, &d.v);
    let (fx, fy, tq, _) = links_mut(l, &mut d.f);
    // Contacts come grouped by body: its frame is computed once per group.
    let mut last: Option<(Against, Body)> = None;
    for e in d.contacts.iter_mut() {
        if last.as_ref().is_none_or(|(a, _)| *a != e.against) {
            last = Some((e.against, body(m, &d.q, &d.v, e.against)));
        }
        let body = &last.as_ref().expect("set above").1;
        let law = match e.against {
            Against::Tooth(_) => &m.tooth_contact,
            Against::Guide(_) => &m.guide_contact,
        };
        let (i, c) = (e.link, &e.contact);
        let centre = [xs[i], ys[i]];
        let r_link = sub(c.point, centre);
        let v_link = add([vxs[i], vys[i]], spin(ws[i], r_link));
        let v_body = add(body.velocity, spin(body.omega, sub(c.point, body.centre)));
        let rel = sub(v_link, v_body);
        let nrm = c.normal;
        let rate = -dot(rel, nrm);
        let (kind, b) = match e.against {
            Against::Tooth(k) => (0, k),
            Against::Guide(g) => (1, g),
        };
        let (slot, closed) = d.memory.slot(i, key(kind, b, e.feature));
        let link_rot = [d.cs[i], d.sn[i]];
        if !closed {
            slot.impact_speed = rate.max(MIN_IMPACT_SPEED);
            slot.on_link = to_frame(centre, link_rot, c.point);
            slot.on_body = to_frame(body.centre, body.rot, c.point);
        }
        let fn_ = law.normal_force(c.depth, rate, slot.impact_speed);
        let mut f = scale(nrm, fn_);
        if e.friction && !d.frictionless {
            let t = [-nrm[1], nrm[0]];
            let held = sub(
                to_world(centre, link_rot, slot.on_link),
                to_world(body.centre, body.rot, slot.on_body),
            );
            let (ft, slipped) = law.friction_force(fn_, dot(held, t));
            if let Some(u) = slipped {
                slot.on_link = to_frame(centre, link_rot, c.point);
                slot.on_body = to_frame(body.centre, body.rot, sub(c.point, scale(t, u)));
            }
            f = add(f, scale(t, ft));
        }
        fx[i] += f[0];
        fy[i] += f[1];
        tq[i] += cross(r_link, f);
        e.force = f;
        match e.against {
            Against::Tooth(k) => {
                d.sp_force[k] = sub(d.sp_force[k], f);
                d.sp_chain_torque[k] -= cross(sub(c.point, body.centre), f);
                d.sp_tooth_force[k] += dot(f, nrm);
            }
            Against::Guide(g) => {
                d.g_normal_force[g] += dot(f, nrm);
                d.g_torque[g] -= cross(sub(c.point, body.centre), f);
            }
        }
    }
}
