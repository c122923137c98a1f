//! What a link contact remembers while it stays closed: the normal approach
//! speed it closed with (Hunt-Crossley damping is referenced to it) and its
//! friction anchor. Detection finds contacts afresh every evaluation; a
//! contact is the same one as at the previous evaluation when it has the same
//! link, other body and feature (`LinkContact::feature`). A contact not found
//! at an evaluation is open: its memory is dropped (its slot reused).

/// One contact's memory.
#[derive(Clone, Copy, Debug, Default)]
pub struct Slot {
    key: u64,
    /// Evaluation that last found the contact.
    seen: u64,
    /// Normal approach speed when the contact closed [m/s].
    pub impact_speed: f64,
    /// The material points held together by friction: in the link frame and
    /// in the other body's frame [m].
    pub on_link: [f64; 2],
    pub on_body: [f64; 2],
}

/// Memory of every link's contacts: a few slots per link.
#[derive(Clone, Debug)]
pub struct ContactMemory {
    links: Vec<Vec<Slot>>,
    evaluation: u64,
}

/// A contact's identity on its link: the kind of the other body (0 a
/// sprocket's teeth, 1 a guide), which one, and the feature.
#[inline(always)]
pub fn key(kind: u64, body: usize, feature: u32) -> u64 {
    (kind << 62) | ((body as u64) << 32) | feature as u64
}

/// Feature of a link's contact with a tooth: the tooth, the side (flank
/// behind or ahead, or for a roller whether it is the strand's end pin) and
/// the piece of the pair (corner, seat or outline edge, < 1024).
#[inline(always)]
pub fn tooth_feature(tooth: usize, side: usize, piece: usize) -> u32 {
    ((tooth * 2 + side) * 1024 + piece) as u32
}

/// Feature of a link's contact with a guide: the shoe and the point (0, 1 the
/// back's corners, 2, 3 the shoe's ends).
#[inline(always)]
pub fn guide_feature(shoe: usize, point: usize) -> u32 {
    (shoe * 4 + point) as u32
}

impl ContactMemory {
    pub fn new(n_links: usize) -> ContactMemory {
        ContactMemory {
            links: vec![Vec::new(); n_links],
            // Slots start unseen at 0: open at evaluation 2 and later.
            evaluation: 1,
        }
    }

    /// Start an evaluation: contacts it does not find are open after it.
    #[inline(always)]
    pub fn next_evaluation(&mut self) {
        self.evaluation += 1;
    }

    /// Forget every contact (the state was set from outside).
    pub fn clear(&mut self) {
        self.links.iter_mut().for_each(Vec::clear);
    }

    /// The memory of contact `key` of `link` found at this evaluation, and
    /// whether it was closed already (found at the previous evaluation, or
    /// before at this one); a new contact gets a fresh slot to fill.
    #[inline(always)]
    pub fn slot(&mut self, link: usize, key: u64) -> (&mut Slot, bool) {
        let now = self.evaluation;
        let slots = &mut self.links[link];
        let open = |s: &Slot| s.seen + 1 < now;
        let (i, closed) = match slots.iter().position(|s| s.key == key && !open(s)) {
            Some(i) => (i, true),
            None => match slots.iter().position(open) {
                Some(i) => (i, false),
                None => {
                    slots.push(Slot::default());
                    (slots.len() - 1, false)
                }
            },
        };
        let s = &mut slots[i];
        s.key = key;
        s.seen = now;
        (s, closed)
    }

    /// Contacts closed at the last evaluation (diagnostics and tests).
    pub fn closed(&self) -> usize {
        let now = self.evaluation;
        self.links
            .iter()
            .flatten()
            .filter(|s| s.seen == now)
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_is_remembered_while_found_and_forgotten_once_missed() {
        let mut m = ContactMemory::new(2);
        let a = key(0, 0, 3);
        let b = key(1, 0, 3);
        assert_ne!(a, b);
        m.next_evaluation();
        let (s, closed) = m.slot(1, a);
        assert!(!closed);
        s.impact_speed = 0.5;
        m.slot(1, b).0.impact_speed = 2.0;
        m.next_evaluation();
        let (s, closed) = m.slot(1, a);
        assert!(closed && s.impact_speed == 0.5);
        // b was not found at this evaluation: open, its slot reused.
        m.next_evaluation();
        assert!(m.slot(1, a).1);
        let (s, closed) = m.slot(1, b);
        assert!(!closed);
        s.impact_speed = 3.0;
        assert_eq!(m.closed(), 2);
        assert_eq!(m.links[1].len(), 2);
    }
}
