//! The obstacle outlines a run draws every frame, computed once: a polygon or wall of
//! thousands of vertices takes milliseconds to trim ([`Shape::outline`]), and every frame
//! of a run asks for the same two (the boundary and the clearance outline at d_o) at the
//! same scale. Held by the frame painter beside the trails, so the simulation's shapes
//! stay plain data.

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec2;

use crate::obstacle::Shape;

/// An outline: polylines (see `Shape::outline`), shared with the cache.
pub type Outline = Arc<Vec<Vec<DVec2>>>;

/// One kept outline: the shape it was computed for (compared on every use, so a frame
/// with other obstacles at the same index never gets a stale outline) and the outline.
type Kept = (Shape, Outline);

/// The outlines computed so far, by (obstacle index, offset bits, step bits).
#[derive(Debug, Default)]
pub struct Outlines(RefCell<HashMap<(usize, u64, u64), Kept>>);

/// Most outlines kept per obstacle (a run draws two; a few scales at most).
const PER_OBSTACLE: usize = 4;

impl Outlines {
    /// The outline of obstacle `index`, `shape`, at `offset`, points `step` apart:
    /// computed the first time, then shared. Discs are cheap and never kept.
    pub fn get(&self, index: usize, shape: &Shape, offset: f64, step: f64) -> Outline {
        if matches!(shape, Shape::Disc(_)) {
            return Arc::new(shape.outline(offset, step));
        }
        let key = (index, offset.to_bits(), step.to_bits());
        let mut held = self.0.borrow_mut();
        if let Some((kept, outline)) = held.get(&key) {
            if kept == shape {
                return outline.clone();
            }
        }
        let made: Outline = Arc::new(shape.outline(offset, step));
        if held.keys().filter(|k| k.0 == index).count() >= PER_OBSTACLE {
            held.retain(|k, _| k.0 != index);
        }
        held.insert(key, (shape.clone(), made.clone()));
        made
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::Polygon;

    fn square(side: f64) -> Shape {
        Shape::Polygon(Polygon::new(vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(side, 0.0),
            DVec2::new(side, side),
            DVec2::new(0.0, side),
        ]))
    }

    #[test]
    fn a_kept_outline_is_shared_and_equals_a_fresh_one() {
        let cache = Outlines::default();
        let s = square(1.0);
        let a = cache.get(0, &s, 0.5, 0.01);
        let b = cache.get(0, &s, 0.5, 0.01);
        assert!(
            Arc::ptr_eq(&a, &b),
            "the second call reuses the first outline"
        );
        assert_eq!(*a, s.outline(0.5, 0.01));
    }

    #[test]
    fn another_shape_at_the_same_index_is_computed_afresh() {
        let cache = Outlines::default();
        let small = cache.get(0, &square(1.0), 0.0, 0.01);
        let big = cache.get(0, &square(2.0), 0.0, 0.01);
        assert_eq!(*big, square(2.0).outline(0.0, 0.01));
        assert_ne!(*small, *big);
    }
}
