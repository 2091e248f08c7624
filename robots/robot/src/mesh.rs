//! Triangle meshes: reading STL, COLLADA and OBJ, closedness, and mass properties.
//!
//! Files are read by `mesh-loader` (openrr's, the reader urdf-viz uses), which applies a
//! COLLADA file's `<unit meter>` and its node transforms. `<up_axis>` is read and reported
//! but does not rotate the mesh: RViz, Gazebo and MoveIt all ignore it (RViz drops the
//! rotation Assimp adds for it, rviz PR #1689), and published descriptions are drawn
//! right only that way. A file's materials are kept per part, for the viewer.
//!
//! Mass properties use the divergence-theorem integrals of D. Eberly, "Polyhedral Mass
//! Properties (Revisited)", Geometric Tools, 2002. Written here (30 lines) rather than
//! pulling in parry, which would put a physics crate under every user of robot models;
//! `braco-sim` checks it against rapier's `MassProperties::from_trimesh`.

use std::{collections::HashMap, ops::Range, path::Path};

use nalgebra::{Matrix3, Point3, Vector3};

/// A mesh file braco cannot use, and why.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("cannot {verb}: {source}")]
    Io {
        /// `open` or `read`.
        verb: &'static str,
        /// The system's error.
        source: std::io::Error,
    },
    /// What is in it is not a mesh braco reads (with what is wrong: its format, a count, a face).
    #[error("{0}")]
    Content(String),
}

/// A triangle mesh in metres, with shared vertices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// m.
    pub vertices: Vec<Point3<f64>>,
    /// Indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// Mass, centre of mass and inertia of a solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// kg.
    pub mass: f64,
    /// m³.
    pub volume: f64,
    /// m, in the mesh frame.
    pub center_of_mass: Point3<f64>,
    /// kg·m², about the centre of mass, axes of the mesh frame.
    pub inertia: Matrix3<f64>,
}

/// The file formats braco reads meshes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MeshFormat {
    /// STL, ASCII or binary (no units: the URDF `scale` says them).
    Stl,
    /// COLLADA `.dae` (units in `<unit meter>`).
    Collada,
    /// Wavefront `.obj` (with its `.mtl` materials).
    Obj,
}

impl MeshFormat {
    /// The format a file name says: by its extension, any case.
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshFormat::Stl),
            "dae" => Some(MeshFormat::Collada),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }

    /// The format the bytes look like, when they say it clearly.
    fn sniff(bytes: &[u8]) -> Option<MeshFormat> {
        let head = &bytes[..bytes.len().min(4096)];
        let text = String::from_utf8_lossy(head);
        let start = text.trim_start_matches('\u{feff}').trim_start();
        if start.starts_with("<?xml") || start.starts_with("<COLLADA") {
            return text.contains("<COLLADA").then_some(MeshFormat::Collada);
        }
        // A binary STL is an 80-byte header, a triangle count and 50 bytes a triangle.
        if bytes.len() >= 84
            && (bytes.len() - 84).is_multiple_of(50)
            && u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize == (bytes.len() - 84) / 50
        {
            return Some(MeshFormat::Stl);
        }
        if start.starts_with("solid") {
            return Some(MeshFormat::Stl);
        }
        let obj_line = |l: &str| ["v ", "vn ", "vt ", "f ", "o ", "g ", "mtllib ", "usemtl "].iter().any(|p| l.starts_with(p));
        if text.lines().map(str::trim_start).filter(|l| !l.is_empty() && !l.starts_with('#')).take(3).any(obj_line) {
            return Some(MeshFormat::Obj);
        }
        None
    }

    /// Its usual name.
    pub fn as_str(self) -> &'static str {
        match self {
            MeshFormat::Stl => "STL",
            MeshFormat::Collada => "COLLADA",
            MeshFormat::Obj => "OBJ",
        }
    }
}

/// Triangles of a mesh that share one material.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPart {
    /// Indices into [`TriMesh::triangles`].
    pub triangles: Range<usize>,
    /// The material's diffuse RGBA in [0, 1], if the file gives one.
    pub color: Option<[f32; 4]>,
}

