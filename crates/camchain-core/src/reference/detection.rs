//! Tooth and guide detection as it was before each of issue 10's changes
//! to it (`super::VARIANTS`).

use std::f64::consts::TAU;

use crate::contact_memory::{guide_feature, tooth_feature};
use crate::contacts::{self, link_edge, sprocket_centre};
use crate::data::{Against, Data, LinkContact, WHERE_GUIDE, WHERE_TOOTH};
use crate::geometry::link::LinkShape;
use crate::geometry::pair::{
    circle_edge, circle_in_arc, link_ends_in_convex, point_convex_arc, Convex, Edge,
};
use crate::geometry::shoe::place;
use crate::geometry::tooth::{edge_to_world, ToothShape};
use crate::geometry::vec2::{add, dot, fast_atan2, scale, sub};
use crate::geometry::Contact;
use crate::model::Model;

/// Record a contact found by detection.
#[inline(always)]
fn found(d: &mut Data, law_depth: f64, kind: u8, body: usize, c: LinkContact) {
    d.extremes
        .note_depth(c.contact.depth, law_depth, kind, body, c.link);
    d.contacts.push(c);
}

/// `pair::edge_on_convex` before the tooth's corners were tested against the
/// link plate (review4 G1): the facing edge's ends against the link edge
/// alone, within its range and `max_depth`; the far tip corner never (the link
/// ends as today).
#[inline]
pub(super) fn edge_on_convex_without_corners(
    link: &Edge,
    _other: &Edge,
    body: &Convex,
    max_depth: f64,
    skip_clear: bool,
    out: &mut [Contact; 5],
) -> usize {
    let (mut n, clear) = link_ends_in_convex(link, body, max_depth, out);
    let facing = body.facing;
    if skip_clear && clear && dot(link.normal, facing.normal) <= 0.0 {
        return n;
    }
    for (vertex, t) in [(2, facing.t0), (3, facing.t1)] {
        let p = facing.at(t);
        if let Some(depth) = link.depth_of(p, max_depth) {
            out[n] = Contact {
                point: p,
                normal: scale(link.normal, -1.0),
                depth,
                vertex,
            };
            n += 1;
        }
    }
    n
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
        let mut pair = [Contact::default(); 5];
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
                        let tooth = Convex {
                            facing: &flanks[facing],
                            lines: [&land, &flanks[1 - facing]],
                            far_corner: None,
                        };
                        let nc = edge_on_convex_without_corners(
                            &link, &link, &tooth, max_depth, false, &mut pair,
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

/// Tooth detection with every end of a flank pair tested: the kernel before
/// the flank pairs skipped the ends of a clear pair.
pub fn detect_tooth_contacts_every_end(m: &Model, d: &mut Data) {
    contacts::detect_tooth_contacts_testing::<false, _>(m, d, edge_on_convex_without_corners);
}

/// Tooth detection before the tooth's tip corners met the link plate.
pub fn detect_tooth_contacts_without_corners(m: &Model, d: &mut Data) {
    contacts::detect_tooth_contacts_testing::<true, _>(m, d, edge_on_convex_without_corners);
}
