//! The layout the viewer opens with: the 3D view on the left; on the right the joint
//! positions with their setpoints, the efforts, the step responses and velocities in tabs,
//! and the log. With several namespaces (a classroom), every robot shares the 3D view and
//! each plot shows every robot's joints. In a web page beside braco's own panel (`braco
//! teach`), the viewer's side panels and time panel start collapsed: the arm gets the room.
//!
//! The 3D view opens on the whole arm ([`Eye::framing`]): rerun's own first guess frames the
//! scene's origin, which for an arm is its base, with the rest running off the view.

use braco_robot::{Geometry, Robot};
use nalgebra::{Point3, Vector3};
use rerun::{
    blueprint::{
        components::{Eye3DKind, PanelState},
        Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView, Tabs, TextLogView,
        TimePanel, TimeSeriesView, Vertical,
    },
    external::{re_log_types::LogMsg, re_sdk_types::blueprint::archetypes::EyeControls3D},
    EntityPath, RecordingStream, RecordingStreamBuilder, RecordingStreamResult,
};

/// rerun's default vertical field of view of a 3D view, 55° (`DEFAULT_FOV_Y` in rerun's
/// `re_view_spatial`).
pub const FIELD_OF_VIEW_Y: f64 = 55.0 * std::f64::consts::PI / 180.0;
/// The narrowest view framed, width over height: the teach page's 3D view is about 0.68
/// (520 × 770 px in a 1400 × 900 window); the native viewer's is wider than high.
const NARROWEST_ASPECT: f64 = 0.6;
/// The angle the arm is framed in, from the view's axis to its nearest edge (rad): the
/// horizontal half-angle of the narrowest view.
pub fn half_angle() -> f64 {
    ((FIELD_OF_VIEW_Y / 2.0).tan() * NARROWEST_ASPECT).atan()
}
/// Room around the arm: the arm's bounding sphere fills 1 / MARGIN of the view's height.
const MARGIN: f64 = 1.15;
/// Where the eye looks from, seen from the arm (the root frame, z up): in front (+x), to the
/// right (−y), above, as a photograph of an arm on a bench is taken.
const FROM: [f64; 3] = [1.0, -0.8, 0.6];

/// Where the 3D view's eye is and what it looks at, in the root frame (m, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eye {
    /// The eye, m.
    pub position: Point3<f64>,
    /// The point it orbits and looks at: the centre of the arm's bounding box, m.
    pub look_target: Point3<f64>,
}

