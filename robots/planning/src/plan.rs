//! RRT-Connect in joint space, then shortcutting: a collision-free path of straight motions
//! from a start to a goal configuration.
//!
//! RRT-Connect (Kuffner and LaValle, "RRT-Connect: An efficient approach to single-query path
//! planning", ICRA 2000) grows a tree from each end, each step toward a random configuration
//! (at most `range` long) and then the other tree as far as it goes toward the new node; the
//! trees meet and the path is read off them. Shortcutting (as OMPL's `PathSimplifier` and
//! VAMP's `simplify`) then drops every waypoint the path can go straight past, and tries
//! straight cuts between random points of it.
//!
//! The search is repeatable: a seed fixes every random choice, and the budget is a number of
//! iterations. A wall-clock limit ([`PlanOptions::time_limit`]) only ends a request, and says
//! so ([`PlanError::TimeLimit`]); it never changes a path that is returned.

use std::time::{Duration, Instant};

use rand::{rngs::StdRng, Rng, SeedableRng};

use crate::{
    check::{Checker, Contact},
    lanes::{L, LANES},
    model::Scratch,
};

/// How a plan is searched for.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// m: how close to an obstacle a motion may pass unchecked. Every motion is checked
    /// everywhere along it on the spheres ([`Checker::motion_is_free`]), to this tolerance.
    pub tolerance: f64,
    /// rad: the longest step a tree grows at once.
    pub range: f64,
    /// The search's budget: samples drawn, each one step of one tree and a connection attempt
    /// of the other.
    pub max_iterations: usize,
    /// Random shortcuts tried after the path is found (20 by default: on the MotionBenchMaker
    /// Panda problems, 100 gave paths 2–6 % shorter and took 3–4× as long to shortcut, see
    /// docs/benchmarks.md).
    pub shortcut_iterations: usize,
    /// Fixes every random choice: the same seed, scene and request give the same path.
    pub seed: u64,
    /// Ends a request that takes longer (none: only the budget ends it).
    pub time_limit: Option<Duration>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions { tolerance: 1e-4, range: 1.0, max_iterations: 100_000, shortcut_iterations: 20, seed: 0, time_limit: None }
    }
}

/// A collision-free path.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The waypoints, start first and goal last, one value per planned joint (rad or m); the
    /// arm moves straight in joint space between them.
    pub path: Vec<Vec<f64>>,
    /// Waypoints of the path as the trees gave it, before shortcutting.
    pub found_waypoints: usize,
    /// Iterations of the search (0 when start and goal see each other).
    pub iterations: usize,
    /// Configurations checked, search and shortcutting together.
    pub checks: u64,
}

/// Why there is no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A configuration with the wrong number of values.
    #[error("the {which} has {got} values; the planned joints are {expected}: {names}")]
    WrongLength {
        /// `start` or `goal`.
        which: &'static str,
        /// How many joints are planned.
        expected: usize,
        /// How many it has.
        got: usize,
        /// Their names, in order.
        names: String,
    },
    /// A value outside its joint's limits (or not a number).
    #[error("the {which}'s {joint} is {value} rad, outside its limits [{lower}, {upper}]")]
    OutOfLimits {
        /// `start` or `goal`.
        which: &'static str,
        /// The joint.
        joint: String,
        /// Its value.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// The start is in collision: no plan can begin there.
    #[error("the start is in collision: {0}")]
    StartInCollision(Contact),
    /// The goal is in collision.
    #[error("the goal is in collision: {0}")]
    GoalInCollision(Contact),
    /// The budget ran out.
    #[error("no path found within the budget of {iterations} iterations (trees of {start_tree} and {goal_tree} nodes); raise the budget or change the scene")]
    NoPath {
        /// The budget.
        iterations: usize,
        /// Nodes of the start's tree when it ended.
        start_tree: usize,
        /// Nodes of the goal's tree.
        goal_tree: usize,
    },
    /// The request's time limit ended it before the budget did.
    #[error("the time limit of {limit:?} ended the search after {iterations} iterations, before the budget did")]
    TimeLimit {
        /// The limit.
        limit: Duration,
        /// Iterations done.
        iterations: usize,
    },
}

/// One tree of RRT-Connect: configurations stored flat, each with its parent, and again a
/// joint at a time (what the nearest-node search runs along, in lanes).
struct Tree {
    dof: usize,
    q: Vec<f64>,
    parent: Vec<usize>,
    /// Per joint, every node's value.
    columns: Vec<Vec<f64>>,
    /// Every node's squared distance to the last query.
    distances: Vec<f64>,
}

