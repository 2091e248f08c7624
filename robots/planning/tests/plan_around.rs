//! Plans around obstacles on the built-in arms, each verified on the exact geometry.

use std::sync::Arc;

use braco_planning::{
    goals, path_length, timing, Checker, CollisionModel, ExactChecker, ModelOptions, PairReason, PlanError, PlanOptions, Planner, Scene,
};
use braco_robot::Robot;

/// rad: the joint-space step of the exact check along a path (ten times finer than the
/// 0.02 rad at which MoveIt-style planners check motions).
const EXACT_STEP: f64 = 0.002;

fn model(robot: &str) -> Arc<CollisionModel> {
    let robot = Robot::builtin(robot).unwrap();
    Arc::new(CollisionModel::new(&robot, &ModelOptions::default()).unwrap())
}

fn scene(yaml: &str) -> Scene {
    Scene::from_yaml(yaml, "test_scene.yaml".as_ref()).unwrap()
}

/// A wall in front of the UR5 (its arm reaches out along −x at zero pan), between its left
/// and its right, as high as its wrist.
const UR5_WALL: &str = "
objects:
  - name: wall
    box: {size: [0.3, 0.04, 0.5]}
    xyz: [-0.45, 0.0, 0.25]
";

const UR5_LEFT: [f64; 6] = [0.7, -1.57, 1.57, -1.57, -1.57, 0.0];
const UR5_RIGHT: [f64; 6] = [-0.7, -1.57, 1.57, -1.57, -1.57, 0.0];

/// Asserts a plan starts and ends where asked and is free on the exact geometry.
fn assert_verified(checker: &Checker, scene: &Scene, path: &[Vec<f64>], start: &[f64], goal: &[f64]) {
    assert_eq!(path.first().unwrap().as_slice(), start);
    assert_eq!(path.last().unwrap().as_slice(), goal);
    let exact = ExactChecker::new(checker.model().clone(), scene);
    if let Some((q, contact)) = exact.path_contact(path, EXACT_STEP) {
        panic!("the path collides on the exact geometry at {q:?}: {contact}");
    }
}

#[test]
fn the_ur5_goes_around_a_wall_that_stands_on_the_straight_line() {
    let scene = scene(UR5_WALL);
    let checker = Checker::new(model("ur5"), &scene);
    let options = PlanOptions::default();
    let mut scratch = checker.scratch();
    let mut checks = 0;
    assert!(
        !checker.motion_is_free(&UR5_LEFT, &UR5_RIGHT, options.tolerance, &mut scratch, &mut checks),
        "the straight motion must hit the wall"
    );
    let plan = Planner::new(&checker, options.clone()).plan(&UR5_LEFT, &UR5_RIGHT).unwrap();
    assert!(plan.path.len() >= 3, "a path around has a waypoint: {:?}", plan.path);
    assert_verified(&checker, &scene, &plan.path, &UR5_LEFT, &UR5_RIGHT);
}

#[test]
fn the_same_seed_gives_the_same_path_and_another_seed_may_not() {
    let scene = scene(UR5_WALL);
    let checker = Checker::new(model("ur5"), &scene);
    let plan = |seed| Planner::new(&checker, PlanOptions { seed, ..PlanOptions::default() }).plan(&UR5_LEFT, &UR5_RIGHT).unwrap();
    let (a, b) = (plan(7), plan(7));
    assert_eq!(a, b);
    let others: Vec<_> = (8..12).map(plan).collect();
    assert!(others.iter().any(|o| o.path != a.path), "four other seeds all gave seed 7's path");
}

