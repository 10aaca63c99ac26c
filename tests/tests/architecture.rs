//! The house plan's arrows are the manifests' arrows: `docs/architecture.md` lists, in its
//! dependency table, which of our crates each workspace member depends on (`[dependencies]`),
//! and this test compares that table with every member's `Cargo.toml`. Adding an arrow to a
//! manifest without writing it into the document (or the reverse) fails here, naming the crate
//! and the arrow. It also checks that the arrows have no cycle and that the leaves the document
//! promises (`geometry`, `stochgeo`, `dynamics`, `output`) stay leaves.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The workspace root (this crate lives in `tests/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate sits in the workspace root")
        .to_path_buf()
}

/// Our crates: (short name used in the document, manifest path relative to the root).
fn members() -> Vec<(String, PathBuf)> {
    let text = std::fs::read_to_string(root().join("Cargo.toml")).expect("root manifest");
    let manifest: toml::Table = text.parse().expect("root manifest parses");
    let members = manifest["workspace"]["members"]
        .as_array()
        .expect("workspace.members is an array");
    members
        .iter()
        .map(|m| {
            let dir = m.as_str().expect("member is a path");
            let short = Path::new(dir)
                .file_name()
                .and_then(|n| n.to_str())
                .expect("member folder name")
                .to_string();
            (short, root().join(dir).join("Cargo.toml"))
        })
        .collect()
}

/// The package name of a manifest.
fn package_name(manifest: &toml::Table) -> String {
    manifest["package"]["name"]
        .as_str()
        .expect("package.name")
        .to_string()
}

/// The arrows of the manifests: member short name → short names of the members it depends on
/// in `[dependencies]` (matched by package name, whatever the dependency's local alias).
fn manifest_arrows() -> BTreeMap<String, BTreeSet<String>> {
    let members = members();
    let parsed: Vec<(String, toml::Table)> = members
        .iter()
        .map(|(short, path)| {
            let text =
                std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            (short.clone(), text.parse().expect("member manifest parses"))
        })
        .collect();
    // Package name → short name, and the root's [workspace.dependencies] alias → package name.
    let by_package: BTreeMap<String, String> = parsed
        .iter()
        .map(|(short, m)| (package_name(m), short.clone()))
        .collect();
    let root_text = std::fs::read_to_string(root().join("Cargo.toml")).expect("root manifest");
    let root_manifest: toml::Table = root_text.parse().expect("root manifest parses");
    let workspace_deps = root_manifest["workspace"]["dependencies"]
        .as_table()
        .expect("workspace.dependencies");
    let package_of = |alias: &str, spec: &toml::Value| -> String {
        let table = spec.as_table();
        if let Some(p) = table
            .and_then(|t| t.get("package"))
            .and_then(|p| p.as_str())
        {
            return p.to_string();
        }
        if table
            .and_then(|t| t.get("workspace"))
            .and_then(toml::Value::as_bool)
            == Some(true)
            && let Some(ws) = workspace_deps.get(alias)
            && let Some(p) = ws
                .as_table()
                .and_then(|t| t.get("package"))
                .and_then(|p| p.as_str())
        {
            return p.to_string();
        }
        alias.to_string()
    };
    parsed
        .iter()
        .map(|(short, m)| {
            let deps = m
                .get("dependencies")
                .and_then(toml::Value::as_table)
                .map(|t| {
                    t.iter()
                        .filter_map(|(alias, spec)| {
                            by_package.get(&package_of(alias, spec)).cloned()
                        })
                        .collect()
                })
                .unwrap_or_default();
            (short.clone(), deps)
        })
        .collect()
}

