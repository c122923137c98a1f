//! Sprocket tooth shapes in the tooth frame: u radially out through the tooth
//! (or tooth space) centre at the pin seat, w along the chain travel.
//!
//! Silent chain: one tooth per pitch, seated in the V formed by the front
//! flank of one link and the rear flank of the next. With link flanks through
//! the pins at `alpha` from the link normal, a seated link on a z-tooth
//! sprocket leans by pi/z, so the tooth is a wedge with half-angle
//! `beta = alpha - pi/z` whose (virtual) apex is the seated pin.
//!
//! Roller chain (ISO 606, simplified): a concave seating arc of radius
//! `r_i = 0.505 d1 + 0.069 d1^(1/3)` (mm) about the seated pin over the seating
//! angle `140 deg - 90 deg / z`, continued by straight flanks tangent to it;
//! or a tooth-space outline of one's own, a polyline the roller meets segment
//! by segment (what other chain codes take).

use std::f64::consts::PI;

use super::link::LinkShape;
use super::pair::Edge;
use super::vec2::{add, scale};

#[derive(Clone, Debug)]
pub enum ToothShape {
    Silent {
        /// Flank facing the link behind the pin (w < 0 side).
        behind: Edge,
        /// Flank facing the link ahead of the pin (w > 0 side).
        ahead: Edge,
        /// Top land between the flanks' tip corners (normal +u): a link
        /// corner riding over the tooth tip meets it, rather than sinking
        /// unseen past the tip corner until a flank finds it deep.
        tip: Edge,
    },
    Roller {
        seat_centre: [f64; 2],
        seat_radius: f64,
        cos_half_seat: f64,
        behind: Edge,
        ahead: Edge,
    },
    /// A roller's tooth space as a polyline, its segments in order of w.
    Outline { edges: Vec<Edge> },
}

/// The segments of a tooth-space outline given as points (radial offset from
/// the seated pin, w along the travel) in strictly increasing w; each
/// segment's normal points out of the tooth, into the space.
pub fn outline_edges(pitch_radius: f64, points: &[[f64; 2]]) -> Result<Vec<Edge>, String> {
    if points.len() < 2 {
        return Err(format!(
            "tooth_outline has {} points: need at least 2",
            points.len()
        ));
    }
    if let Some(p) = points
        .iter()
        .find(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(format!("tooth_outline point {p:?}: must be finite"));
    }
    let mut edges = Vec::new();
    for (k, pair) in points.windows(2).enumerate() {
        let (a, b) = (pair[0], pair[1]);
        if b[1] <= a[1] {
            return Err(format!(
                "tooth_outline points {k} and {}: w must increase along the outline \
                 (from behind the space to ahead of it), got {} then {} m",
                k + 1,
                a[1],
                b[1]
            ));
        }
        let (du, dw) = (b[0] - a[0], b[1] - a[1]);
        let length = (du * du + dw * dw).sqrt();
        let dir = [du / length, dw / length];
        edges.push(Edge {
            origin: [pitch_radius + a[0], a[1]],
            dir,
            normal: [dir[1], -dir[0]],
            t0: 0.0,
            t1: length,
        });
    }
    Ok(edges)
}

fn mirror(e: &Edge) -> Edge {
    Edge {
        origin: [e.origin[0], -e.origin[1]],
        dir: [e.dir[0], -e.dir[1]],
        normal: [e.normal[0], -e.normal[1]],
        t0: e.t0,
        t1: e.t1,
    }
}

/// Map a tooth-frame edge to world coordinates.
#[inline(always)]
pub fn edge_to_world(e: &Edge, centre: [f64; 2], e_u: [f64; 2], e_w: [f64; 2]) -> Edge {
    let map = |v: [f64; 2]| add(scale(e_u, v[0]), scale(e_w, v[1]));
    Edge {
        origin: add(centre, map(e.origin)),
        dir: map(e.dir),
        normal: map(e.normal),
        t0: e.t0,
        t1: e.t1,
    }
}

