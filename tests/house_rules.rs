//! The house rules that a reader of braco relies on, checked over the workspace's sources:
//! keys are declared once in `braco-msgs`, no two source files import each other (directly or
//! in a loop), and ARCHITECTURE.md's crate table is the workspace's.

use std::{
    collections::{BTreeMap, BTreeSet},
    path::{Path, PathBuf},
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, skipping build output and the student's Rust template
/// (a file that is copied out, not compiled here).
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            if !matches!(name, "target" | ".git" | ".venv" | "templates" | "node_modules") {
                rust_files(&p, out);
            }
        } else if name.ends_with(".rs") {
            out.push(p);
        }
    }
}

/// The code of a file that ships (before its `#[cfg(test)]` module), without comments.
fn shipped_code(path: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .enumerate()
        .take_while(|(_, l)| !l.trim_start().starts_with("#[cfg(test)]"))
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

/// Whether a string literal puts a key together by hand: a placeholder followed by `/` and a
/// key's chunk (`"{ns}/joint_states"`, `"{}/fk/goal"`, `"{ns}/**"`), or a namespace-like
/// placeholder followed by `/` (`"{ns}/{rest}"`). A ROS node name (`"/{ns}/{name}"`) is not a
/// key.
fn formats_a_key(line: &str) -> Option<String> {
    const CHUNKS: &[&str] = &[
        "**",
        "*",
        "goal",
        "result",
        "command",
        "joint_states",
        "estop",
        "state",
        "params",
        "solve",
        "compute",
        "scene",
        "plan",
        "tf",
        "clock",
        "rosout",
        "ee_pose",
        "hardware",
        "step_response",
        "sim",
        "fk",
        "ik",
        "_braco",
        "shared",
        "teacher",
    ];
    const NAMESPACES: &[&str] = &["{LAB}/", "{ns}/", "{namespace}/", "{prefix}/", "{first}/"];
    let mut rest = line;
    while let Some(open) = rest.find('"') {
        let after = &rest[open + 1..];
        let Some(close) = after.find('"') else { break };
        let literal = &after[..close];
        rest = &after[close + 1..];
        for (i, _) in literal.match_indices("}/") {
            let tail = &literal[i + 2..];
            let chunk = tail.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '*')).next().unwrap_or("");
            if CHUNKS.contains(&chunk) {
                return Some(literal.to_string());
            }
        }
        for ns in NAMESPACES {
            if let Some(i) = literal.find(ns) {
                if !literal[..i].ends_with('/') {
                    return Some(literal.to_string());
                }
            }
        }
    }
    None
}

