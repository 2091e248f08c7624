//! The layout the viewer opens with: the 3D view on the left; on the right the joint
//! positions with their setpoints, the efforts, the step responses and velocities in tabs,
//! and the log. With several namespaces (a classroom), every robot shares the 3D view and
//! each plot shows every robot's joints. In a web page beside braco's own panel (`braco
//! teach`), the viewer's side panels and time panel start collapsed: the arm gets the room.

use rerun::blueprint::{
    components::PanelState, Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView, Tabs, TextLogView,
    TimePanel, TimeSeriesView, Vertical,
};

/// The entity queries of `what` (`joints/position`, …) for each namespace: rerun entity
/// paths with rerun's `/**` for a subtree (not Zenoh keys).
fn queries(namespaces: &[String], what: &[&str]) -> Vec<String> {
    namespaces.iter().flat_map(|ns| what.iter().map(move |w| [crate::entity_root(ns).as_str(), w, "**"].join("/"))).collect()
}

/// The default layout for these namespaces; `in_page`: the viewer sits in braco's teach page.
pub fn layout(namespaces: &[String], in_page: bool) -> Blueprint {
    let arm = Spatial3DView::new("arm").with_origin("/").with_contents(queries(namespaces, &["robot", "ee"]));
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
    let blueprint = Blueprint::new(Horizontal::new([ContainerLike::from(arm), ContainerLike::from(right)]).with_column_shares([3.0, 2.0]));
    if !in_page {
        return blueprint;
    }
    blueprint
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_state(PanelState::Collapsed))
}