/// The dependency table of `docs/architecture.md`: the rows of the markdown table that follows
/// the heading "Dependency table", `| crate | depends on |`, names separated by commas, `—`
/// for none.
fn documented_arrows() -> BTreeMap<String, BTreeSet<String>> {
    let path = root().join("docs/architecture.md");
    let text = std::fs::read_to_string(&path).expect("docs/architecture.md");
    let start = text
        .find("Dependency table")
        .expect("docs/architecture.md has a 'Dependency table' section");
    let mut out = BTreeMap::new();
    for line in text[start..].lines().skip(1) {
        let line = line.trim();
        if out.is_empty() && !line.starts_with('|') {
            continue;
        }
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells.len() < 2 || cells[0] == "crate" || cells[0].starts_with("---") {
            continue;
        }
        let name = cells[0].trim_matches('`').to_string();
        let deps = cells[1]
            .split(',')
            .map(|d| d.trim().trim_matches('`').to_string())
            .filter(|d| !d.is_empty() && d != "—" && d != "-")
            .collect();
        out.insert(name, deps);
    }
    out
}

/// What disagrees between the manifests' arrows and the document's, one line per problem.
fn problems(
    manifests: &BTreeMap<String, BTreeSet<String>>,
    documented: &BTreeMap<String, BTreeSet<String>>,
) -> Vec<String> {
    let mut problems = Vec::new();
    for (krate, deps) in manifests {
        match documented.get(krate) {
            None => problems.push(format!(
                "crate `{krate}` is a workspace member but has no row in the table"
            )),
            Some(doc) => {
                for d in deps.difference(doc) {
                    problems.push(format!(
                        "`{krate} → {d}` is in {krate}'s Cargo.toml but not in the table"
                    ));
                }
                for d in doc.difference(deps) {
                    problems.push(format!(
                        "`{krate} → {d}` is in the table but not in {krate}'s Cargo.toml"
                    ));
                }
            }
        }
    }
    for krate in documented.keys() {
        if !manifests.contains_key(krate) {
            problems.push(format!(
                "the table lists `{krate}`, which is not a workspace member"
            ));
        }
    }
    problems
}

#[test]
fn the_documented_arrows_are_the_manifests_arrows() {
    let problems = problems(&manifest_arrows(), &documented_arrows());
    assert!(
        problems.is_empty(),
        "docs/architecture.md's dependency table disagrees with the manifests:\n  {}",
        problems.join("\n  ")
    );
}

/// The check can fail: an arrow added to a manifest (here `stochgeo → montecarlo`, which the
/// plan forbids) without the document is named, and so is a row the manifests do not have.
#[test]
fn an_arrow_added_to_a_manifest_without_the_document_is_named() {
    let documented = documented_arrows();
    let mut manifests = manifest_arrows();
    assert!(problems(&manifests, &documented).is_empty());
    manifests
        .get_mut("stochgeo")
        .expect("stochgeo is a member")
        .insert("montecarlo".into());
    manifests.insert("newcrate".into(), BTreeSet::new());
    let found = problems(&manifests, &documented);
    assert_eq!(
        found,
        [
            "crate `newcrate` is a workspace member but has no row in the table".to_string(),
            "`stochgeo → montecarlo` is in stochgeo's Cargo.toml but not in the table".to_string(),
        ],
        "{found:?}"
    );
}

#[test]
fn the_arrows_have_no_cycle_and_the_leaves_stay_leaves() {
    let arrows = manifest_arrows();
    for leaf in ["geometry", "stochgeo", "dynamics", "output"] {
        let deps = &arrows[leaf];
        assert!(
            deps.is_empty(),
            "`{leaf}` must depend on no crate of ours, depends on {deps:?}"
        );
    }
    // Depth-first search for a back edge.
    fn visit<'a>(
        n: &'a str,
        arrows: &'a BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) {
        if done.contains(n) {
            return;
        }
        assert!(
            !stack.contains(&n),
            "cycle among our crates: {} → {n}",
            stack.join(" → ")
        );
        stack.push(n);
        for d in &arrows[n] {
            visit(d, arrows, stack, done);
        }
        stack.pop();
        done.insert(n);
    }
    let mut done = BTreeSet::new();
    for n in arrows.keys() {
        visit(n, &arrows, &mut Vec::new(), &mut done);
    }
}