/// A mesh file as read: the geometry, its parts by material, and what the file said.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFile {
    /// Every part in one mesh, vertices shared where they coincide, in metres.
    pub mesh: TriMesh,
    /// The parts, in file order (one for an STL).
    pub parts: Vec<MeshPart>,
    /// The format read.
    pub format: MeshFormat,
    /// A COLLADA file's `<up_axis>` (`Z_UP`, `Y_UP`), read but not applied (see the module
    /// docs).
    pub up_axis: Option<String>,
}

impl TriMesh {
    /// Reads an STL, COLLADA or OBJ file (by its extension, checked against its content)
    /// and applies `scale` (the URDF `scale` attribute).
    pub fn read(path: &Path, scale: [f64; 3]) -> Result<MeshFile, MeshError> {
        let bytes = std::fs::read(path).map_err(|source| MeshError::Io { verb: "read", source })?;
        Self::from_bytes(&bytes, path, scale)
    }

    /// Reads a mesh from bytes; `path` gives the format (its extension) and the folder of
    /// an OBJ's `.mtl` file.
    pub fn from_bytes(bytes: &[u8], path: &Path, scale: [f64; 3]) -> Result<MeshFile, MeshError> {
        let named = MeshFormat::from_path(path);
        let looks = MeshFormat::sniff(bytes);
        let format = match (named, looks) {
            (Some(n), Some(l)) if n != l => {
                return Err(MeshError::Content(format!("it is named as {} but its content is {}", n.as_str(), l.as_str())));
            }
            (Some(n), _) => n,
            (None, Some(l)) => l,
            (None, None) => {
                return Err(MeshError::Content("braco reads STL, COLLADA (.dae) and OBJ meshes, and this is none of them".into()))
            }
        };
        if bytes.is_empty() {
            return Err(MeshError::Content("the file is empty".into()));
        }
        if format == MeshFormat::Stl && !bytes.trim_ascii_start().starts_with(b"solid") && bytes.len() >= 84 {
            // mesh-loader counts the triangles by the size (some writers leave the count
            // wrong); a file shorter than its count says was cut off.
            let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
            let held = (bytes.len() - 84) / 50;
            if held < count {
                return Err(MeshError::Content(format!("it is truncated: its header says {count} triangles, the file holds {held}")));
            }
        }
        if format == MeshFormat::Obj && std::str::from_utf8(bytes).is_err() {
            return Err(MeshError::Content("not a readable OBJ file: an OBJ is text, and this is not".into()));
        }
        // mesh-loader 0.1.13 scales a COLLADA file's vertices by its <unit meter> but not its
        // node translations (the spec scales every distance): it reads the file as if in
        // metres here, and the whole scene is scaled by the unit below.
        let (bytes, scale) = match format {
            MeshFormat::Collada => {
                let (metres, unit) = collada_unit(bytes);
                (std::borrow::Cow::Owned(metres), scale.map(|s| s * unit))
            }
            _ => (std::borrow::Cow::Borrowed(bytes), scale),
        };
        let loader = mesh_loader::Loader::default();
        let scene = match format {
            MeshFormat::Stl => loader.load_stl_from_slice(&bytes, path),
            MeshFormat::Collada => loader.load_collada_from_slice(&bytes, path),
            MeshFormat::Obj => loader.load_obj_from_slice(&bytes, path),
        }
        .map_err(|e| MeshError::Content(format!("not a readable {} file: {e}", format.as_str())))?;
        let flip = scale[0] * scale[1] * scale[2] < 0.0;
        let mut welded: HashMap<[u64; 3], u32> = HashMap::new();
        let mut mesh = TriMesh::default();
        let mut parts = Vec::with_capacity(scene.meshes.len());
        for (k, m) in scene.meshes.iter().enumerate() {
            let first = mesh.triangles.len();
            let ids: Vec<u32> = m
                .vertices
                .iter()
                .map(|v| {
                    let p = Point3::new(v[0] as f64 * scale[0], v[1] as f64 * scale[1], v[2] as f64 * scale[2]);
                    *welded.entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).or_insert_with(|| {
                        mesh.vertices.push(p);
                        (mesh.vertices.len() - 1) as u32
                    })
                })
                .collect();
            for f in &m.faces {
                let Some(t) = f.iter().map(|&i| ids.get(i as usize).copied()).collect::<Option<Vec<u32>>>() else {
                    return Err(MeshError::Content(format!(
                        "mesh `{}` has a face with a vertex index past its {} vertices",
                        m.name,
                        ids.len()
                    )));
                };
                // A mirroring scale turns the triangles inside out: keep them counter-clockwise.
                mesh.triangles.push(if flip { [t[0], t[2], t[1]] } else { [t[0], t[1], t[2]] });
            }
            let color = scene.materials.get(k).and_then(|mat| mat.color.diffuse);
            parts.push(MeshPart { triangles: first..mesh.triangles.len(), color });
        }
        if mesh.triangles.is_empty() {
            return Err(MeshError::Content(format!(
                "it has no triangles{}",
                if format == MeshFormat::Collada { " (no <geometry> with a <mesh> of triangles or polygons)" } else { "" }
            )));
        }
        parts.retain(|p| !p.triangles.is_empty());
        let up_axis = (format == MeshFormat::Collada).then(|| collada_up_axis(&bytes)).flatten();
        Ok(MeshFile { mesh, parts, format, up_axis })
    }

    /// Reads an ASCII or binary STL file and applies `scale` (the URDF `scale` attribute).
    pub fn read_stl(path: &Path, scale: [f64; 3]) -> Result<TriMesh, MeshError> {
        let bytes = std::fs::read(path).map_err(|source| MeshError::Io { verb: "open", source })?;
        Self::from_stl_bytes(&bytes, scale)
    }

    /// Reads STL from bytes.
    pub fn from_stl_bytes(bytes: &[u8], scale: [f64; 3]) -> Result<TriMesh, MeshError> {
        Self::from_bytes(bytes, Path::new("mesh.stl"), scale).map(|f| f.mesh)
    }

    /// Writes a binary STL, vertices divided by `unit` (0.001 writes millimetres).
    pub fn write_stl(&self, path: &Path, unit: f64) -> std::io::Result<()> {
        let tris: Vec<stl_io::Triangle> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                let n = (b - a).cross(&(c - a)).normalize();
                let v = |p: Point3<f64>| stl_io::Vector::new([(p.x / unit) as f32, (p.y / unit) as f32, (p.z / unit) as f32]);
                stl_io::Triangle { normal: stl_io::Vector::new([n.x as f32, n.y as f32, n.z as f32]), vertices: [v(a), v(b), v(c)] }
            })
            .collect();
        let mut file = std::fs::File::create(path)?;
        stl_io::write_stl(&mut file, tris.iter())
    }

    /// Checks that the mesh is closed and consistently oriented: every edge is shared by
    /// exactly two triangles, once in each direction. Returns what is wrong otherwise.
    pub fn check_closed(&self) -> Result<(), MeshError> {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        let open = self.open_edges();
        if open > 0 {
            return Err(MeshError::Content(format!("it is not closed: {open} edge(s) are not shared by exactly two triangles")));
        }
        let flipped = edges.values().filter(|&&s| s != 0).count();
        if flipped > 0 {
            return Err(MeshError::Content(format!("its triangles are not consistently oriented ({flipped} edge(s))")));
        }
        Ok(())
    }

    /// How many edges are not shared by exactly two triangles (0 for a closed mesh).
    pub fn open_edges(&self) -> usize {
        let mut counts: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *counts.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        counts.values().filter(|&&c| c != 2).count()
    }

    /// Mass properties of the solid the mesh bounds, at uniform `density` (kg/m³).
    /// A mesh with inward normals gives a negative volume: this flips it.
    pub fn mass_properties(&self, density: f64) -> MassProperties {
        fn sub(w0: f64, w1: f64, w2: f64) -> (f64, f64, f64, f64, f64, f64) {
            let t0 = w0 + w1;
            let f1 = t0 + w2;
            let t1 = w0 * w0;
            let t2 = t1 + w1 * t0;
            let f2 = t2 + w2 * f1;
            let f3 = w0 * t1 + w1 * t2 + w2 * f2;
            (f1, f2, f3, f2 + w0 * (f1 + w0), f2 + w1 * (f1 + w1), f2 + w2 * (f1 + w2))
        }
        let mut s = [0.0f64; 10];
        for t in &self.triangles {
            let [p0, p1, p2] = t.map(|i| self.vertices[i as usize]);
            let d = (p1 - p0).cross(&(p2 - p0));
            let (f1x, f2x, f3x, g0x, g1x, g2x) = sub(p0.x, p1.x, p2.x);
            let (_, f2y, f3y, g0y, g1y, g2y) = sub(p0.y, p1.y, p2.y);
            let (_, f2z, f3z, g0z, g1z, g2z) = sub(p0.z, p1.z, p2.z);
            s[0] += d.x * f1x;
            s[1] += d.x * f2x;
            s[2] += d.y * f2y;
            s[3] += d.z * f2z;
            s[4] += d.x * f3x;
            s[5] += d.y * f3y;
            s[6] += d.z * f3z;
            s[7] += d.x * (p0.y * g0x + p1.y * g1x + p2.y * g2x);
            s[8] += d.y * (p0.z * g0y + p1.z * g1y + p2.z * g2y);
            s[9] += d.z * (p0.x * g0z + p1.x * g1z + p2.x * g2z);
        }
        let mult =
            [1.0 / 6.0, 1.0 / 24.0, 1.0 / 24.0, 1.0 / 24.0, 1.0 / 60.0, 1.0 / 60.0, 1.0 / 60.0, 1.0 / 120.0, 1.0 / 120.0, 1.0 / 120.0];
        let sign = if s[0] < 0.0 { -1.0 } else { 1.0 };
        let s: Vec<f64> = s.iter().zip(mult).map(|(v, m)| v * m * sign).collect();
        let volume = s[0];
        let c = Vector3::new(s[1], s[2], s[3]) / volume;
        let ixx = s[5] + s[6] - volume * (c.y * c.y + c.z * c.z);
        let iyy = s[4] + s[6] - volume * (c.z * c.z + c.x * c.x);
        let izz = s[4] + s[5] - volume * (c.x * c.x + c.y * c.y);
        let ixy = -(s[7] - volume * c.x * c.y);
        let iyz = -(s[8] - volume * c.y * c.z);
        let ixz = -(s[9] - volume * c.z * c.x);
        MassProperties {
            mass: volume * density,
            volume,
            center_of_mass: Point3::from(c),
            inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz) * density,
        }
    }

    /// A closed cylinder along +z from `z = 0` to `z = length`, with `segments` sides.
    /// The built-in `arm_model`'s meshes are made by this.
    pub fn cylinder(radius: f64, length: f64, segments: u32) -> TriMesh {
        let n = segments.max(3);
        let mut vertices = Vec::with_capacity(2 * n as usize + 2);
        for k in 0..n {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            vertices.push(Point3::new(radius * a.cos(), radius * a.sin(), 0.0));
            vertices.push(Point3::new(radius * a.cos(), radius * a.sin(), length));
        }
        let bottom = vertices.len() as u32;
        vertices.push(Point3::new(0.0, 0.0, 0.0));
        vertices.push(Point3::new(0.0, 0.0, length));
        let top = bottom + 1;
        let mut triangles = Vec::with_capacity(4 * n as usize);
        for k in 0..n {
            let (b0, t0) = (2 * k, 2 * k + 1);
            let (b1, t1) = (2 * ((k + 1) % n), 2 * ((k + 1) % n) + 1);
            triangles.push([b0, b1, t1]);
            triangles.push([b0, t1, t0]);
            triangles.push([bottom, b1, b0]);
            triangles.push([top, t0, t1]);
        }
        TriMesh { vertices, triangles }
    }
}

