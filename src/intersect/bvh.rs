//! Axis-aligned boxes and the static bounding-volume hierarchy over the few triangles of
//! patches.

use glam::DVec3;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest coordinates.
    pub min: DVec3,
    /// Largest coordinates.
    pub max: DVec3,
}

impl Aabb {
    /// The empty box (contains nothing, the identity of [`Aabb::union`]).
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    /// The smallest box containing `points`.
    pub fn of_points(points: &[DVec3]) -> Aabb {
        points.iter().fold(Aabb::EMPTY, |b, &p| Aabb {
            min: b.min.min(p),
            max: b.max.max(p),
        })
    }
    /// The smallest box containing both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
    /// Whether the closed boxes share a point.
    pub fn overlaps(&self, other: &Aabb) -> bool {
        self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }
    /// The box grown by `margin` on every side.
    pub fn expanded(&self, margin: f64) -> Aabb {
        Aabb {
            min: self.min - DVec3::splat(margin),
            max: self.max + DVec3::splat(margin),
        }
    }
    pub(super) fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }
}

/// A static bounding-volume hierarchy over boxes (median split on the longest axis).
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<BvhNode>,
    /// Item ids in leaf order.
    items: Vec<u32>,
}

#[derive(Debug, Clone)]
struct BvhNode {
    bbox: Aabb,
    /// Leaves: first item and count; inner nodes: children `first` and `first + 1`, count 0.
    first: u32,
    count: u32,
}

const LEAF_SIZE: usize = 4;

impl Bvh {
    /// Builds the hierarchy over `boxes` (item `i` is `boxes[i]`) in O(n log n).
    pub fn build(boxes: &[Aabb]) -> Bvh {
        let mut items: Vec<u32> = (0..boxes.len() as u32).collect();
        let mut nodes = vec![BvhNode {
            bbox: Aabb::EMPTY,
            first: 0,
            count: 0,
        }];
        if boxes.is_empty() {
            return Bvh {
                nodes: Vec::new(),
                items,
            };
        }
        // (node, start, end) ranges still to split
        let mut stack = vec![(0usize, 0usize, boxes.len())];
        while let Some((node, start, end)) = stack.pop() {
            let slice = &mut items[start..end];
            let bbox = slice
                .iter()
                .fold(Aabb::EMPTY, |b, &i| b.union(&boxes[i as usize]));
            nodes[node].bbox = bbox;
            if slice.len() <= LEAF_SIZE {
                nodes[node].first = start as u32;
                nodes[node].count = slice.len() as u32;
                continue;
            }
            let centers = slice.iter().fold(Aabb::EMPTY, |b, &i| {
                let c = boxes[i as usize].center();
                Aabb {
                    min: b.min.min(c),
                    max: b.max.max(c),
                }
            });
            let ext = centers.max - centers.min;
            let axis = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |&i, &j| {
                let (ci, cj) = (
                    boxes[i as usize].center()[axis],
                    boxes[j as usize].center()[axis],
                );
                ci.total_cmp(&cj).then(i.cmp(&j))
            });
            let left = nodes.len();
            nodes.push(BvhNode {
                bbox: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            nodes.push(BvhNode {
                bbox: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            nodes[node].first = left as u32;
            stack.push((left, start, start + mid));
            stack.push((left + 1, start + mid, end));
        }
        Bvh { nodes, items }
    }

    /// Calls `visit` with every item whose box overlaps `query` (and possibly a few whose
    /// node boxes do but whose own box does not: callers test the item exactly).
    pub fn query(&self, query: &Aabb, boxes: &[Aabb], mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !node.bbox.overlaps(query) {
                continue;
            }
            if node.count > 0 {
                for &i in &self.items[node.first as usize..(node.first + node.count) as usize] {
                    if boxes[i as usize].overlaps(query) {
                        visit(i);
                    }
                }
            } else {
                stack.push(node.first);
                stack.push(node.first + 1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bvh_finds_all_overlaps() {
        let boxes: Vec<Aabb> = (0..100)
            .map(|i| {
                let c = DVec3::new((i % 10) as f64, (i / 10) as f64, 0.0);
                Aabb {
                    min: c,
                    max: c + DVec3::splat(0.5),
                }
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        let q = Aabb {
            min: DVec3::new(2.2, 2.2, -1.0),
            max: DVec3::new(4.1, 3.1, 1.0),
        };
        let mut found = Vec::new();
        bvh.query(&q, &boxes, |i| found.push(i));
        found.sort();
        let brute: Vec<u32> = (0..100)
            .filter(|&i| boxes[i as usize].overlaps(&q))
            .collect();
        assert_eq!(found, brute);
    }
}
