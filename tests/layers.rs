//! The layers of the tree point one way (README, "Layout"): no module imports one of a
//! higher layer. Read from the source text: every `crate::MODULE` a file names outside
//! its `#[cfg(test)]` part must be of its own layer or a lower one.

use std::path::{Path, PathBuf};

/// Bottom up; a module may use its own layer and those below it.
const LAYERS: &[&[&str]] = &[
    &["vec3", "rng"],
    &["mechanism", "chaos"],
    &["solve"],
    &["fem", "duffing", "reference"],
    &["study"],
    &["case"],
    &["output"],
    &["sweep", "plot"],
    &["reproduction", "map"],
    &["commands"],
    &["cli", "lib", "main"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file belongs to (`src/fem/limb.rs` → `fem`).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_str()
        .unwrap();
    first.trim_end_matches(".rs").to_string()
}

/// The modules named as `crate::NAME` in the file's code before its tests.
fn imports(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = Vec::new();
    for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
        let mut rest = line;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            out.push(name);
        }
    }
    out
}

#[test]
fn no_module_imports_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    assert!(
        files.len() > 50,
        "the source tree was found: {}",
        files.len()
    );
    let mut wrong = Vec::new();
    for file in &files {
        let module = module_of(&src, file);
        let own = layer_of(&module)
            .unwrap_or_else(|| panic!("{module} ({}) is in no layer", file.display()));
        let text = std::fs::read_to_string(file).unwrap();
        for used in imports(&text) {
            match layer_of(&used) {
                Some(layer) if layer > own => {
                    wrong.push(format!("{} uses crate::{used}", file.display()))
                }
                Some(_) => {}
                None => wrong.push(format!("{}: crate::{used} is in no layer", file.display())),
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports running up the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_check_sees_an_import_that_runs_up() {
    // What the physics must never write: the study language from the mechanism.
    let text = "use crate::study::Study;\nuse crate::vec3::V3;\n";
    let used = imports(text);
    assert_eq!(used, ["study", "vec3"]);
    assert!(layer_of("study") > layer_of("mechanism"));
    assert_eq!(
        imports("// crate::study in a comment\n#[cfg(test)]\nuse crate::study;"),
        Vec::<String>::new()
    );
}