/// A COLLADA file with its `<unit meter>` set to 1, and the unit it had (1 without one).
fn collada_unit(bytes: &[u8]) -> (Vec<u8>, f64) {
    let find = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).position(|w| w == needle);
    let value = (|| {
        let unit = find(bytes, b"<unit")?;
        let end = unit + find(&bytes[unit..], b">")?;
        let attr = unit + find(&bytes[unit..end], b"meter=")? + b"meter=".len();
        let quote = *bytes.get(attr)?;
        let len = bytes[attr + 1..end].iter().position(|&b| b == quote)?;
        Some((attr + 1..attr + 1 + len, std::str::from_utf8(&bytes[attr + 1..attr + 1 + len]).ok()?.trim().parse::<f64>().ok()?))
    })();
    match value {
        Some((range, unit)) if unit > 0.0 && unit.is_finite() => {
            let mut out = bytes.to_vec();
            out.splice(range, *b"1");
            (out, unit)
        }
        _ => (bytes.to_vec(), 1.0),
    }
}

/// The `<up_axis>` of a COLLADA file (in its `<asset>`, at the top).
fn collada_up_axis(bytes: &[u8]) -> Option<String> {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(1 << 16)]);
    let start = head.find("<up_axis>")? + "<up_axis>".len();
    let end = head[start..].find('<')?;
    Some(head[start..start + end].trim().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> TriMesh {
        let v = |x, y, z| Point3::new(x, y, z);
        TriMesh {
            vertices: vec![
                v(0., 0., 0.),
                v(1., 0., 0.),
                v(1., 1., 0.),
                v(0., 1., 0.),
                v(0., 0., 1.),
                v(1., 0., 1.),
                v(1., 1., 1.),
                v(0., 1., 1.),
            ],
            triangles: vec![
                [0, 2, 1],
                [0, 3, 2],
                [4, 5, 6],
                [4, 6, 7],
                [0, 1, 5],
                [0, 5, 4],
                [1, 2, 6],
                [1, 6, 5],
                [2, 3, 7],
                [2, 7, 6],
                [3, 0, 4],
                [3, 4, 7],
            ],
        }
    }

    #[test]
    fn unit_cube_of_water_weighs_a_tonne_with_the_textbook_inertia() {
        let m = cube().mass_properties(1000.0);
        assert!((m.mass - 1000.0).abs() < 1e-9);
        assert!((m.center_of_mass - Point3::new(0.5, 0.5, 0.5)).norm() < 1e-12);
        // I = m (a² + a²) / 12 = 166.67 kg·m² (solid cube).
        assert!((m.inertia[(0, 0)] - 1000.0 / 6.0).abs() < 1e-9);
        assert!(m.inertia[(0, 1)].abs() < 1e-9);
        cube().check_closed().unwrap();
    }

    #[test]
    fn a_cylinder_mesh_approaches_the_closed_form() {
        let (r, h, rho) = (0.35, 0.4, 1024.0);
        let m = TriMesh::cylinder(r, h, 256).mass_properties(rho);
        let mass = rho * std::f64::consts::PI * r * r * h;
        assert!((m.mass / mass - 1.0).abs() < 1e-3, "{} vs {mass}", m.mass);
        let izz = mass * r * r / 2.0;
        let ixx = mass * (3.0 * r * r + h * h) / 12.0;
        assert!((m.inertia[(2, 2)] / izz - 1.0).abs() < 2e-3);
        assert!((m.inertia[(0, 0)] / ixx - 1.0).abs() < 2e-3);
        assert!((m.center_of_mass.z - h / 2.0).abs() < 1e-12);
    }

    #[test]
    fn an_open_mesh_is_reported() {
        let mut c = cube();
        c.triangles.pop();
        assert!(c.check_closed().unwrap_err().to_string().contains("not closed"));
    }

    #[test]
    fn mass_scales_with_the_cube_of_the_mesh_scale() {
        let dir = std::env::temp_dir().join(format!("braco-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("cube_mm.stl");
        // Written in millimetres, read back with scale 0.001 ... and 0.002.
        cube().write_stl(&path, 0.001).unwrap();
        let one = TriMesh::read_stl(&path, [0.001; 3]).unwrap().mass_properties(1000.0);
        let two = TriMesh::read_stl(&path, [0.002; 3]).unwrap().mass_properties(1000.0);
        assert!((one.mass - 1000.0).abs() < 1e-6);
        assert!((two.mass / one.mass - 8.0).abs() < 1e-9);
        assert!((two.inertia[(0, 0)] / one.inertia[(0, 0)] - 32.0).abs() < 1e-9);
        std::fs::remove_dir_all(dir).ok();
    }
}
