//! Loading a description with several MB of COLLADA: braco's whole load (xacro, URDF, every
//! mesh read, welded, checked closed) against mesh-loader parsing the same files alone, in
//! the same run. The ratio is braco's own cost on top of the parser.
//!
//!     cargo bench -p braco-robot --bench load_meshes
//!
//! The description is made here: three links whose visuals are COLLADA spheres of 90,000
//! triangles each (about 3 MB of text apiece, 9 MB in all), one also its link's collision.

use std::{fmt::Write as _, hint::black_box, path::Path};

use braco_robot::{Robot, SearchPath};
use criterion::{criterion_group, criterion_main, Criterion};

/// A UV sphere as COLLADA text: `rings` × `segments` quads, split into triangles.
fn sphere_dae(radius: f64, rings: usize, segments: usize) -> String {
    let mut pos = String::new();
    let mut n = 0;
    for i in 0..=rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            let _ =
                write!(pos, "{:.6} {:.6} {:.6} ", radius * theta.sin() * phi.cos(), radius * theta.sin() * phi.sin(), radius * theta.cos());
            n += 1;
        }
    }
    let at = |i: usize, j: usize| i * segments + j % segments;
    let mut idx = String::new();
    let mut tris = 0;
    for i in 0..rings {
        for j in 0..segments {
            let _ = write!(idx, "{} {} {} {} {} {} ", at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1));
            tris += 2;
        }
    }
    format!(
        r##"<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="0.001"/><up_axis>Z_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="{}">{pos}</float_array><technique_common><accessor source="#pa" count="{n}" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="{tris}"><input semantic="VERTEX" source="#v" offset="0"/><p>{idx}</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene></COLLADA>"##,
        3 * n
    )
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join("braco-bench-meshes");
    std::fs::create_dir_all(&dir).unwrap();
    let mut urdf = String::from(r#"<robot name="spheres"><link name="l0"/>"#);
    let mut files = Vec::new();
    for k in 1..=3 {
        let file = dir.join(format!("sphere{k}.dae"));
        std::fs::write(&file, sphere_dae(50.0 * k as f64, 150, 300)).unwrap();
        let collision =
            if k == 1 { format!(r#"<collision><geometry><mesh filename="sphere{k}.dae"/></geometry></collision>"#) } else { String::new() };
        let _ = write!(
            urdf,
            r#"<link name="l{k}"><visual><geometry><mesh filename="sphere{k}.dae"/></geometry></visual>{collision}
  <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j{k}" type="revolute"><parent link="l{}"/><child link="l{k}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            k - 1
        );
        files.push(file);
    }
    urdf.push_str("</robot>");
    let path = dir.join("spheres.urdf");
    std::fs::write(&path, urdf).unwrap();
    let mb: u64 = files.iter().map(|f| std::fs::metadata(f).unwrap().len()).sum();
    eprintln!("{} COLLADA files, {:.1} MB", files.len(), mb as f64 / 1e6);

    let mut g = c.benchmark_group("load_meshes");
    g.sample_size(10);
    g.bench_function("braco Robot::from_file, 3 links", |b| b.iter(|| black_box(Robot::from_file(&path, &SearchPath::default()).unwrap())));
    g.bench_function("mesh-loader alone, the same 3 files", |b| {
        b.iter(|| {
            for f in &files {
                black_box(mesh_loader::Loader::default().load(Path::new(f)).unwrap());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