#[test]
fn a_start_inside_an_obstacle_is_refused_naming_the_link_and_the_obstacle() {
    let scene = scene(UR5_WALL);
    let checker = Checker::new(model("ur5"), &scene);
    // Turned from its left to its right, the arm's wrist meets the wall somewhere.
    let mut scratch = checker.scratch();
    let inside = (0..=140)
        .map(|i| {
            let mut q = UR5_LEFT;
            q[0] = 0.7 - i as f64 * 0.01;
            q
        })
        .find(|q| checker.contact(q, &mut scratch).is_some_and(|c| c.other == "wall"))
        .expect("a pan angle where the arm is in the wall");
    let err = Planner::new(&checker, PlanOptions::default()).plan(&inside, &UR5_RIGHT).unwrap_err();
    let PlanError::StartInCollision(contact) = &err else { panic!("{err}") };
    assert_eq!(contact.other, "wall");
    assert!(checker.model().joint_names().len() == 6);
    let text = err.to_string();
    assert!(text.contains("start") && text.contains("`wall`") && text.contains(&contact.link), "{text}");
}

#[test]
fn a_goal_out_of_limits_or_of_the_wrong_length_is_refused_by_name() {
    let checker = Checker::new(model("panda"), &Scene::default());
    let planner = Planner::new(&checker, PlanOptions::default());
    let start = [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0];
    let err = planner.plan(&start, &[0.0, 0.0, 0.0, 0.5, 0.0, 1.5, 0.0]).unwrap_err();
    assert!(matches!(&err, PlanError::OutOfLimits { joint, .. } if joint == "panda_joint4"), "{err}");
    let err = planner.plan(&start, &[0.0; 6]).unwrap_err().to_string();
    assert!(err.contains("6 values") && err.contains("panda_joint7"), "{err}");
}

