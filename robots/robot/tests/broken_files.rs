//! A corpus of broken robot files, each with the error it must give: the file's
//! `<!-- expect: ... -->` comment (a part of the message, with the line where one applies).

use braco_robot::{Robot, SearchPath};

#[test]
fn every_broken_file_gives_its_expected_error() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !(name.ends_with(".urdf") || name.ends_with(".xacro")) {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .split("<!-- expect: ")
            .nth(1)
            .and_then(|s| s.split(" -->").next())
            .unwrap_or_else(|| panic!("{name} has no expect comment"));
        let err = match Robot::from_file(&path, &SearchPath::default()).and_then(Robot::strict) {
            Ok(_) => panic!("{name} loaded, but should fail with: {expect}"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(expect), "{name}:\n  expected: {expect}\n  got: {err}");
        assert!(err.contains(&name), "{name}: the error must name the file: {err}");
        checked += 1;
    }
    assert!(checked >= 14, "only {checked} broken files found");
}

#[test]
fn a_missing_visual_mesh_is_a_warning_and_a_box_in_its_place() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken/missing_mesh.urdf");
    let robot = Robot::from_file(&path, &SearchPath::default()).expect("a missing visual mesh must not stop loading");
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    let w = robot.warnings[0].to_string();
    assert!(w.contains("meshes/nowhere.stl") && w.contains("box is drawn in its place"), "{w}");
    assert!(matches!(robot.links[0].visuals[0].geometry, braco_robot::Geometry::Box { .. }));
}
