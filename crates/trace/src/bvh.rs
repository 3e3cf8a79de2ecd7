//! A bounding volume hierarchy over boxes, built with the binned surface area heuristic and
//! traversed front to back.
//!
//! The surface area heuristic (J. D. MacDonald and K. S. Booth, "Heuristics for ray tracing
//! using space subdivision", The Visual Computer 6, 1990) estimates the cost of splitting a
//! node into L and R as `C_trav + (A(L) N(L) + A(R) N(R)) / A(node) · C_isect`: a random ray
//! through the node enters a child with probability proportional to its surface area. The
//! candidate splits are the boundaries of 16 equal bins of the centroids along each axis
//! (I. Wald, "On fast construction of SAH-based bounding volume hierarchies", IEEE Symposium
//! on Interactive Ray Tracing, 2007), evaluated in one sweep per axis.
//!
//! The tree is flat: 32-byte nodes in one array, a node's two children next to each other,
//! a leaf naming a contiguous range of [`Bvh::order`]. Callers reorder their primitives by
//! `order` once, so a leaf's primitives are contiguous in memory too.

use glam::{Vec3, Vec3A};

use crate::intersect::ray_aabb;
use crate::ray::Ray;

/// Number of bins per axis.
const BINS: usize = 16;
/// A node with this many primitives or fewer may become a leaf when splitting does not pay.
const MAX_LEAF: usize = 8;
/// Cost of visiting a node relative to intersecting one primitive.
const TRAVERSAL_COST: f32 = 1.0;
/// How far (relative to the distance) beyond the nearest hit so far nodes are still visited
/// by [`Bvh::closest`].
pub const TIE: f32 = 1e-5;
/// The deepest the tree may grow: traversal keeps a fixed stack of this size.
const MAX_DEPTH: usize = 60;

/// A node: its box and either two children (`count == 0`: children at `first` and
/// `first + 1`) or a leaf's `count` primitives at `order[first..first + count]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
struct Node {
    min: Vec3,
    first: u32,
    max: Vec3,
    count: u32,
}

/// A bounding volume hierarchy over primitives given by their bounding boxes.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

/// An axis-aligned box being grown.
/// (16-byte SIMD vectors: the build's inner loops are min/max on these.)
#[derive(Clone, Copy, Debug)]
struct Bounds {
    min: Vec3A,
    max: Vec3A,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        min: Vec3A::INFINITY,
        max: Vec3A::NEG_INFINITY,
    };

    #[inline]
    fn grow(&mut self, min: Vec3A, max: Vec3A) {
        self.min = self.min.min(min);
        self.max = self.max.max(max);
    }

    #[inline]
    fn grow_point(&mut self, p: Vec3A) {
        self.grow(p, p);
    }

    /// Surface area (0 for an empty box).
    #[inline]
    fn area(&self) -> f32 {
        let d = self.max - self.min;
        if d.min_element() < 0.0 {
            0.0
        } else {
            2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
        }
    }
}

/// A primitive during the build: its box, centroid and index.
#[derive(Clone, Copy, Debug)]
struct Prim {
    min: Vec3A,
    max: Vec3A,
    centroid: Vec3A,
    index: u32,
}

/// What building a tree takes per primitive: its build record, about two nodes (a leaf holds
/// few primitives) and its entry in the order.
pub const BUILD_BYTES_PER_PRIMITIVE: usize =
    std::mem::size_of::<Prim>() + 2 * std::mem::size_of::<Node>() + 4;

/// Statistics of a built tree.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhStats {
    /// Nodes in the tree.
    pub nodes: usize,
    /// Of which leaves.
    pub leaves: usize,
    /// The deepest leaf (the root is depth 0).
    pub depth: usize,
    /// The largest leaf.
    pub max_leaf: usize,
}

