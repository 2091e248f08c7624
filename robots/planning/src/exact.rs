//! The exact check: the description's own collision geometry (its meshes and primitives) and
//! the scene's, tested with parry, not the spheres. Slower; what a plan is verified with.

use std::sync::Arc;

use nalgebra::Isometry3;
use parry3d_f64::{math::Pose, shape::SharedShape};

use crate::{
    contact::{halving_order, segments, Contact},
    geometry::{near, pose, scene_shape, LinkGeometry},
    model::CollisionModel,
    scene::Scene,
};

/// The exact checker of an arm in a scene: the same pairs as the spheres' [`crate::Checker`]
/// (links against obstacles, and the link pairs the model checks), on the real geometry.
#[derive(Debug, Clone)]
pub struct ExactChecker {
    model: Arc<CollisionModel>,
    links: Vec<LinkGeometry>,
    obstacles: Vec<(String, Isometry3<f64>, SharedShape, bool)>,
}

impl ExactChecker {
    /// The checker of `model`'s real geometry in `scene`.
    pub fn new(model: Arc<CollisionModel>, scene: &Scene) -> ExactChecker {
        let links = model.bodies().iter().map(|b| LinkGeometry::new(&b.shapes)).collect();
        let obstacles = scene
            .objects
            .iter()
            .map(|o| {
                let (local, shape) = scene_shape(&o.shape);
                (o.name.clone(), o.pose * local, shape, o.name == crate::scene::GROUND)
            })
            .collect();
        ExactChecker { model, links, obstacles }
    }

    /// The first contact at `q` on the real geometry; none when free.
    pub fn contact(&self, q: &[f64]) -> Option<Contact> {
        let poses = self.model.link_poses(q);
        let bodies = self.model.bodies();
        let placed = |b: usize| -> Vec<(Pose, &SharedShape)> { self.links[b].placed(&poses[bodies[b].link_id]) };
        let touch = |a: &[(Pose, &SharedShape)], b: &[(Pose, &SharedShape)]| near(a, b, 0.0);
        let all: Vec<Vec<(Pose, &SharedShape)>> = (0..bodies.len()).map(placed).collect();
        for (b, body) in bodies.iter().enumerate() {
            for (name, at, shape, is_ground) in &self.obstacles {
                if *is_ground && self.model.on_floor(b) {
                    continue;
                }
                if touch(&all[b], &[(pose(at), shape)]) {
                    return Some(Contact { link: body.link.clone(), other: name.clone(), other_is_link: false });
                }
            }
        }
        for &[a, b] in &self.model.self_pairs {
            if touch(&all[a], &all[b]) {
                return Some(Contact { link: bodies[a].link.clone(), other: bodies[b].link.clone(), other_is_link: true });
            }
        }
        None
    }

    /// The first contact along a path (straight in joint space between its waypoints), checked
    /// at configurations at most `resolution` apart; with the configuration where it is.
    pub fn path_contact(&self, path: &[Vec<f64>], resolution: f64) -> Option<(Vec<f64>, Contact)> {
        for w in path.windows(2) {
            let n = segments(&w[0], &w[1], resolution);
            for i in halving_order(n) {
                let t = i as f64 / n as f64;
                let q: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| a + (b - a) * t).collect();
                if let Some(c) = self.contact(&q) {
                    return Some((q, c));
                }
            }
        }
        None
    }
}
