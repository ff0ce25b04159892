//! The structure of the workspace (docs/architecture.md): the crates are layers (the
//! library `milank`, then `milank-report`, then the command `milank-cli` and the Python
//! bindings), each crate depends only on the crates below it and on its allowed list of
//! external crates; inside each crate every module imports only modules of its own layer or
//! below, the files import each other without cycles, the orbit models never see the case
//! reader, and one file dispatches on the orbit model.
//!
//! The oracle is the source text itself: `crate::` paths and `super::` imports are read from
//! every file under each crate's `src/` and resolved to files, and each crate's Cargo.toml
//! is read for its dependencies, with no help from the library.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A crate of the workspace: where its sources are, its module layers (lowest first; a
/// top-level module may use modules of its layer or below), the workspace crates it may
/// use, and the external crates its `[dependencies]` may name.
struct Krate {
    name: &'static str,
    package: &'static str,
    dir: &'static str,
    layers: &'static [&'static [&'static str]],
    uses: &'static [&'static str],
    dependencies: &'static [&'static str],
}

/// The crates, lowest layer first.
const CRATES: &[Krate] = &[
    Krate {
        name: "milank",
        package: "milank",
        dir: "crates/milank",
        layers: &[
            &[
                "constants",
                "elements",
                "error",
                "warning",
                "interrupt",
                "grid",
                "memory",
                "sampling",
            ],
            &["system"],
            &["integrate"],
            &["orbit", "spin", "nbody", "tides"],
            &["simulate"],
            &["analysis"],
            &["io"],
            &["case"],
        ],
        uses: &[],
        // No command line, no terminal, no renderer, no fonts.
        dependencies: &[
            "nalgebra",
            "rayon",
            "csv",
            "rustfft",
            "serde",
            "serde_json",
            "toml",
            "sha2",
            "ryu",
        ],
    },
    Krate {
        name: "milank_report",
        package: "milank-report",
        dir: "crates/milank-report",
        layers: &[
            &["font", "svg", "ticks"],
            &["raster", "plot"],
            &["panels"],
            &["compare", "insolation", "map", "run", "sweep", "sample"],
        ],
        uses: &["milank"],
        dependencies: &[
            "milank",
            "serde_json",
            "csv",
            "resvg",
            "ttf-parser",
            "base64",
            // A run's body figures drawn in parallel (run.rs).
            "rayon",
        ],
    },
    Krate {
        name: "milank_cli",
        package: "milank-cli",
        dir: ".",
        layers: &[&["progress", "signals"], &["app"]],
        uses: &["milank", "milank_report"],
        dependencies: &[
            "milank",
            "milank-report",
            "clap",
            "indicatif",
            "ctrlc",
            "serde_json",
            "toml",
            "rayon",
            "csv",
        ],
    },
    Krate {
        name: "_milank",
        package: "milank-python",
        dir: "python",
        layers: &[],
        uses: &["milank", "milank_report"],
        dependencies: &[
            "milank",
            "milank-report",
            "pyo3",
            "numpy",
            "serde_json",
            "toml",
        ],
    },
];

/// Workspace crate names as code spells them.
const WORKSPACE: [&str; 4] = ["milank", "milank_report", "milank_cli", "_milank"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn krate(name: &str) -> &'static Krate {
    CRATES.iter().find(|k| k.name == name).unwrap()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Module path of a file: `src/orbit/ll2.rs` -> ["orbit", "ll2"], `src/case/mod.rs` ->
/// ["case"].
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts
        .last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        parts.pop();
    }
    parts
}

/// The code of a file without comments (line comments and doc comments), so that paths in
/// documentation do not count as imports.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `crate::a::b::...` path in the code, as segments.
fn crate_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let tail = &rest[i + 7..];
        let end = tail
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(tail.len());
        let segs: Vec<String> = tail[..end]
            .split("::")
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        if !segs.is_empty() {
            out.push(segs);
        }
        rest = &tail[end..];
    }
    out
}

/// `use super::x` / `super::x::` references, as the sibling module names.
fn super_refs(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("super::") {
        let tail = &rest[i + 7..];
        let end = tail
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(tail.len());
        if end > 0 {
            out.push(tail[..end].to_string());
        }
        rest = &tail[end..];
    }
    out
}

fn layer_of(k: &Krate, top: &str) -> usize {
    k.layers
        .iter()
        .position(|l| l.contains(&top))
        .unwrap_or_else(|| {
            panic!(
                "module `{top}` of {} is in no layer of tests/architecture.rs",
                k.name
            )
        })
}

struct Tree {
    /// module path -> file
    files: BTreeMap<Vec<String>, PathBuf>,
}

impl Tree {
    fn load(k: &Krate) -> Tree {
        let src = root().join(k.dir).join("src");
        let mut v = Vec::new();
        rust_files(&src, &mut v);
        let files = v
            .into_iter()
            .filter(|p| !p.ends_with("main.rs"))
            .map(|p| (module_of(&src, &p), p))
            .collect();
        Tree { files }
    }