impl ToothShape {
    pub fn new(
        link: &LinkShape,
        pitch_radius: f64,
        teeth: usize,
        tip_depth: f64,
        root_depth: f64,
        backlash: f64,
    ) -> Result<ToothShape, String> {
        let z = teeth as f64;
        match link {
            LinkShape::Silent { flank_angle, .. } => {
                let beta = flank_angle - PI / z;
                if beta <= 0.05 {
                    return Err(format!(
                        "flank angle {:.1} deg too small for {teeth} teeth (tooth half-angle \
                         alpha - 180/z = {:.1} deg)",
                        flank_angle.to_degrees(),
                        beta.to_degrees()
                    ));
                }
                if root_depth <= tip_depth {
                    return Err(format!(
                        "root_depth = {root_depth} m must exceed tip_depth = {tip_depth} m"
                    ));
                }
                let (sb, cb) = beta.sin_cos();
                let normal = [sb, -cb];
                // The flank ends at the land, or where it meets the other
                // flank (w = 0) if the backlash makes them cross first: a
                // pointed tooth, its tip corners its point.
                let (t0, t1) = ((tip_depth / cb).max(backlash * cb / sb), root_depth / cb);
                if t0 >= t1 {
                    return Err(format!(
                        "backlash = {backlash} m: the flanks of a {teeth}-tooth sprocket \
                         (tooth half-angle {:.1} deg) meet below its root_depth = {root_depth} m",
                        beta.to_degrees()
                    ));
                }
                let behind = Edge {
                    origin: [pitch_radius - backlash * normal[0], -backlash * normal[1]],
                    dir: [-cb, -sb],
                    normal,
                    t0,
                    t1,
                };
                let corner = behind.at(behind.t0);
                let tip = Edge {
                    origin: corner,
                    dir: [0.0, 1.0],
                    normal: [1.0, 0.0],
                    t0: 0.0,
                    t1: -2.0 * corner[1],
                };
                Ok(ToothShape::Silent {
                    ahead: mirror(&behind),
                    behind,
                    tip,
                })
            }
            LinkShape::Roller { roller_radius } => {
                let d1_mm = 2.0 * roller_radius * 1e3;
                let seat_radius = (0.505 * d1_mm + 0.069 * d1_mm.cbrt()) * 1e-3 + backlash;
                let half_seat = (140.0 - 90.0 / z).to_radians() / 2.0;
                let (s, c) = half_seat.sin_cos();
                let seat_centre = [pitch_radius, 0.0];
                let start = [pitch_radius - seat_radius * c, -seat_radius * s];
                let flank_len = (pitch_radius + roller_radius - start[0]) / s;
                let behind = Edge {
                    origin: start,
                    dir: [s, -c],
                    normal: [c, s],
                    t0: 0.0,
                    t1: flank_len.max(0.0),
                };
                Ok(ToothShape::Roller {
                    seat_centre,
                    seat_radius,
                    cos_half_seat: c,
                    ahead: mirror(&behind),
                    behind,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::pair::{edge_on_convex, Convex};
    use crate::geometry::vec2::{dot, rotate, sub};
    use crate::geometry::Contact;

    fn silent_link() -> LinkShape {
        let a = 30f64.to_radians();
        LinkShape::Silent {
            flank_t_min: 0.3e-3,
            flank_t_max: 4.0e-3,
            flank_dir: [-a.sin(), a.cos()],
            flank_normal: [a.cos(), a.sin()],
            flank_angle: a,
        }
    }

    /// Front and rear flank of the link behind a seated pin at (R, 0), in the
    /// tooth frame.
    fn seated_plate(shape: &LinkShape, z: usize, p: f64) -> (Edge, Edge) {
        let LinkShape::Silent {
            flank_t_min,
            flank_t_max,
            flank_dir,
            flank_normal,
            ..
        } = shape
        else {
            unreachable!()
        };
        let r = p / (2.0 * (PI / z as f64).sin());
        let h = PI / z as f64;
        // Link axis e_x = (sin h, cos h), inward normal e_n = (-cos h, sin h).
        let ex = [h.sin(), h.cos()];
        let en = [-h.cos(), h.sin()];
        let map = |v: [f64; 2]| add(scale(ex, v[0]), scale(en, v[1]));
        let flank = |origin, dir: [f64; 2], normal: [f64; 2]| Edge {
            origin,
            dir: map(dir),
            normal: map(normal),
            t0: *flank_t_min,
            t1: *flank_t_max,
        };
        (
            flank([r, 0.0], *flank_dir, *flank_normal),
            flank(
                sub([r, 0.0], scale(ex, p)),
                [-flank_dir[0], flank_dir[1]],
                [-flank_normal[0], flank_normal[1]],
            ),
        )
    }

    /// A silent tooth as the link behind its pin meets it.
    fn behind_facing<'a>(behind: &'a Edge, ahead: &'a Edge, tip: &'a Edge) -> Convex<'a> {
        Convex {
            facing: behind,
            lines: [tip, ahead],
            far_corner: Some(ahead.at(ahead.t0)),
        }
    }

    /// Walk `path` (400 samples a leg) with the depth `depth_at` each point
    /// gives: it must change by no more than the distance moved (continuous,
    /// from zero). Returns the deepest and the last depth.
    fn walk(path: &[[f64; 2]], mut depth_at: impl FnMut([f64; 2]) -> f64) -> (f64, f64) {
        let mut last: Option<([f64; 2], f64)> = None;
        let mut deepest: f64 = 0.0;
        for leg in path.windows(2) {
            for k in 0..=400 {
                let q = add(leg[0], scale(sub(leg[1], leg[0]), k as f64 / 400.0));
                let depth = depth_at(q);
                if let Some((q0, d0)) = last {
                    let moved = dot(sub(q, q0), sub(q, q0)).sqrt();
                    assert!((depth - d0).abs() <= moved * (1.0 + 1e-9) + 1e-15, "{q:?}");
                }
                last = Some((q, depth));
                deepest = deepest.max(depth);
            }
        }
        (deepest, last.expect("a path").1)
    }

    #[test]
    fn seated_silent_link_flank_lies_on_the_tooth_flank() {
        let shape = silent_link();
        for z in [18, 24, 48] {
            let p = 6.35e-3;
            let r = p / (2.0 * (PI / z as f64).sin());
            let tooth = ToothShape::new(&shape, r, z, 0.5e-3, 3.0e-3, 0.0).unwrap();
            let ToothShape::Silent { behind, ahead, tip } = tooth else {
                unreachable!()
            };
            let (link, rear) = seated_plate(&shape, z, p);
            let edge_edge = |link: &Edge, behind: &Edge, md: f64, out: &mut [Contact; 5]| {
                edge_on_convex(
                    link,
                    &rear,
                    &behind_facing(behind, &ahead, &tip),
                    md,
                    true,
                    out,
                )
            };
            // Same line, opposite normals: touching, no penetration.
            assert!((dot(link.dir, behind.dir) - 1.0).abs() < 1e-12, "z={z}");
            assert!((dot(link.normal, behind.normal) + 1.0).abs() < 1e-12);
            let mut out = [Contact::default(); 5];
            let mut apart = link;
            apart.origin = add(link.origin, scale(behind.normal, 1e-9));
            assert_eq!(edge_edge(&apart, &behind, 1e-3, &mut out), 0);
            // Push the link 5 um into the tooth: two contacts, 5 um deep.
            let mut sunk = link;
            sunk.origin = add(link.origin, scale(behind.normal, -5e-6));
            let n = edge_edge(&sunk, &behind, 1e-3, &mut out);
            assert_eq!(n, 2, "z={z}");
            for c in &out[..n] {
                assert!((c.depth - 5e-6).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn regression_a_link_corner_over_the_tooth_tip_is_found_from_zero_depth() {
        // Bug: a link end was tested against the facing flank alone, within
        // its range. A corner riding over the tooth tip (a chain climbing the
        // teeth) sank past the tip corner unseen, under the top land, until
        // the flank found it 0.37 mm deep: 36 kN in one step, and a 1056-link
        // drive stopped as "passing through". Now its depth is that of the
        // nearest of the tooth's lines, continuous along any path.
        let shape = silent_link();
        let (z, p) = (18, 6.35e-3);
        let r = p / (2.0 * (PI / z as f64).sin());
        let tooth = ToothShape::new(&shape, r, z, 0.6e-3, 3.0e-3, 20e-6).unwrap();
        let ToothShape::Silent { behind, ahead, tip } = tooth else {
            unreachable!()
        };
        let (u, w) = (tip.origin[0], -tip.origin[1]);
        // Down onto the land's middle, then across it past both tip corners.
        let path = [
            [u + 50e-6, 0.0],
            [u - 60e-6, 0.0],
            [u - 60e-6, w + 0.1e-3],
            [u - 60e-6, -w - 0.1e-3],
        ];
        let mut out = [Contact::default(); 5];
        let (deepest, last) = walk(&path, |q| {
            // A link flank ending at q, its other end far outside the tooth.
            let link = Edge {
                origin: q,
                dir: [1.0, 0.0],
                normal: [0.0, 1.0],
                t0: 1e-3,
                t1: 0.0,
            };
            // Its other flank far behind.
            let other = Edge {
                origin: [q[0], q[1] - 1.0],
                normal: [0.0, -1.0],
                ..link
            };
            let tooth = behind_facing(&behind, &ahead, &tip);
            let n = edge_on_convex(&link, &other, &tooth, 1e-3, true, &mut out);
            out[..n]
                .iter()
                .filter(|c| c.vertex != 2 && c.vertex != 3)
                .map(|c| c.depth)
                .fold(0.0, f64::max)
        });
        // 60 um under the land's middle, 0 outside.
        assert!((deepest - 60e-6).abs() < 1e-9, "{deepest}");
        assert_eq!(last, 0.0);
    }

    #[test]
    fn regression_a_tooth_tip_corner_entering_a_link_flank_past_its_inner_end_is_found_from_zero_depth(
    ) {
        // Bug (review4 G1): a tooth's tip corner was tested only against the
        // link flank within its range and max_depth, and the far tip corner
        // never. On a 1056-link drive climbing the teeth a corner entered a
        // link plate through the flank's open inner end, 0.4-0.6 mm behind the
        // flank line, and sat there unseen (deeper than max_depth once in
        // range) or was found 0.48 mm deep and stopped the run. Now the
        // flank's inner end is closed by its end cap, and both tip corners
        // are tested against the plate: the depth is the distance to the
        // nearest of its lines, from zero, continuous along any path.
        let shape = silent_link();
        let (z, p) = (18, 6.35e-3);
        let r = p / (2.0 * (PI / z as f64).sin());
        let tooth = ToothShape::new(&shape, r, z, 0.6e-3, 3.0e-3, 20e-6).unwrap();
        let ToothShape::Silent { behind, ahead, tip } = tooth else {
            unreachable!()
        };
        let (front, rear) = seated_plate(&shape, z, p);
        let (t1, max_depth) = (front.t1, 0.5e-3);
        // Each tip corner in turn, at (t along the front flank, depth behind
        // its line): in past the inner end 0.45 mm deep, then out through
        // the flank.
        let path = [
            [t1 + 0.1e-3, 0.45e-3],
            [t1 - 0.3e-3, 0.45e-3],
            [t1 - 0.3e-3, -0.05e-3],
        ];
        for (corner, vertices) in [
            (behind.at(behind.t0), [2, 9, 11]),
            (ahead.at(ahead.t0), [8, 10, 12]),
        ] {
            let mut out = [Contact::default(); 5];
            let (deepest, last) = walk(&path, |[t, d]| {
                // The plate moved so that the corner lies at (t, d).
                let at = add(corner, sub(scale(front.normal, d), scale(front.dir, t)));
                let shift = sub(at, front.origin);
                let moved = |e: &Edge| Edge {
                    origin: add(e.origin, shift),
                    ..*e
                };
                let (link, other) = (moved(&front), moved(&rear));
                let tooth = behind_facing(&behind, &ahead, &tip);
                let n = edge_on_convex(&link, &other, &tooth, max_depth, true, &mut out);
                let mine = out[..n].iter().filter(|c| vertices.contains(&c.vertex));
                for c in mine.clone() {
                    assert_eq!(c.point, corner);
                    // Pushed back along the flank off the cap, else off the flank.
                    let off = if c.vertex == vertices[1] {
                        link.dir
                    } else {
                        link.normal
                    };
                    assert!(dot(c.normal, off) < -1.0 + 1e-12, "{t} {d}");
                }
                mine.map(|c| c.depth).fold(0.0, f64::max)
            });
            // 0.3 mm past the cap, 0 once out through the flank.
            assert!((deepest - 0.3e-3).abs() < 1e-9, "{deepest}");
            assert_eq!(last, 0.0);
        }
    }

    #[test]
    fn backlash_opens_a_gap() {
        let shape = silent_link();
        let p = 6.35e-3;
        let r = p / (2.0 * (PI / 24.0).sin());
        let tooth = ToothShape::new(&shape, r, 24, 0.5e-3, 3.0e-3, 20e-6).unwrap();
        let ToothShape::Silent { behind, ahead, tip } = tooth else {
            unreachable!()
        };
        let (link, rear) = seated_plate(&shape, 24, p);
        let edge_edge = |link: &Edge, behind: &Edge, md: f64, out: &mut [Contact; 5]| {
            edge_on_convex(
                link,
                &rear,
                &behind_facing(behind, &ahead, &tip),
                md,
                true,
                out,
            )
        };
        let mut sunk = link;
        sunk.origin = add(link.origin, scale(behind.normal, -15e-6));
        let mut out = [Contact::default(); 5];
        assert_eq!(edge_edge(&sunk, &behind, 1e-3, &mut out), 0);
        sunk.origin = add(link.origin, scale(behind.normal, -25e-6));
        let n = edge_edge(&sunk, &behind, 1e-3, &mut out);
        assert!(n > 0);
        assert!((out[0].depth - 5e-6).abs() < 1e-10);
    }

    #[test]
    fn regression_a_pointed_tooth_has_its_corners_where_its_flanks_meet() {
        // Bug: with a backlash above tip_depth tan(beta) / cos(beta) (7 teeth:
        // 45 um) the backlash-shifted flanks cross below the land, yet the tip
        // corners stayed where each flank meets the land, each beyond the
        // other flank: outside the tooth. The far tip corner, tested against
        // the seated link's plate since 0d13cff, lay 29 um inside it (60 um).
        // Now a pointed tooth's corners are its point; every corner lies in
        // (or on) every line of the tooth.
        let shape = silent_link();
        let p = 6.35e-3;
        for (z, backlash) in [(7, 60e-6), (7, 20e-6), (18, 0.3e-3), (18, 20e-6)] {
            let r = p / (2.0 * (PI / z as f64).sin());
            let tooth = ToothShape::new(&shape, r, z, 0.6e-3, 3.0e-3, backlash).unwrap();
            let ToothShape::Silent { behind, ahead, tip } = tooth else {
                unreachable!()
            };
            let corners = [behind.at(behind.t0), ahead.at(ahead.t0)];
            for c in corners {
                for e in [&behind, &ahead, &tip] {
                    let out = dot(sub(c, e.origin), e.normal);
                    assert!(out < 1e-15, "z={z} backlash={backlash}: {out}");
                }
            }
            assert!(tip.t1 >= 0.0 && behind.t0 < behind.t1, "z={z}");
            assert_eq!(tip.at(tip.t1), corners[1], "z={z}");
        }
    }

    #[test]
    fn a_backlash_that_leaves_no_flank_is_an_error() {
        // Flanks that meet below the root leave no tooth.
        let shape = silent_link();
        let r = 6.35e-3 / (2.0 * (PI / 7.0).sin());
        let err = ToothShape::new(&shape, r, 7, 0.6e-3, 3.0e-3, 0.3e-3).unwrap_err();
        assert!(err.contains("backlash"), "{err}");
    }

    #[test]
    fn flank_angle_too_small_for_the_tooth_count_is_an_error() {
        let a = 5f64.to_radians();
        let shape = LinkShape::Silent {
            flank_t_min: 0.0,
            flank_t_max: 1e-3,
            flank_dir: [-a.sin(), a.cos()],
            flank_normal: [a.cos(), a.sin()],
            flank_angle: a,
        };
        assert!(ToothShape::new(&shape, 0.02, 12, 0.5e-3, 3e-3, 0.0).is_err());
    }

    #[test]
    fn roller_seat_follows_iso606() {
        let shape = LinkShape::Roller {
            roller_radius: 3.9675e-3,
        };
        let tooth = ToothShape::new(&shape, 0.05, 20, 0.0, 3e-3, 0.0).unwrap();
        let ToothShape::Roller {
            seat_radius,
            behind,
            ahead,
            ..
        } = tooth
        else {
            unreachable!()
        };
        // 08B roller d1 = 7.935 mm: r_i = 0.505 d1 + 0.069 d1^(1/3) = 4.145 mm.
        assert!((seat_radius - 4.1448e-3).abs() < 1e-6);
        // Flanks start on the seat circle and are tangent to it.
        let rel = [behind.origin[0] - 0.05, behind.origin[1]];
        assert!((dot(rel, rel).sqrt() - seat_radius).abs() < 1e-12);
        assert!(dot(rel, behind.dir).abs() < 1e-12);
        let m = rotate(ahead.dir, 1.0, 0.0);
        assert!((m[1] + behind.dir[1]).abs() < 1e-15);
    }
}