impl Bvh {
    /// Builds the tree over primitives with the given bounding boxes `(min, max)`. Boxes with
    /// a non-finite corner (a NaN in a mesh) are left out of the tree: no ray ever hits them.
    pub fn build(boxes: &[(Vec3, Vec3)]) -> Bvh {
        // The primitives' boxes and centroids in one contiguous array that is partitioned in
        // place: each level of the build reads memory in order.
        let mut prims: Vec<Prim> = boxes
            .iter()
            .enumerate()
            .filter(|(_, (a, b))| a.is_finite() && b.is_finite())
            .map(|(i, &(min, max))| Prim {
                min: min.into(),
                max: max.into(),
                centroid: 0.5 * Vec3A::from(min + max),
                index: i as u32,
            })
            .collect();
        if prims.is_empty() {
            return Bvh::default();
        }
        let mut nodes = Vec::with_capacity(2 * prims.len().div_ceil(2));
        nodes.push(Node {
            min: Vec3::ZERO,
            first: 0,
            max: Vec3::ZERO,
            count: 0,
        });
        // Explicit work list (node, first, end, depth): no recursion, so no stack overflow
        // on millions of primitives.
        let mut work = vec![(0usize, 0usize, prims.len(), 0usize)];
        while let Some((node, start, end, depth)) = work.pop() {
            let slice = &mut prims[start..end];
            let mut bounds = Bounds::EMPTY;
            let mut cbounds = Bounds::EMPTY;
            for p in slice.iter() {
                bounds.grow(p.min, p.max);
                cbounds.grow_point(p.centroid);
            }
            nodes[node].min = bounds.min.into();
            nodes[node].max = bounds.max.into();
            let n = end - start;
            let split = if n <= 1 || depth >= MAX_DEPTH {
                None
            } else {
                best_split(slice, &bounds, &cbounds)
            };
            let mid = match split {
                Some((axis, bin, cost)) if cost < n as f32 || n > MAX_LEAF => {
                    let lo = cbounds.min[axis];
                    let nb = bin_count(n);
                    let scale = nb as f32 / (cbounds.max[axis] - lo);
                    start + partition(slice, |p| bin_of(p.centroid[axis], lo, scale, nb) <= bin)
                }
                // All centroids at one point but too many for a leaf: split the list in
                // half, which at least bounds the leaf size.
                None if n > MAX_LEAF && depth < MAX_DEPTH => start + n / 2,
                _ => start,
            };
            if mid == start || mid == end {
                nodes[node].first = start as u32;
                nodes[node].count = n as u32;
                continue;
            }
            let child = nodes.len();
            nodes[node].first = child as u32;
            nodes[node].count = 0;
            for _ in 0..2 {
                nodes.push(Node {
                    min: Vec3::ZERO,
                    first: 0,
                    max: Vec3::ZERO,
                    count: 0,
                });
            }
            work.push((child + 1, mid, end, depth + 1));
            work.push((child, start, mid, depth + 1));
        }
        let order = prims.iter().map(|p| p.index).collect();
        Bvh { nodes, order }
    }