impl Eye {
    /// The eye that shows the whole of `robot` at the joint values `q` (movable joints in
    /// [`Robot::movable_joints`] order; the simulator starts at zero): every point of every
    /// visual inside the view with a margin. `None` when `q` does not fit the robot.
    pub fn framing(robot: &Robot, q: &[f64]) -> Option<Eye> {
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for p in outline(robot, q)? {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        if !(lo.iter().chain(hi.iter()).all(|v| v.is_finite())) {
            return None;
        }
        let centre = Point3::from((lo + hi) / 2.0);
        // A bounding sphere seen at half-angle asin(r / d) fills the view when that is half
        // the field of view; at least 5 cm, so that a tiny arm is not seen from inside.
        let radius = ((hi - lo).norm() / 2.0).max(0.05);
        let distance = MARGIN * radius / half_angle().sin();
        Some(Eye { position: centre + Vector3::from(FROM).normalize() * distance, look_target: centre })
    }

    fn archetype(&self) -> EyeControls3D {
        let f = |p: Point3<f64>| [p.x as f32, p.y as f32, p.z as f32];
        EyeControls3D::new()
            .with_kind(Eye3DKind::Orbital)
            .with_position(f(self.position))
            .with_look_target(f(self.look_target))
            .with_eye_up([0.0f32, 0.0, 1.0])
    }
}

/// The entity queries of `what` (`joints/position`, …) for each namespace: rerun entity
/// paths with rerun's `/**` for a subtree (not Zenoh keys).
fn queries(namespaces: &[String], what: &[&str]) -> Vec<String> {
    namespaces.iter().flat_map(|ns| what.iter().map(move |w| [crate::entity_root(ns).as_str(), w, "**"].join("/"))).collect()
}

/// Points whose hull holds every visual of `robot` at `q` (root frame, m): each link's origin,
/// the corners of each primitive's box, each mesh's vertices. `None` when `q` does not fit.
fn outline(robot: &Robot, q: &[f64]) -> Option<Vec<Point3<f64>>> {
    let poses = braco_kinematics::link_poses(robot, q).ok()?;
    let mut points = Vec::new();
    let corners = |h: Vector3<f64>| {
        (0..8).map(move |k| {
            Point3::new(if k & 1 == 0 { -h.x } else { h.x }, if k & 2 == 0 { -h.y } else { h.y }, if k & 4 == 0 { -h.z } else { h.z })
        })
    };
    for (link, pose) in robot.links.iter().zip(&poses) {
        points.push(Point3::from(pose.translation.vector));
        for shape in &link.visuals {
            let at = pose * shape.origin;
            match &shape.geometry {
                Geometry::Box { size } => points.extend(corners(Vector3::from(*size) / 2.0).map(|c| at * c)),
                Geometry::Cylinder { radius, length } => {
                    points.extend(corners(Vector3::new(*radius, *radius, length / 2.0)).map(|c| at * c))
                }
                Geometry::Sphere { radius } => points.extend(corners(Vector3::repeat(*radius)).map(|c| at * c)),
                Geometry::Mesh { mesh, .. } => points.extend(mesh.vertices.iter().map(|v| at * v)),
            }
        }
    }
    Some(points)
}

/// The default layout for these namespaces; `in_page`: the viewer sits in braco's teach page.
/// Also the blueprint path of its 3D view, for [`send`]'s eye.
pub fn layout(namespaces: &[String], in_page: bool) -> (Blueprint, EntityPath) {
    let arm = ContainerLike::from(
        Spatial3DView::new("arm").with_origin("/").with_contents(queries(namespaces, &["robot", "ee", "scene", "plan"])),
    );
    let ContainerLike::View(view) = &arm else { unreachable!("a Spatial3DView is a view") };
    let arm_view = view.blueprint_path();
    let positions = TimeSeriesView::new("joint positions and setpoints (rad, m)")
        .with_contents(queries(namespaces, &["joints/position", "joints/setpoint"]));
    let efforts = TimeSeriesView::new("joint efforts (N·m, N)").with_contents(queries(namespaces, &["joints/effort"]));
    let velocities = TimeSeriesView::new("joint velocities (rad/s, m/s)").with_contents(queries(namespaces, &["joints/velocity"]));
    let steps = TimeSeriesView::new("step responses (s, %, rad)").with_contents(queries(namespaces, &["step_response"]));
    let log = TextLogView::new("log").with_contents(namespaces.iter().map(|ns| format!("{}/log", crate::entity_root(ns))));
    let right = Vertical::new([
        ContainerLike::from(positions),
        ContainerLike::from(Tabs::new([ContainerLike::from(efforts), ContainerLike::from(velocities), ContainerLike::from(steps)])),
        ContainerLike::from(log),
    ])
    .with_row_shares([2.0, 2.0, 1.0]);
    let blueprint = Blueprint::new(Horizontal::new([arm, ContainerLike::from(right)]).with_column_shares([3.0, 2.0]));
    if !in_page {
        return (blueprint, arm_view);
    }
    let blueprint = blueprint
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_state(PanelState::Collapsed));
    (blueprint, arm_view)
}

