//! braco's xacro expansion (xacro-rs) against the URDF that PyPI `xacro` 2.1.1 writes for the
//! same input, compared as canonical XML: same elements in the same order, same attributes
//! (any order), numbers equal to 1e-12 relative.
//!
//! The references in tests/xacro were made with `pip install xacro==2.1.1` and
//! `xacro features.urdf.xacro > features.urdf`; for arm_model, `$(find arm_model)/urdf/` was
//! replaced by the relative path first (Python xacro's `$(find)` needs ROS's package index).

use std::path::Path;

use braco_robot::{Robot, SearchPath};

fn same_value(a: &str, b: &str) -> bool {
    let (ta, tb): (Vec<&str>, Vec<&str>) = (a.split_whitespace().collect(), b.split_whitespace().collect());
    if ta.len() != tb.len() {
        return false;
    }
    ta.iter().zip(&tb).all(|(x, y)| match (x.parse::<f64>(), y.parse::<f64>()) {
        (Ok(u), Ok(v)) => u == v || (u - v).abs() <= 1e-12 * u.abs().max(v.abs()),
        _ => x == y,
    })
}

fn compare(a: roxmltree::Node<'_, '_>, b: roxmltree::Node<'_, '_>, path: &str) -> Result<(), String> {
    let here = format!("{path}/{}", a.tag_name().name());
    if a.tag_name().name() != b.tag_name().name() {
        return Err(format!("{here}: <{}> vs <{}>", a.tag_name().name(), b.tag_name().name()));
    }
    let mut aa: Vec<_> = a.attributes().map(|x| (x.name(), x.value())).collect();
    let mut ba: Vec<_> = b.attributes().map(|x| (x.name(), x.value())).collect();
    aa.sort();
    ba.sort();
    if aa.len() != ba.len() || aa.iter().zip(&ba).any(|((n1, v1), (n2, v2))| n1 != n2 || !same_value(v1, v2)) {
        return Err(format!("{here}: attributes {aa:?} vs {ba:?}"));
    }
    let text =
        |n: roxmltree::Node<'_, '_>| n.children().filter(|c| c.is_text()).filter_map(|c| c.text()).collect::<String>().trim().to_string();
    if !same_value(&text(a), &text(b)) {
        return Err(format!("{here}: text `{}` vs `{}`", text(a), text(b)));
    }
    let (ca, cb): (Vec<_>, Vec<_>) = (a.children().filter(|c| c.is_element()).collect(), b.children().filter(|c| c.is_element()).collect());
    if ca.len() != cb.len() {
        return Err(format!("{here}: {} children vs {}", ca.len(), cb.len()));
    }
    for (x, y) in ca.into_iter().zip(cb) {
        compare(x, y, &here)?;
    }
    Ok(())
}

fn check(xacro: &Path, reference: &Path, search: &SearchPath) {
    let ours = braco_robot::expand_xacro(xacro, search, &[]).unwrap();
    let theirs = std::fs::read_to_string(reference).unwrap();
    let (a, b) = (roxmltree::Document::parse(&ours).unwrap(), roxmltree::Document::parse(&theirs).unwrap());
    if let Err(e) = compare(a.root_element(), b.root_element(), "") {
        panic!("{} differs from {}: {e}", xacro.display(), reference.display());
    }
}

#[test]
fn every_xacro_feature_expands_like_python_xacro() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/xacro");
    check(&dir.join("features.urdf.xacro"), &dir.join("features.urdf"), &SearchPath::default());
}

#[test]
fn arm_model_expands_like_python_xacro() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robots = dir.join("../descriptions");
    let search = SearchPath { folders: vec![robots.clone()] };
    check(&robots.join("arm_model/urdf/arm_model.urdf.xacro"), &dir.join("tests/xacro/arm_model.urdf"), &search);
}

#[test]
fn xacro_args_switch_conditionals() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/xacro");
    let text = braco_robot::expand_xacro(&dir.join("features.urdf.xacro"), &SearchPath::default(), &[("with_tool", "false")]).unwrap();
    let robot = Robot::from_urdf_str(&text, Path::new("features.urdf.xacro"), &dir, &SearchPath::default(), false).unwrap();
    assert!(robot.link_id("no_tool").is_some() && robot.link_id("tool").is_none());
}

#[test]
fn prismatic_and_mimic_joints_and_macro_math_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/xacro");
    let robot = Robot::from_file(&dir.join("features.urdf.xacro"), &SearchPath::default()).unwrap();
    let j2 = robot.joint("j2").unwrap();
    assert_eq!(j2.kind, braco_robot::JointKind::Prismatic);
    assert_eq!((j2.limits.lower, j2.limits.upper), (0.0, 0.1));
    let arm = &robot.links[robot.link_id("arm").unwrap()];
    let i = arm.inertial.as_ref().unwrap();
    assert!((i.inertia[(2, 2)] - 2.5 * 0.05 * 0.05 / 2.0).abs() < 1e-12);
    assert!((robot.joint("j1").unwrap().limits.upper - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let m = robot.joint("j3").unwrap().mimic.clone().unwrap();
    assert_eq!((m.joint.as_str(), m.multiplier, m.offset), ("j2", -1.0, 0.01));
    // A mimic joint is not a joint of its own in joint vectors.
    assert_eq!(robot.movable_joint_names(), ["j1", "j2"]);
}