    /// The primitives in tree order: leaf ranges index this list. Reorder per-primitive data
    /// by it so that [`Bvh::closest`] and [`Bvh::any`] hand out indices into the reordered
    /// data directly.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Whether the tree holds no primitive.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Statistics: node and leaf counts, depth, largest leaf.
    pub fn stats(&self) -> BvhStats {
        let mut s = BvhStats {
            nodes: self.nodes.len(),
            ..BvhStats::default()
        };
        if self.nodes.is_empty() {
            return s;
        }
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, d)) = stack.pop() {
            let n = self.nodes[i];
            s.depth = s.depth.max(d);
            if n.count > 0 {
                s.leaves += 1;
                s.max_leaf = s.max_leaf.max(n.count as usize);
            } else {
                stack.push((n.first as usize, d + 1));
                stack.push((n.first as usize + 1, d + 1));
            }
        }
        s
    }

    /// Front-to-back traversal for the nearest hit. `hit(k, t_max)` intersects the primitive
    /// at position `k` of [`Bvh::order`] and returns its distance when it is nearer than
    /// `t_max`; the search then narrows to it. Returns the nearest distance found. Nodes are
    /// still visited when they start within [`TIE`] (relative) beyond `t_max`, so `hit` may
    /// resolve near-ties between coincident surfaces by its own rule (and return a distance
    /// that slightly exceeds `t_max`).
    #[inline]
    pub fn closest(
        &self,
        ray: &Ray,
        mut hit: impl FnMut(usize, f32) -> Option<f32>,
    ) -> Option<f32> {
        let mut t_max = ray.t_max;
        let mut found = None;
        self.walk(ray, |k, _| {
            // `hit` only answers hits nearer than `t_max`.
            if let Some(t) = hit(k, t_max) {
                t_max = t;
                found = Some(t);
            }
            (false, t_max)
        });
        found
    }

    /// Traversal for any hit (shadow rays): `hit(k)` says whether primitive `k` blocks the
    /// ray; the walk stops at the first that does.
    #[inline]
    pub fn any(&self, ray: &Ray, mut hit: impl FnMut(usize) -> bool) -> bool {
        let mut blocked = false;
        self.walk(ray, |k, t_max| {
            blocked = hit(k);
            (blocked, t_max)
        });
        blocked
    }

    /// The walk shared by both searches: `visit(k, t_max)` returns (stop, new t_max).
    #[inline(always)]
    fn walk(&self, ray: &Ray, mut visit: impl FnMut(usize, f32) -> (bool, f32)) {
        if self.nodes.is_empty() {
            return;
        }
        let inv = ray.dir.recip();
        let (o, t_min) = (ray.origin, ray.t_min);
        let mut t_max = ray.t_max;
        // The range boxes are tested against: the nearest hit plus the tie margin.
        let mut t_cull = t_max;
        let root = &self.nodes[0];
        if ray_aabb(o, inv, root.min, root.max, t_min, t_max).is_none() {
            return;
        }
        let mut stack = [0u32; MAX_DEPTH + 4];
        let mut top = 0usize;
        let mut current = 0usize;
        loop {
            let node = &self.nodes[current];
            if node.count > 0 {
                let first = node.first as usize;
                for k in first..first + node.count as usize {
                    let (stop, t) = visit(k, t_max);
                    if stop {
                        return;
                    }
                    if t != t_max {
                        t_max = t;
                        t_cull = t + TIE * (1.0 + t);
                    }
                }
            } else {
                let (a, b) = (node.first as usize, node.first as usize + 1);
                let (na, nb) = (&self.nodes[a], &self.nodes[b]);
                let ha = ray_aabb(o, inv, na.min, na.max, t_min, t_cull);
                let hb = ray_aabb(o, inv, nb.min, nb.max, t_min, t_cull);
                match (ha, hb) {
                    (Some((ta, _)), Some((tb, _))) => {
                        let (near, far) = if ta <= tb { (a, b) } else { (b, a) };
                        stack[top] = far as u32;
                        top += 1;
                        current = near;
                        continue;
                    }
                    (Some(_), None) => {
                        current = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        current = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next node that the ray still reaches before its nearest hit so far.
            loop {
                if top == 0 {
                    return;
                }
                top -= 1;
                let n = &self.nodes[stack[top] as usize];
                if ray_aabb(o, inv, n.min, n.max, t_min, t_cull).is_some() {
                    current = stack[top] as usize;
                    break;
                }
            }
        }
    }
}

#[inline]
fn bin_of(c: f32, lo: f32, scale: f32, bins: usize) -> usize {
    (((c - lo) * scale) as usize).min(bins - 1)
}

/// Bins for a node of `n` primitives: `n`, at least 2 and at most [`BINS`].
#[inline]
fn bin_count(n: usize) -> usize {
    n.clamp(2, BINS)
}

/// The cheapest binned split `(axis, last bin on the left, SAH cost in units of one
/// primitive intersection)`, or `None` when the centroids do not spread along any axis.
fn best_split(prims: &[Prim], bounds: &Bounds, cbounds: &Bounds) -> Option<(usize, usize, f32)> {
    let parent_area = bounds.area();
    let mut best: Option<(usize, usize, f32)> = None;
    for axis in 0..3 {
        let lo = cbounds.min[axis];
        let extent = cbounds.max[axis] - lo;
        if extent.is_nan() || extent <= 0.0 {
            continue;
        }
        // Small nodes get as many bins as primitives: the same candidate splits, far
        // less sweeping (most nodes of a tree are small).
        let nb = bin_count(prims.len());
        let scale = nb as f32 / extent;
        let mut bins = [(Bounds::EMPTY, 0usize); BINS];
        for p in prims {
            let b = &mut bins[bin_of(p.centroid[axis], lo, scale, nb)];
            b.0.grow(p.min, p.max);
            b.1 += 1;
        }
        // Sweep from the right: area and count of bins i+1.. for each split after bin i.
        let mut right = [(0.0f32, 0usize); BINS];
        let mut acc = Bounds::EMPTY;
        let mut count = 0;
        for i in (1..nb).rev() {
            acc.grow(bins[i].0.min, bins[i].0.max);
            count += bins[i].1;
            right[i - 1] = (acc.area(), count);
        }
        let mut acc = Bounds::EMPTY;
        let mut count = 0;
        for i in 0..nb - 1 {
            acc.grow(bins[i].0.min, bins[i].0.max);
            count += bins[i].1;
            let (ra, rn) = right[i];
            if count == 0 || rn == 0 {
                continue;
            }
            let cost = if parent_area > 0.0 {
                TRAVERSAL_COST + (acc.area() * count as f32 + ra * rn as f32) / parent_area
            } else {
                TRAVERSAL_COST + prims.len() as f32 / 2.0
            };
            if best.is_none_or(|b| cost < b.2) {
                best = Some((axis, i, cost));
            }
        }
    }
    best
}

/// Moves the elements satisfying `pred` to the front; returns how many there are.
fn partition(slice: &mut [Prim], pred: impl Fn(&Prim) -> bool) -> usize {
    let mut left = 0;
    for i in 0..slice.len() {
        if pred(&slice[i]) {
            slice.swap(left, i);
            left += 1;
        }
    }
    left
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_boxes(n: usize) -> Vec<(Vec3, Vec3)> {
        (0..n)
            .map(|i| {
                let c = Vec3::new((i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32) * 2.0;
                (c - 0.5, c + 0.5)
            })
            .collect()
    }

    #[test]
    fn every_primitive_is_in_exactly_one_leaf() {
        let boxes = unit_boxes(1000);
        let bvh = Bvh::build(&boxes);
        let mut seen = bvh.order().to_vec();
        seen.sort_unstable();
        assert_eq!(seen, (0..1000).collect::<Vec<u32>>());
        let s = bvh.stats();
        assert!(s.max_leaf <= MAX_LEAF, "{s:?}");
        assert!(s.depth < 30, "{s:?}");
    }

    #[test]
    fn closest_finds_the_same_box_as_brute_force() {
        let boxes = unit_boxes(1000);
        let bvh = Bvh::build(&boxes);
        let order = bvh.order().to_vec();
        for k in 0..200 {
            let o = Vec3::new(-3.0, 0.3 * k as f32 % 19.0, (k as f32 * 0.37) % 19.0);
            let d = Vec3::new(1.0, ((k * 7) % 11) as f32 * 0.05 - 0.25, 0.1);
            let ray = Ray::new(o, d);
            let inv = ray.dir.recip();
            let hit = |i: usize| ray_aabb(o, inv, boxes[i].0, boxes[i].1, 0.0, f32::INFINITY);
            let brute = (0..boxes.len())
                .filter_map(|i| hit(i).map(|(t, _)| t))
                .fold(None, |m: Option<f32>, t| Some(m.map_or(t, |m| m.min(t))));
            let found = bvh.closest(&ray, |k, t_max| {
                hit(order[k] as usize).and_then(|(t, _)| (t < t_max).then_some(t))
            });
            assert_eq!(found, brute, "ray {k}");
            assert_eq!(
                bvh.any(&ray, |k| hit(order[k] as usize).is_some()),
                brute.is_some()
            );
        }
    }

    #[test]
    fn degenerate_inputs_build() {
        assert!(Bvh::build(&[]).is_empty());
        // A thousand boxes at one place: no spread, split by count.
        let same = vec![(Vec3::ZERO, Vec3::ONE); 1000];
        let bvh = Bvh::build(&same);
        assert_eq!(bvh.order().len(), 1000);
        // NaN boxes are left out.
        let mut boxes = unit_boxes(10);
        boxes[3].0.x = f32::NAN;
        let bvh = Bvh::build(&boxes);
        assert_eq!(bvh.order().len(), 9);
        assert!(!bvh.order().contains(&3));
    }
}