#[test]
fn no_key_is_formatted_outside_the_msgs_crate() {
    let root = root();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut found = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&root).unwrap_or(f).to_string_lossy().replace('\\', "/");
        // The wire contract's own crate, and code that is not shipped.
        if rel.starts_with("msgs/src/") || rel.contains("/tests/") || rel.starts_with("tests/") || rel.contains("/benches/") {
            continue;
        }
        for (n, line) in shipped_code(f) {
            if let Some(literal) = formats_a_key(&line) {
                found.push(format!("{rel}:{n}: \"{literal}\""));
            }
        }
    }
    assert!(
        found.is_empty(),
        "keys put together by hand (declare them in braco-msgs: a Topic or Service, resolved with .key(&namespace)):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_key_check_sees_a_formatted_key() {
    assert!(formats_a_key(r#"let k = format!("{ns}/joint_states");"#).is_some());
    assert!(formats_a_key(r#"let k = format!("{}/{kind}/goal", ns);"#).is_some());
    assert!(formats_a_key(r#"let k = format!("{LAB}/shared/**");"#).is_some());
    assert!(formats_a_key(r#"let k = format!("{ns}/**");"#).is_some());
    assert!(formats_a_key(r#"say!("started node /{ns}/{name}");"#).is_none());
    assert!(formats_a_key(r#"format!("{scheme}/{host}:{port}")"#).is_none());
}

/// The crate's modules (file → module path) and which other module files each one names.
fn module_imports(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut modules = BTreeMap::new();
    for f in &files {
        let rel = f.strip_prefix(src).unwrap_or(f).with_extension("");
        let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
        if parts.last().is_some_and(|p| p == "mod") {
            parts.pop();
        }
        if parts == ["lib"] || parts == ["main"] || parts.first().is_some_and(|p| p == "bin") {
            continue;
        }
        modules.insert(parts.join("::"), f.clone());
    }
    let mut edges = BTreeMap::new();
    for (module, file) in &modules {
        let code: String = shipped_code(file).into_iter().map(|(_, l)| l + "\n").collect();
        let parent = module.rsplit_once("::").map(|(p, _)| p.to_string());
        let mut to = BTreeSet::new();
        for (root, base) in [("crate::", None), ("super::", parent.clone())] {
            if root == "super::" && base.is_none() {
                // `super` of a top module is the crate root, whose items are re-exports.
                continue;
            }
            for (i, _) in code.match_indices(root) {
                if i > 0 && code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let tail = &code[i + root.len()..];
                let names: Vec<&str> = if let Some(group) = tail.strip_prefix('{') {
                    group.split('}').next().unwrap_or("").split(',').map(|n| n.trim().split("::").next().unwrap_or("").trim()).collect()
                } else {
                    vec![tail.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap_or("")]
                };
                for n in names {
                    let target = match &base {
                        Some(b) if root == "super::" => format!("{b}::{n}"),
                        _ => n.to_string(),
                    };
                    if modules.contains_key(&target) && &target != module {
                        to.insert(target);
                    }
                }
            }
        }
        edges.insert(module.clone(), to);
    }
    edges
}

#[test]
fn no_two_source_files_import_each_other_directly_or_in_a_loop() {
    let root = root();
    let mut crates = Vec::new();
    let mut manifests = Vec::new();
    rust_files(&root, &mut manifests);
    for m in std::iter::once(root.clone()).chain(manifests.iter().filter_map(|f| {
        let dir = f.parent()?;
        (dir.file_name()? == "src" && dir.parent()?.join("Cargo.toml").exists()).then(|| dir.parent().unwrap().to_path_buf())
    })) {
        if !crates.contains(&m) {
            crates.push(m);
        }
    }
    let mut loops = Vec::new();
    for c in &crates {
        let edges = module_imports(&c.join("src"));
        for start in edges.keys() {
            // Depth-first from `start`: does any path come back to it?
            let mut stack = vec![(start.clone(), vec![start.clone()])];
            let mut seen = BTreeSet::new();
            while let Some((at, path)) = stack.pop() {
                for next in edges.get(&at).into_iter().flatten() {
                    if next == start {
                        let folder = c.strip_prefix(&root).ok().filter(|f| !f.as_os_str().is_empty()).unwrap_or(Path::new("."));
                        loops.push(format!("{}/src: {} -> {start}", folder.display(), path.join(" -> ")));
                    } else if seen.insert(next.clone()) {
                        let mut p = path.clone();
                        p.push(next.clone());
                        stack.push((next.clone(), p));
                    }
                }
            }
        }
    }
    loops.sort();
    loops.dedup();
    assert!(loops.is_empty(), "source files that import each other (move what both need into a third):\n{}", loops.join("\n"));
}

#[test]
fn the_architecture_crate_table_is_the_workspace() {
    let output = std::process::Command::new(env!("CARGO"))
        .args(["metadata", "--no-deps", "--format-version", "1", "--offline"])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(output.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&output.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON");
    let mut workspace = BTreeMap::new();
    let root_dir = root();
    for p in meta["packages"].as_array().into_iter().flatten() {
        let name = p["name"].as_str().unwrap_or_default().to_string();
        let manifest = PathBuf::from(p["manifest_path"].as_str().unwrap_or_default());
        let dir =
            manifest.parent().and_then(|d| d.strip_prefix(&root_dir).ok()).map(|d| d.to_string_lossy().into_owned()).unwrap_or_default();
        workspace.insert(name, if dir.is_empty() { "/".to_string() } else { format!("{dir}/") });
    }
    let doc = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let mut table = BTreeMap::new();
    let mut in_table = false;
    for line in doc.lines() {
        if line.starts_with("| crate | folder |") {
            in_table = true;
            continue;
        }
        if in_table {
            if !line.starts_with('|') {
                break;
            }
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            if cells.len() > 2 && cells[1].starts_with('`') {
                let name = cells[1].trim_matches('`').to_string();
                let folder = cells[2].split('`').nth(1).unwrap_or("").to_string();
                table.insert(name, folder);
            }
        }
    }
    assert_eq!(table, workspace, "ARCHITECTURE.md's crate table (left) against `cargo metadata` (right)");
    for (name, folder) in &workspace {
        let last = folder.trim_end_matches('/').rsplit('/').next().unwrap_or("");
        if folder != "/" {
            assert_eq!(format!("braco-{last}"), *name, "crate `{name}` lives in `{folder}`: a folder is named after its crate");
        }
    }
}