    /// The longest module prefix of `segs` that is a file.
    fn resolve(&self, segs: &[String]) -> Option<Vec<String>> {
        (1..=segs.len())
            .rev()
            .map(|n| segs[..n].to_vec())
            .find(|m| self.files.contains_key(m))
    }
}

#[test]
fn no_module_imports_a_layer_above_it() {
    let mut violations = Vec::new();
    for k in CRATES.iter().filter(|k| !k.layers.is_empty()) {
        let tree = Tree::load(k);
        for (module, file) in &tree.files {
            let Some(own) = module.first() else { continue };
            let text = code(&std::fs::read_to_string(file).unwrap());
            let mut paths = crate_paths(&text);
            // In a top-level leaf file, `super::x` is `crate::x`.
            if module.len() == 1 && !file.ends_with("mod.rs") {
                paths.extend(super_refs(&text).into_iter().map(|s| vec![s]));
            }
            for p in paths {
                let target = &p[0];
                if target == own || !k.layers.iter().any(|l| l.contains(&target.as_str())) {
                    continue;
                }
                if layer_of(k, target) > layer_of(k, own) {
                    violations.push(format!("{} uses crate::{}", file.display(), p.join("::")));
                }
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

/// The workspace crates a file's code names (`milank_report::`, `use milank::`).
fn workspace_crates_named(code: &str) -> BTreeSet<&'static str> {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = BTreeSet::new();
    for name in WORKSPACE {
        let mut rest = code;
        while let Some(i) = rest.find(name) {
            let before = rest[..i].chars().next_back();
            let after = &rest[i + name.len()..];
            if !before.is_some_and(ident) && after.starts_with("::") {
                out.insert(name);
            }
            rest = &rest[i + name.len()..];
        }
    }
    out
}

#[test]
fn crates_use_only_the_crates_below_them() {
    let mut violations = Vec::new();
    for k in CRATES {
        let mut files = Vec::new();
        rust_files(&root().join(k.dir).join("src"), &mut files);
        for f in files {
            let text = code(&std::fs::read_to_string(&f).unwrap());
            for used in workspace_crates_named(&text) {
                if used != k.name && !k.uses.contains(&used) {
                    violations.push(format!("{} ({}) uses {used}", f.display(), k.name));
                }
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

/// The crate names of a Cargo.toml's `[dependencies]` table.
fn dependencies(manifest: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let mut out = Vec::new();
    let mut inside = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[dependencies]";
            continue;
        }
        if !inside || line.is_empty() || line.starts_with('#') {
            continue;
        }
        let key = line.split(['=', '.']).next().unwrap().trim();
        out.push(key.to_string());
    }
    out
}

#[test]
fn each_crate_has_only_its_allowed_dependencies() {
    let mut violations = Vec::new();
    for k in CRATES {
        let manifest = root().join(k.dir).join("Cargo.toml");
        let deps = dependencies(&manifest);
        assert!(
            !deps.is_empty(),
            "no [dependencies] read from {}",
            manifest.display()
        );
        for d in deps {
            if !k.dependencies.contains(&d.as_str()) {
                violations.push(format!(
                    "{}: {d} is not an allowed dependency",
                    manifest.display()
                ));
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
    // The library's list holds no command line, terminal, signal or figure crate.
    for forbidden in ["clap", "indicatif", "ctrlc", "resvg", "ttf-parser", "pyo3"] {
        assert!(
            !krate("milank").dependencies.contains(&forbidden),
            "{forbidden}"
        );
    }
}

#[test]
fn files_import_each_other_without_cycles() {
    for k in CRATES {
        files_of_one_crate_without_cycles(&Tree::load(k));
    }
}

fn files_of_one_crate_without_cycles(tree: &Tree) {
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, file) in &tree.files {
        let text = code(&std::fs::read_to_string(file).unwrap());
        let mut deps = BTreeSet::new();
        for p in crate_paths(&text) {
            if let Some(m) = tree.resolve(&p) {
                deps.insert(m);
            }
        }
        let is_mod_file = file.ends_with("mod.rs");
        for s in super_refs(&text) {
            // `super::` of a mod.rs is its parent module; of a leaf file, its own module.
            let mut parent = module.clone();
            parent.pop();
            if is_mod_file {
                parent.pop();
            }
            let mut m = parent.clone();
            m.push(s);
            if let Some(r) = tree.resolve(&m) {
                deps.insert(r);
            } else if tree.files.contains_key(&parent) {
                deps.insert(parent);
            }
        }
        // A module's own mod.rs (re-exports of its children) is not an import cycle.
        deps.retain(|d| d != module && !(d.len() < module.len() && module.starts_with(d)));
        edges.insert(module.clone(), deps);
    }
    // Depth-first search for a cycle.
    fn visit(
        n: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        match state.get(n) {
            Some(2) => return None,
            Some(1) => {
                let i = stack.iter().position(|x| x == n).unwrap();
                return Some(stack[i..].to_vec());
            }
            _ => {}
        }
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for d in edges.get(n).into_iter().flatten() {
            if d.len() < n.len() && n.starts_with(d) {
                continue;
            }
            if let Some(c) = visit(d, edges, state, stack) {
                return Some(c);
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in edges.keys() {
        let mut stack = Vec::new();
        if let Some(c) = visit(n, &edges, &mut state, &mut stack) {
            let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
            panic!("import cycle between files: {}", names.join(" -> "));
        }
    }
}

#[test]
fn orbit_spin_and_nbody_models_do_not_see_the_case_reader() {
    let tree = Tree::load(krate("milank"));
    for (module, file) in &tree.files {
        if !matches!(
            module.first().map(String::as_str),
            Some("orbit" | "spin" | "nbody" | "integrate" | "system" | "simulate" | "analysis")
        ) {
            continue;
        }
        let text = code(&std::fs::read_to_string(file).unwrap());
        for p in crate_paths(&text) {
            assert!(
                !matches!(p[0].as_str(), "case" | "io"),
                "{} uses crate::{}",
                file.display(),
                p.join("::")
            );
        }
    }
}

#[test]
fn one_file_dispatches_on_the_orbit_model() {
    // Matching on the model's variants (`Model::Ll2 =>` etc. as match arms) to compute
    // orbits happens in the orbit source alone. Three other files match on the model only to
    // look up per-model data, which is not a dispatch: its name (settings.rs), its line
    // style in figures (milank-report's panels.rs) and its `[compare.ll2]` / `[compare.rd4]` tolerances
    // (tolerances.rs). Any other file that matches on the model fails this test.
    let mut matching = Vec::new();
    for file in CRATES
        .iter()
        .flat_map(|k| Tree::load(k).files.into_values())
    {
        let text = code(&std::fs::read_to_string(&file).unwrap());
        let arms = ["Model::Ll2 =>", "Model::Rd4 =>", "Model::Nbody =>"]
            .iter()
            .filter(|a| text.contains(*a))
            .count();
        if arms >= 2 {
            matching.push(file.strip_prefix(root()).unwrap().display().to_string());
        }
    }
    matching.sort();
    assert_eq!(
        matching,
        [
            "crates/milank-report/src/panels.rs",
            "crates/milank/src/analysis/compare/tolerances.rs",
            "crates/milank/src/simulate/settings.rs",
            "crates/milank/src/simulate/source.rs"
        ],
        "files matching on the orbit model"
    );
    let source = code(
        &std::fs::read_to_string(root().join("crates/milank/src/simulate/source.rs")).unwrap(),
    );
    assert!(source.contains("LaplaceLagrange::from_system") && source.contains("NbodyRun::run"));
}

/// The row of `package` in docs/architecture.md's crate table, as its cells.
fn doc_row(doc: &str, package: &str) -> Vec<String> {
    let start = format!("| `{package}` |");
    let line = doc
        .lines()
        .find(|l| l.starts_with(&start))
        .unwrap_or_else(|| panic!("docs/architecture.md has no row for {package}"));
    line.trim_matches('|')
        .split(" | ")
        .map(|c| c.trim().to_string())
        .collect()
}

#[test]
fn the_architecture_doc_names_each_crate_its_dependencies_and_every_command() {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    for k in CRATES {
        let row = doc_row(&doc, k.package);
        let documented: BTreeSet<&str> = row.last().unwrap().split(", ").collect();
        let allowed: BTreeSet<&str> = k.dependencies.iter().copied().collect();
        assert_eq!(
            documented, allowed,
            "docs/architecture.md, {}: dependencies",
            k.package
        );
        assert_eq!(
            row[1],
            format!("`{}`", k.dir).replace("`.`", "`.` (`src/`)")
        );
    }
    // The commands: one file each under src/app/ (besides mod.rs and the shared spelled.rs
    // and sampled.rs).
    let mut files: BTreeSet<String> = BTreeSet::new();
    for e in std::fs::read_dir(root().join("src/app")).unwrap() {
        let p = e.unwrap().path();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        if !["mod", "spelled", "sampled"].contains(&stem.as_str()) {
            files.insert(stem);
        }
    }
    let cli = doc_row(&doc, "milank-cli").join(" | ");
    let list = cli
        .split("one file per command (")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .expect("the command list of milank-cli's row");
    let documented: BTreeSet<String> = list
        .split(", ")
        .map(|c| c.trim_matches('`').to_string())
        .collect();
    assert_eq!(
        documented, files,
        "docs/architecture.md's command list vs src/app/"
    );
}