#[test]
fn no_path_in_the_budget_is_said_in_words() {
    // The UR5 boxed in: a cage of four walls and a lid around its wrist.
    let scene = scene(
        "
objects:
  - {name: lid, box: {size: [0.3, 0.3, 0.02]}, xyz: [0.0, 0.0, 1.2]}
  - {name: post, cylinder: {radius: 0.2, length: 0.4}, xyz: [0.6, 0.0, 0.2]}
",
    );
    let checker = Checker::new(model("ur5"), &scene);
    let options = PlanOptions { max_iterations: 3, ..PlanOptions::default() };
    let result = Planner::new(&checker, options).plan(&UR5_LEFT, &UR5_RIGHT);
    match result {
        Err(PlanError::NoPath { iterations: 3, .. }) => {}
        Ok(plan) => assert_eq!(plan.iterations, 0, "a found path in 3 iterations: {plan:?}"),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn the_panda_reaches_into_a_shelf_and_the_path_is_timed_within_its_limits() {
    // A shelf in front of the Panda: two boards and a back; the goal has the hand on the
    // lower board, the start above the upper one.
    let scene = scene(
        "
objects:
  - {name: board_low, box: {size: [0.3, 0.8, 0.02]}, xyz: [0.55, 0.0, 0.25]}
  - {name: board_high, box: {size: [0.3, 0.8, 0.02]}, xyz: [0.55, 0.0, 0.6]}
  - {name: back, box: {size: [0.02, 0.8, 0.8]}, xyz: [0.71, 0.0, 0.4]}
",
    );
    let checker = Checker::new(model("panda"), &scene);
    let mut scratch = checker.scratch();
    let start = [0.0, -0.3, 0.0, -1.5, 0.0, 1.2, 0.8];
    assert!(checker.is_free(&start, &mut scratch), "{:?}", checker.contact(&start, &mut scratch));
    let target = braco_kinematics::ik::Target::position(0.5, 0.1, 0.4);
    let goal = goals::free_goals(&checker, &target, &start).unwrap().remove(0).q.to_vec();
    let options = PlanOptions::default();
    let plan = Planner::new(&checker, options.clone()).plan(&start, &goal).unwrap();
    assert_verified(&checker, &scene, &plan.path, &start, &goal);
    let limits = timing::JointLimits::from_model(checker.model());
    let timed = timing::time_path(&plan.path, &limits);
    assert_eq!(timed.first().unwrap().positions, start);
    assert_eq!(timed.last().unwrap().positions, goal);
    for w in timed.windows(2) {
        let dt = w[1].time_from_start - w[0].time_from_start;
        assert!(dt > 0.0);
        for k in 0..7 {
            assert!(w[1].velocities[k].abs() <= limits.velocity[k] + 1e-9);
            let accel = (w[1].velocities[k] - w[0].velocities[k]) / dt;
            assert!(accel.abs() <= limits.acceleration[k] + 1e-9, "joint {k}: {accel} rad/s²");
        }
    }
    assert!(path_length(&plan.path) > 0.0);
}

#[test]
fn adjacent_links_are_not_checked_and_far_ones_are() {
    let m = model("panda");
    let skipped = m.skipped_pairs();
    assert!(skipped.iter().any(|&(a, b, r)| (a, b) == ("panda_link3", "panda_link4") && r == PairReason::Adjacent), "{skipped:?}");
    let checked = m.checked_pairs();
    assert!(checked.contains(&("panda_link1", "panda_link6")) || checked.contains(&("panda_link2", "panda_link7")), "{checked:?}");
}

#[test]
fn an_srdf_is_taken_as_it_is_and_a_wrong_link_in_it_is_named_with_its_line() {
    let robot = Robot::builtin("panda").unwrap();
    let srdf = "<robot name=\"panda\">\n  <disable_collisions link1=\"panda_link0\" link2=\"panda_link1\" reason=\"Adjacent\"/>\n  <disable_collisions link1=\"panda_link1\" link2=\"panda_hand\" reason=\"Never\"/>\n</robot>\n";
    let err = braco_planning::Srdf::parse(srdf, "panda.srdf", &robot).unwrap_err().to_string();
    assert!(err.contains("panda.srdf:3") && err.contains("panda_hand"), "{err}");
    let srdf = braco_planning::Srdf::parse(&srdf.replace("panda_hand", "panda_link2"), "panda.srdf", &robot).unwrap();
    let options = ModelOptions { srdf: Some(srdf), ..ModelOptions::default() };
    let m = CollisionModel::new(&robot, &options).unwrap();
    assert_eq!(m.skipped_pairs().len(), 2);
    assert!(m.checked_pairs().contains(&("panda_link2", "panda_link3")), "adjacent but not in the SRDF: checked");
}

#[test]
fn spheres_that_touch_where_the_links_do_not_do_not_stop_a_goal() {
    // arm_model at (0.3, 0.2, 0.1): the spheres of its base and of link_01 overlap (spheres
    // reach out of a link), its real geometry does not; the links' own shapes decide.
    let checker = Checker::new(model("arm_model"), &Scene::default());
    let mut scratch = checker.scratch();
    let q = [0.3, 0.2, 0.1];
    assert_eq!(checker.contact(&q, &mut scratch), None);
    let exact = ExactChecker::new(checker.model().clone(), &Scene::default());
    assert_eq!(exact.contact(&q), None);
}

/// A shelf of two boards and a back, `front` m out from the base along `x` (−1 for the UR5,
/// which reaches along −x at zero pan).
fn shelf(front: f64, x: f64) -> Scene {
    let at = |d: f64| x * (front + d);
    scene(&format!(
        "
objects:
  - {{name: board_low, box: {{size: [0.3, 0.8, 0.02]}}, xyz: [{}, 0.0, 0.25]}}
  - {{name: board_high, box: {{size: [0.3, 0.8, 0.02]}}, xyz: [{}, 0.0, 0.6]}}
  - {{name: back, box: {{size: [0.02, 0.8, 0.8]}}, xyz: [{}, 0.0, 0.4]}}
",
        at(0.15),
        at(0.15),
        at(0.31)
    ))
}

/// Plans from `start` to the first free IK answer for a tip at `target` (inside the shelf),
/// and verifies the path on the exact geometry: the plan's length and waypoints.
fn into_the_shelf(model: Arc<CollisionModel>, scene: &Scene, start: &[f64], target: [f64; 3]) -> Vec<Vec<f64>> {
    let checker = Checker::new(model, scene);
    let mut scratch = checker.scratch();
    assert!(checker.is_free(start, &mut scratch), "{:?}", checker.contact(start, &mut scratch));
    let target = braco_kinematics::ik::Target::position(target[0], target[1], target[2]);
    let goal = goals::free_goals(&checker, &target, start).unwrap().remove(0).q.to_vec();
    let mut checks = 0;
    assert!(
        !checker.motion_is_free(start, &goal, PlanOptions::default().tolerance, &mut scratch, &mut checks),
        "the straight motion must go through a board, or the test shows nothing"
    );
    let plan = Planner::new(&checker, PlanOptions::default()).plan(start, &goal).unwrap();
    assert_verified(&checker, scene, &plan.path, start, &goal);
    plan.path
}

#[test]
fn the_ur5_reaches_into_a_shelf_verified_on_the_exact_geometry() {
    // The tip above the upper board, then between the boards.
    let start = [0.0, -1.9, 1.2, -0.9, -1.57, 0.0];
    let path = into_the_shelf(model("ur5"), &shelf(0.4, -1.0), &start, [-0.6, 0.1, 0.4]);
    assert!(path.len() >= 3, "{path:?}");
}

#[test]
fn a_gen3_class_arm_with_endless_joints_reaches_into_a_shelf_verified_on_the_exact_geometry() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/gen3_class.urdf");
    let robot = Robot::load(file).unwrap();
    let model = Arc::new(CollisionModel::new(&robot, &ModelOptions::default()).unwrap());
    assert_eq!(model.dof(), 7);
    // Bent over the upper board, the tip above it; the goal between the boards.
    let start = [0.0, 0.3, 0.0, 0.9, 0.0, 0.9, 0.0];
    let path = into_the_shelf(model.clone(), &shelf(0.4, 1.0), &start, [0.6, 0.1, 0.4]);
    assert!(path.len() >= 3, "{path:?}");
    // The endless joints stay within one turn of where they started: no whole turn taken for free.
    for q in &path {
        for k in [0, 2, 4, 6] {
            assert!((q[k] - start[k]).abs() <= std::f64::consts::PI + 1e-9, "joint {} at {} rad", k + 1, q[k]);
        }
    }
}

#[test]
fn a_models_spheres_and_pairs_are_read_back_from_the_cache_until_its_description_changes() {
    let dir = std::env::temp_dir().join(format!("braco-collision-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let options = ModelOptions { cache_dir: Some(dir.clone()), ..ModelOptions::default() };
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/gen3_class.urdf");
    let robot = Robot::load(file).unwrap();
    let made = CollisionModel::new(&robot, &options).unwrap();
    assert!(!made.from_cache());
    let read = CollisionModel::new(&robot, &options).unwrap();
    assert!(read.from_cache(), "the second build reads the first one's spheres and pairs");
    assert_eq!(read.spheres(), made.spheres());
    assert_eq!(read.skipped_pairs(), made.skipped_pairs());
    let checker = |m: CollisionModel| Checker::new(Arc::new(m), &shelf(0.4, 1.0));
    let (a, b) = (checker(made), checker(read));
    let q = [0.0, 0.8, 0.0, 1.2, 0.0, 0.8, 0.0];
    assert_eq!(a.contact(&q, &mut a.scratch()), b.contact(&q, &mut b.scratch()));

    // Another description (thicker links), another entry; the first is kept.
    let thicker = dir.join("gen3_thick.urdf");
    std::fs::write(&thicker, std::fs::read_to_string(file).unwrap().replace("radius=\"0.045\"", "radius=\"0.05\"")).unwrap();
    let other = CollisionModel::new(&Robot::load(&thicker.to_string_lossy()).unwrap(), &options).unwrap();
    assert!(!other.from_cache());
    let entries: Vec<_> = std::fs::read_dir(dir.join("collision")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(entries.len(), 2, "{entries:?}");

    // A damaged entry is made again and written over.
    for e in &entries {
        std::fs::write(e, "{ not json").unwrap();
    }
    assert!(!CollisionModel::new(&robot, &options).unwrap().from_cache());
    assert!(CollisionModel::new(&robot, &options).unwrap().from_cache());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every kind of obstacle around the UR5, and a thin wide board (its bounding sphere far
/// larger than it, as a shelf's or a table's).
const UR5_CLUTTER: &str = include_str!("fixtures/ur5_clutter.yaml");

/// Random motions between free ends among `scene`'s obstacles: every one the check calls
/// free is free on the exact geometry at ten times the planner's resolution (`free_wanted` of
/// them), and at least `blocked_wanted` are not called free.
fn motions_called_free_are_free_on_the_exact_geometry(
    model: Arc<CollisionModel>,
    scene: &Scene,
    free_wanted: usize,
    blocked_wanted: usize,
) {
    use rand::{Rng, SeedableRng};
    let checker = Checker::new(model, scene);
    let exact = ExactChecker::new(checker.model().clone(), scene);
    let dof = checker.model().dof();
    let limits: Vec<(f64, f64)> = (0..dof).map(|k| checker.model().limits(k)).collect();
    let mut scratch = checker.scratch();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let (mut free, mut blocked) = (0, 0);
    while free < free_wanted {
        let a: Vec<f64> = (0..dof).map(|k| rng.random_range(limits[k].0.max(-3.0)..=limits[k].1.min(3.0))).collect();
        let b: Vec<f64> = a.iter().map(|x| x + rng.random_range(-1.5..1.5)).collect();
        if !checker.is_free(&a, &mut scratch) || !checker.is_free(&b, &mut scratch) {
            continue;
        }
        if !checker.motion_is_free(&a, &b, PlanOptions::default().tolerance, &mut scratch, &mut 0) {
            blocked += 1;
            continue;
        }
        free += 1;
        if let Some((q, contact)) = exact.path_contact(&[a.clone(), b.clone()], EXACT_STEP) {
            panic!("the motion {a:?} → {b:?} was called free, but at {q:?}: {contact}");
        }
    }
    assert!(blocked >= blocked_wanted, "the scene blocks some motions between free ends ({blocked} of {})", blocked + free);
}

#[test]
fn a_motion_the_check_calls_free_touches_nothing_anywhere_along_it_on_the_exact_geometry() {
    motions_called_free_are_free_on_the_exact_geometry(model("ur5"), &scene(UR5_CLUTTER), 60, 10);
}

/// The Gen3-class arm with each link's cylinder given as the spheres along its axis, as a
/// spherized description (VAMP's Panda) gives its links: written at test time from the fixture.
fn spherized_gen3_class() -> Robot {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/gen3_class.urdf");
    let text = std::fs::read_to_string(file).unwrap();
    let value = |line: &str, name: &str| -> f64 {
        let rest = &line[line.find(&format!("{name}=\"")).unwrap() + name.len() + 2..];
        rest[..rest.find('"').unwrap()].split_whitespace().last().unwrap().parse().unwrap()
    };
    let spherized: String = text
        .lines()
        .map(|line| {
            if !line.contains("<collision>") {
                return line.to_string();
            }
            let (z, radius, length) = (value(line, "xyz"), value(line, "radius"), value(line, "length"));
            let n = (length / radius).ceil() as usize + 1;
            (0..n)
                .map(|i| {
                    let at = z - length / 2.0 + length * i as f64 / (n - 1) as f64;
                    format!("    <collision><origin xyz=\"0 0 {at}\"/><geometry><sphere radius=\"{radius}\"/></geometry></collision>")
                })
                .collect::<Vec<_>>()
                .join("\n")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let dir = std::env::temp_dir().join(format!("braco-spherized-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("gen3_spherized.urdf");
    std::fs::write(&path, spherized).unwrap();
    let robot = Robot::load(&path.to_string_lossy()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    robot
}

#[test]
fn on_a_spherized_arm_a_motion_the_check_calls_free_touches_nothing_on_its_own_spheres() {
    let robot = spherized_gen3_class();
    assert!(robot.links.iter().flat_map(|l| &l.collisions).all(|c| matches!(c.geometry, braco_robot::Geometry::Sphere { .. })));
    let model = Arc::new(CollisionModel::new(&robot, &ModelOptions { cache_dir: None, ..Default::default() }).unwrap());
    motions_called_free_are_free_on_the_exact_geometry(model, &scene(UR5_CLUTTER), 60, 10);
}