impl Tree {
    fn new(root: &[f64]) -> Tree {
        let columns = root.iter().map(|x| vec![*x]).collect();
        Tree { dof: root.len(), q: root.to_vec(), parent: vec![usize::MAX], columns, distances: Vec::new() }
    }

    fn len(&self) -> usize {
        self.parent.len()
    }

    fn at(&self, i: usize) -> &[f64] {
        &self.q[i * self.dof..(i + 1) * self.dof]
    }

    fn add(&mut self, q: &[f64], parent: usize) -> usize {
        self.q.extend_from_slice(q);
        for (column, x) in self.columns.iter_mut().zip(q) {
            column.push(*x);
        }
        self.parent.push(parent);
        self.parent.len() - 1
    }

    /// The node nearest `q` (joint-space Euclidean; the first of equals). Every node's
    /// squared distance is summed a joint at a time, which the compiler runs in lanes: linear
    /// in the nodes, as a scan is, at a few instructions a node.
    fn nearest(&mut self, q: &[f64]) -> usize {
        let (first, rest) = self.columns.split_first().expect("a tree plans at least one joint");
        self.distances.clear();
        self.distances.extend(first.iter().map(|c| (c - q[0]) * (c - q[0])));
        for (column, x) in rest.iter().zip(&q[1..]) {
            for (d, c) in self.distances.iter_mut().zip(column) {
                let e = c - x;
                *d += e * e;
            }
        }
        // The least distance in lanes, then the first node at it.
        let chunks = self.distances.chunks_exact(LANES);
        // Distances are never NaN: a plain comparison, with no rule for NaN to branch on.
        let smaller = |m: f64, d: f64| if d < m { d } else { m };
        let tail = chunks.remainder().iter().copied().fold(f64::INFINITY, smaller);
        let least = chunks.fold(L::splat(f64::INFINITY), |m, c| m.min(L::from(<[f64; LANES]>::try_from(c).expect("a chunk of LANES"))));
        let least = least.to_array().into_iter().fold(tail, smaller);
        self.distances.iter().position(|&d| d == least).unwrap_or(0)
    }

    /// From node `i` back to the root.
    fn path_to_root(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.at(i).to_vec());
            i = self.parent[i];
        }
        out
    }
}

/// What a tree's step toward a configuration did.
enum Step {
    /// Blocked at once.
    Trapped,
    /// Grew a node, not yet at the target.
    Advanced(usize),
    /// Grew a node at the target.
    Reached(usize),
}

/// The planner of one arm in one scene.
#[derive(Debug)]
pub struct Planner<'c> {
    checker: &'c Checker,
    options: PlanOptions,
}

struct Search<'c> {
    checker: &'c Checker,
    options: &'c PlanOptions,
    scratch: Scratch,
    checks: u64,
}

impl Search<'_> {
    fn motion_free(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.checker.motion_is_free(a, b, self.options.tolerance, &mut self.scratch, &mut self.checks)
    }

    /// One step of `tree` toward `target`, at most `range` long, from its nearest node.
    fn extend(&mut self, tree: &mut Tree, target: &[f64]) -> Step {
        let near = tree.nearest(target);
        self.step(tree, near, target)
    }

    /// One step of `tree` from its node `near` toward `target`, at most `range` long.
    fn step(&mut self, tree: &mut Tree, near: usize, target: &[f64]) -> Step {
        let from = tree.at(near).to_vec();
        let (to, reached) = toward(&from, target, self.options.range);
        if !self.motion_free(&from, &to) {
            return Step::Trapped;
        }
        let i = tree.add(&to, near);
        if reached {
            Step::Reached(i)
        } else {
            Step::Advanced(i)
        }
    }

    /// Steps of `tree` toward `target` until it reaches it or is blocked. Each step after the
    /// first starts from the node the last one grew, with no search: that node is the tree's
    /// nearest to `target` (the nearest before it was `d` away, every other node at least as
    /// far, and it is `range` nearer), so the path is the one a search at each step gives.
    fn connect(&mut self, tree: &mut Tree, target: &[f64]) -> Option<usize> {
        let mut near = tree.nearest(target);
        loop {
            match self.step(tree, near, target) {
                Step::Trapped => return None,
                Step::Advanced(i) => near = i,
                Step::Reached(i) => return Some(i),
            }
        }
    }
}