/// Sends `blueprint` to `rec`'s viewers, with `eye` set on its 3D view `arm_view`.
///
/// rerun 0.36's `Spatial3DView` has no setter for its eye, so the blueprint is built into
/// messages first and the eye's `EyeControls3D` property is logged into the same blueprint
/// store, where rerun's own views keep it (`view/<id>/EyeControls3D`), before it is activated.
pub fn send(rec: &RecordingStream, blueprint: &Blueprint, arm_view: &EntityPath, eye: Option<Eye>) -> RecordingStreamResult<()> {
    let app = rec.store_info().map(|info| info.application_id().clone()).unwrap_or_else(|| "braco".into());
    let (capture, built) = RecordingStreamBuilder::new(app.clone()).memory()?;
    blueprint.send(&capture, BlueprintActivation::default())?;
    let mut msgs: Vec<LogMsg> = built.take().into_iter().filter(|m| m.store_id().is_blueprint()).collect();
    let activation = match msgs.iter().rposition(|m| matches!(m, LogMsg::BlueprintActivationCommand(_))) {
        Some(i) => match msgs.remove(i) {
            LogMsg::BlueprintActivationCommand(cmd) => cmd,
            _ => unreachable!("the position of an activation command"),
        },
        None => {
            tracing::warn!("logger: rerun built the layout without activating it; the layout is not sent");
            return Ok(());
        }
    };
    if let Some(eye) = eye {
        let (stream, logged) =
            RecordingStreamBuilder::new(app).recording_id(activation.blueprint_id.recording_id().clone()).blueprint().memory()?;
        // Blueprint data lives on the `blueprint` timeline, as rerun's own builder logs it.
        stream.set_time_sequence("blueprint", 0);
        stream.log(arm_view.join(&EntityPath::from("EyeControls3D")), &eye.archetype())?;
        msgs.extend(
            logged.take().into_iter().filter(|m| !matches!(m, LogMsg::SetStoreInfo(_)) && m.store_id() == &activation.blueprint_id),
        );
    }
    rec.send_blueprint(msgs, activation);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest angle between the view's axis and a point of `robot`'s visuals at `q`.
    fn widest_angle(robot: &Robot, q: &[f64], eye: &Eye) -> f64 {
        let axis = (eye.look_target - eye.position).normalize();
        outline(robot, q).unwrap().iter().map(|p| (p - eye.position).normalize().dot(&axis).clamp(-1.0, 1.0).acos()).fold(0.0, f64::max)
    }

    #[test]
    fn the_3d_view_opens_on_the_whole_arm_of_every_built_in_robot() {
        for name in braco_robot::builtin_names() {
            let robot = Robot::builtin(name).unwrap();
            let q = vec![0.0; robot.movable_joints().len()];
            let eye = Eye::framing(&robot, &q).unwrap();
            let widest = widest_angle(&robot, &q, &eye);
            // Inside the view, and not a speck in it: the arm spans most of the view's height.
            assert!(
                widest < half_angle(),
                "{name}: a vertex {:.1}° off the axis, the view shows ±{:.1}°",
                widest.to_degrees(),
                half_angle().to_degrees()
            );
            assert!(widest > half_angle() / 4.0, "{name}: the arm spans only ±{:.1}° of the view", widest.to_degrees());
            assert!(eye.position.z > eye.look_target.z, "{name}: the eye looks from above");
        }
    }

    #[test]
    fn joint_values_that_do_not_fit_the_robot_frame_nothing() {
        let robot = Robot::builtin("ur5").unwrap();
        assert_eq!(Eye::framing(&robot, &[0.0]), None);
        assert_eq!(Eye::framing(&robot, &[f64::NAN; 6]), None);
    }

    #[test]
    fn the_eye_is_sent_with_the_layout_on_its_3d_view() {
        let (rec, storage) = RecordingStreamBuilder::new("braco_test").memory().unwrap();
        let (blueprint, arm_view) = layout(&["arm_model".to_string()], false);
        let eye = Eye { position: Point3::new(2.0, -1.0, 1.5), look_target: Point3::new(0.0, 0.0, 0.4) };
        send(&rec, &blueprint, &arm_view, Some(eye)).unwrap();
        let msgs = storage.take();
        let activation = msgs.iter().position(|m| matches!(m, LogMsg::BlueprintActivationCommand(_))).expect("the layout is activated");
        let eye_at = arm_view.join(&EntityPath::from("EyeControls3D"));
        let logged = msgs.iter().position(|m| match m {
            LogMsg::ArrowMsg(_, arrow) => {
                let chunk = rerun::log::Chunk::from_arrow_msg(arrow).unwrap();
                chunk.entity_path() == &eye_at
            }
            _ => false,
        });
        let logged = logged.expect("the eye is in the blueprint");
        assert!(logged < activation, "the eye comes before the layout is activated");
    }
}