impl<'c> Planner<'c> {
    /// A planner with these options.
    pub fn new(checker: &'c Checker, options: PlanOptions) -> Planner<'c> {
        Planner { checker, options }
    }

    /// The options.
    pub fn options(&self) -> &PlanOptions {
        &self.options
    }

    /// The start and goal: their lengths first, then their limits, then their collisions.
    fn check_ends(&self, start: &[f64], goal: &[f64], scratch: &mut Scratch) -> Result<(), PlanError> {
        let model = self.checker.model();
        let ends = [("start", start), ("goal", goal)];
        for (which, q) in ends {
            if q.len() != model.dof() {
                return Err(PlanError::WrongLength { which, expected: model.dof(), got: q.len(), names: model.joint_names().join(", ") });
            }
        }
        for (which, q) in ends {
            for (k, &v) in q.iter().enumerate() {
                let (lower, upper) = model.limits(k);
                if !v.is_finite() || (!model.is_continuous(k) && (v < lower - 1e-9 || v > upper + 1e-9)) {
                    return Err(PlanError::OutOfLimits { which, joint: model.joint_names()[k].clone(), value: v, lower, upper });
                }
            }
        }
        if let Some(c) = self.checker.contact(start, scratch) {
            return Err(PlanError::StartInCollision(c));
        }
        if let Some(c) = self.checker.contact(goal, scratch) {
            return Err(PlanError::GoalInCollision(c));
        }
        Ok(())
    }

    /// A collision-free path from `start` to `goal` (the planned joints, root to tip).
    pub fn plan(&self, start: &[f64], goal: &[f64]) -> Result<Plan, PlanError> {
        let began = Instant::now();
        let mut search = Search { checker: self.checker, options: &self.options, scratch: self.checker.scratch(), checks: 0 };
        self.check_ends(start, goal, &mut search.scratch)?;
        let mut rng = StdRng::seed_from_u64(self.options.seed);
        if search.motion_free(start, goal) {
            let path = vec![start.to_vec(), goal.to_vec()];
            return Ok(Plan { path, found_waypoints: 2, iterations: 0, checks: search.checks });
        }
        let model = self.checker.model();
        // Sampling bounds: a continuous joint's span is widened to hold its start and goal.
        let bounds: Vec<(f64, f64)> = (0..model.dof())
            .map(|k| {
                let (lo, hi) = model.limits(k);
                if model.is_continuous(k) {
                    (lo.min(start[k]).min(goal[k]), hi.max(start[k]).max(goal[k]))
                } else {
                    (lo, hi)
                }
            })
            .collect();
        let mut a = Tree::new(start);
        let mut b = Tree::new(goal);
        let mut a_is_start = true;
        let mut target = vec![0.0; model.dof()];
        for iteration in 1..=self.options.max_iterations {
            if let Some(limit) = self.options.time_limit {
                if iteration % 32 == 0 && began.elapsed() > limit {
                    return Err(PlanError::TimeLimit { limit, iterations: iteration });
                }
            }
            for (v, &(lo, hi)) in target.iter_mut().zip(&bounds) {
                *v = rng.random_range(lo..=hi);
            }
            let new = match search.extend(&mut a, &target) {
                Step::Trapped => None,
                Step::Advanced(i) | Step::Reached(i) => Some(i),
            };
            if let Some(i) = new {
                let q = a.at(i).to_vec();
                if let Some(j) = search.connect(&mut b, &q) {
                    let mut path = a.path_to_root(i);
                    path.reverse();
                    path.extend(b.path_to_root(j).into_iter().skip(1));
                    if !a_is_start {
                        path.reverse();
                    }
                    let found_waypoints = path.len();
                    let path = self.shortcut(path, &mut search, &mut rng);
                    return Ok(Plan { path, found_waypoints, iterations: iteration, checks: search.checks });
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        let (start_tree, goal_tree) = if a_is_start { (a.len(), b.len()) } else { (b.len(), a.len()) };
        Err(PlanError::NoPath { iterations: self.options.max_iterations, start_tree, goal_tree })
    }

    /// Drops waypoints the path can go straight past, tries random straight cuts, drops again.
    fn shortcut(&self, path: Vec<Vec<f64>>, search: &mut Search<'_>, rng: &mut StdRng) -> Vec<Vec<f64>> {
        let mut path = reduce(path, search);
        for _ in 0..self.options.shortcut_iterations {
            if path.len() < 3 {
                break;
            }
            let segments = path.len() - 1;
            let (mut i, mut j) = (rng.random_range(0..segments), rng.random_range(0..segments));
            if i == j {
                continue;
            }
            if i > j {
                std::mem::swap(&mut i, &mut j);
            }
            let (ti, tj): (f64, f64) = (rng.random(), rng.random());
            let lerp = |k: usize, t: f64| -> Vec<f64> { path[k].iter().zip(&path[k + 1]).map(|(a, b)| a + (b - a) * t).collect() };
            let (qi, qj) = (lerp(i, ti), lerp(j, tj));
            let old: f64 =
                distance(&qi, &path[i + 1]) + (i + 1..j).map(|k| distance(&path[k], &path[k + 1])).sum::<f64>() + distance(&path[j], &qj);
            if distance(&qi, &qj) < old - 1e-9 && search.motion_free(&qi, &qj) {
                let mut next = path[..=i].to_vec();
                next.push(qi);
                next.push(qj);
                next.extend_from_slice(&path[j + 1..]);
                path = next;
            }
        }
        reduce(path, search)
    }
}

/// From each waypoint, straight to the farthest later one it sees.
fn reduce(path: Vec<Vec<f64>>, search: &mut Search<'_>) -> Vec<Vec<f64>> {
    let mut out = vec![path[0].clone()];
    let mut i = 0;
    while i < path.len() - 1 {
        let mut j = path.len() - 1;
        while j > i + 1 && !search.motion_free(&path[i], &path[j]) {
            j -= 1;
        }
        out.push(path[j].clone());
        i = j;
    }
    // Waypoints closer than a rounding error make zero-length motions.
    out.dedup_by(|a, b| distance(a, b) < 1e-12);
    out
}

/// The configuration at most `range` from `from` on the straight way to `target`, and whether
/// it is `target`.
fn toward(from: &[f64], target: &[f64], range: f64) -> (Vec<f64>, bool) {
    let d = distance(from, target);
    if d <= range {
        (target.to_vec(), true)
    } else {
        let t = range / d;
        (from.iter().zip(target).map(|(a, b)| a + (b - a) * t).collect(), false)
    }
}

/// Joint-space Euclidean distance.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

/// The length of a path in joint space (the sum of its straight motions).
pub fn path_length(path: &[Vec<f64>]) -> f64 {
    path.windows(2).map(|w| distance(&w[0], &w[1])).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nearest-node search finds the first node at the least distance (against a plain
    /// scan, on random trees with repeated nodes), and the node a step grows toward a target is
    /// the tree's nearest to it, which is why a connect steps on from it without a search.
    #[test]
    fn the_node_a_step_grew_toward_a_target_is_the_trees_nearest_to_it() {
        let mut rng = StdRng::seed_from_u64(3);
        let range = PlanOptions::default().range;
        let random = |rng: &mut StdRng| -> Vec<f64> { (0..7).map(|_| rng.random_range(-3.0..3.0)).collect() };
        let scan = |tree: &Tree, target: &[f64]| {
            let d: Vec<f64> = (0..tree.len()).map(|i| distance(tree.at(i), target)).collect();
            (0..tree.len()).find(|&i| d.iter().all(|&x| d[i] <= x)).unwrap()
        };
        let mut steps = 0;
        for _ in 0..200 {
            let mut tree = Tree::new(&random(&mut rng));
            for _ in 0..rng.random_range(0..300) {
                let parent = rng.random_range(0..tree.len());
                // Every fifth node again, so that some distances are equal.
                let q = if rng.random_range(0..5) == 0 { tree.at(parent).to_vec() } else { random(&mut rng) };
                tree.add(&q, parent);
            }
            let target = if rng.random_range(0..5) == 0 { tree.at(tree.len() - 1).to_vec() } else { random(&mut rng) };
            let mut near = tree.nearest(&target);
            assert_eq!(near, scan(&tree, &target));
            loop {
                let (to, reached) = toward(tree.at(near), &target, range);
                near = tree.add(&to, near);
                if reached {
                    // A connect ends here, with no search after.
                    break;
                }
                assert_eq!(tree.nearest(&target), near, "after {steps} steps");
                steps += 1;
            }
        }
        assert!(steps > 200, "{steps} steps");
    }
}
