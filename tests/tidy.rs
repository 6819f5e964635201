//! Tidy checks of the tree itself: the repository is self-contained, and no crate has an import
//! circle between its modules.
//!
//! Three checks over every `.rs`, `.md`, `.toml`, `.py` and `.sh` file of the tree (and
//! `.ci/run`), build outputs and VCS data excluded:
//! 1. no reference to the development notes that lived outside the repository (their contents
//!    are in `docs/decisions.md`, `docs/dependencies.md` and `CONTRIBUTING.md`);
//! 2. every relative Markdown link `[text](path)` in a `.md` file resolves (relative to that
//!    file), anchors and URLs aside;
//! 3. every repository path written in backticks or after whitespace that starts with one of the
//!    top-level directories (`docs/`, `crates/`, `scenarios/`, …) exists — a file or a directory.
//!
//! And one over every crate's `src/`: the graph whose nodes are the module files and whose edges
//! are the paths one file names into another (`crate::a::b`, `super::x`, a child `c::f`) has no
//! cycle. The crate root (`lib.rs`/`main.rs`) is not a node: it declares and re-exports the
//! modules and may hold the crate's error type, which every module uses. Test modules
//! (`#[cfg(test)]` and what follows it) are not counted.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(".."))
}

/// Directories that are build outputs, VCS data or generated results, never sources.
const SKIP_DIRS: &[&str] = &[
    ".git",
    "target",
    "figures",
    "sim-out",
    "node_modules",
    ".venv",
];

fn text_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if !SKIP_DIRS.contains(&name.as_str()) && !name.starts_with("target") {
                text_files(&path, out);
            }
        } else if ["rs", "md", "toml", "py", "sh"]
            .iter()
            .any(|ext| name.ends_with(&format!(".{ext}")))
            || name == "run"
        {
            out.push(path);
        }
    }
}

fn sources() -> Vec<(PathBuf, String)> {
    let root = repo_root();
    let mut files = Vec::new();
    text_files(&root, &mut files);
    files
        .into_iter()
        .filter_map(|p| std::fs::read_to_string(&p).ok().map(|s| (p, s)))
        .collect()
}

fn rel(p: &Path) -> String {
    p.strip_prefix(repo_root())
        .unwrap_or(p)
        .display()
        .to_string()
}

#[test]
fn no_doc_cites_a_file_outside_the_repository() {
    // Built from pieces so that this file does not match itself.
    let outside = [
        ["SPEC", "-NOTES"].concat(),
        ["DEPENDENCIES", ".md"].concat(),
        ["contraction", "-notes"].concat(),
        ["STYLE", ".md"].concat(),
        ["../", "shared"].concat(),
        ["shared", "/thesis"].concat(),
    ];
    let mut hits = Vec::new();
    for (path, text) in sources() {
        for (k, line) in text.lines().enumerate() {
            for name in &outside {
                if line.contains(name.as_str()) {
                    hits.push(format!("{}:{}: {}", rel(&path), k + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        hits.is_empty(),
        "references to files outside the repository:\n{}",
        hits.join("\n")
    );
}

#[test]
fn markdown_links_resolve() {
    let mut broken = Vec::new();
    for (path, text) in sources() {
        if path.extension().and_then(|e| e.to_str()) != Some("md") {
            continue;
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut rest = text.as_str();
        while let Some(i) = rest.find("](") {
            rest = &rest[i + 2..];
            let Some(j) = rest.find(')') else { break };
            let target = &rest[..j];
            let target = target.split('#').next().unwrap_or("");
            if target.is_empty()
                || target.contains("://")
                || target.starts_with("mailto:")
                || target.contains(' ')
            {
                continue;
            }
            if !dir.join(target).exists() {
                broken.push(format!("{}: ({target})", rel(&path)));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "Markdown links to missing files:\n{}",
        broken.join("\n")
    );
}

/// Top-level directories whose paths, when written out in a doc or comment, must exist.
const TOP_DIRS: &[&str] = &[
    "docs/",
    "crates/",
    "scenarios/",
    "assets/",
    "xtask/",
    "shims/",
    ".ci/",
];

#[test]
fn repository_paths_named_in_docs_exist() {
    let root = repo_root();
    let mut missing = Vec::new();
    for (path, text) in sources() {
        for (k, line) in text.lines().enumerate() {
            for token in line.split(|c: char| {
                c.is_whitespace() || matches!(c, '`' | '(' | ')' | '"' | '\'' | ',' | ';' | '[')
            }) {
                if !TOP_DIRS.iter().any(|d| token.starts_with(d)) {
                    continue;
                }
                // Placeholders and patterns (`crates/tiltlab-<noun>/`, globs, brace lists).
                if token.contains(['<', '>', '*', '{', '}', '…', '$']) || token.contains("...") {
                    continue;
                }
                let token = token.trim_end_matches(['.', ':', ']']);
                let token = token.split('#').next().unwrap_or(token);
                // `file.rs:123` line references name the file.
                let file = match token.rsplit_once(':') {
                    Some((f, l)) if l.chars().all(|c| c.is_ascii_digit()) => f,
                    _ => token,
                };
                if !root.join(file).exists() {
                    missing.push(format!("{}:{}: {file}", rel(&path), k + 1));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "repository paths named in docs that do not exist:\n{}",
        missing.join("\n")
    );
}

/// Module path of a source file relative to `src/` (`[]` for the crate root).
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap_or(file).with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
        parts.clear();
    }
    parts
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Path,
    Open,
    Close,
    Comma,
    Other,
}

/// Tokens of the non-test part of a source file, comments and string literals dropped.
fn tokens(text: &str) -> Vec<Tok> {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '/' && chars.get(i + 1) == Some(&'/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && chars.get(i + 1) == Some(&'*') {
            i += 2;
            while i + 1 < chars.len() && !(chars[i] == '*' && chars[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c == '\'' {
            // A char literal ('x', '\n', '"') or a lifetime ('a): skip it without reading
            // a string start into it.
            if chars.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < chars.len() && chars[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if chars.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if c == '"' {
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push(Tok::Other);
        } else if c.is_alphanumeric() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Tok::Ident(chars[start..i].iter().collect()));
        } else if c == ':' && chars.get(i + 1) == Some(&':') {
            out.push(Tok::Path);
            i += 2;
        } else {
            // Whitespace is no token, so `crate::{a, b}` reads as one group.
            if !c.is_whitespace() {
                out.push(match c {
                    '{' => Tok::Open,
                    '}' => Tok::Close,
                    ',' => Tok::Comma,
                    _ => Tok::Other,
                });
            }
            i += 1;
        }
    }
    out
}

/// Every module path named from the path starting at `toks[i]` with the given prefix (the
/// resolved part so far); follows `{a, b::c}` groups.
fn paths_from(
    toks: &[Tok],
    mut i: usize,
    prefix: Vec<String>,
    out: &mut Vec<Vec<String>>,
) -> usize {
    let mut path = prefix;
    loop {
        match toks.get(i) {
            Some(Tok::Ident(name)) => {
                path.push(name.clone());
                i += 1;
                if toks.get(i) == Some(&Tok::Path) {
                    i += 1;
                } else {
                    out.push(path);
                    return i;
                }
            }
            Some(Tok::Open) => {
                i += 1;
                loop {
                    i = paths_from(toks, i, path.clone(), out);
                    match toks.get(i) {
                        // `{a, b,}`: a trailing comma before the brace
                        Some(Tok::Comma) if toks.get(i + 1) == Some(&Tok::Close) => return i + 2,
                        Some(Tok::Comma) => i += 1,
                        Some(Tok::Close) => return i + 1,
                        _ => return i,
                    }
                }
            }
            _ => {
                out.push(path);
                return i;
            }
        }
    }
}

/// The module graph of one crate: module path → module paths it names.
fn module_graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = Vec::new();
    text_files(src, &mut files);
    files.retain(|f| f.extension().and_then(|e| e.to_str()) == Some("rs"));
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| (module_path(src, f), f.clone()))
        .collect();
    let mut graph = BTreeMap::new();
    for (module, file) in &modules {
        let text = std::fs::read_to_string(file).unwrap_or_default();
        let toks = tokens(&text);
        let mut named = Vec::new();
        for i in 0..toks.len() {
            let Tok::Ident(word) = &toks[i] else { continue };
            if toks.get(i + 1) != Some(&Tok::Path) || (i > 0 && toks[i - 1] == Tok::Path) {
                continue;
            }
            match word.as_str() {
                "crate" => {
                    paths_from(&toks, i + 2, Vec::new(), &mut named);
                }
                "super" => {
                    let mut base = module.clone();
                    let mut j = i;
                    while matches!(&toks.get(j), Some(Tok::Ident(w)) if w == "super")
                        && toks.get(j + 1) == Some(&Tok::Path)
                    {
                        base.pop();
                        j += 2;
                    }
                    paths_from(&toks, j, base, &mut named);
                }
                "self" => {
                    paths_from(&toks, i + 2, module.clone(), &mut named);
                }
                child => {
                    let mut as_child = module.clone();
                    as_child.push(child.to_string());
                    if modules.contains_key(&as_child) {
                        named.push(as_child);
                    }
                }
            }
        }
        let mut edges = BTreeSet::new();
        for path in named {
            let target = (1..=path.len())
                .rev()
                .map(|k| path[..k].to_vec())
                .find(|p| modules.contains_key(p));
            if let Some(t) = target
                && t != *module
                && !t.is_empty()
            {
                edges.insert(t);
            }
        }
        graph.insert(module.clone(), edges);
    }
    graph
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<String>> {
    struct State<'g> {
        graph: &'g BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'g Vec<String>, usize>,
        low: BTreeMap<&'g Vec<String>, usize>,
        stack: Vec<&'g Vec<String>>,
        next: usize,
        found: Vec<Vec<String>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g Vec<String>) {
        s.index.insert(v, s.next);
        s.low.insert(v, s.next);
        s.next += 1;
        s.stack.push(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let Some((w, _)) = s.graph.get_key_value(w) else {
                continue;
            };
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low[v];
                s.low.insert(v, lv.min(lw));
            } else if s.stack.contains(&w) {
                let iw = s.index[w];
                let lv = s.low[v];
                s.low.insert(v, lv.min(iw));
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                comp.push(if w.is_empty() {
                    "lib".to_string()
                } else {
                    w.join("::")
                });
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                s.found.push(comp);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        next: 0,
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.found
}

fn crate_sources() -> Vec<PathBuf> {
    let root = repo_root();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .map(|rd| {
            rd.filter_map(Result::ok)
                .map(|e| e.path().join("src"))
                .collect()
        })
        .unwrap_or_default();
    dirs.push(root.join("xtask").join("src"));
    dirs.retain(|d| d.is_dir());
    dirs.sort();
    dirs
}

#[test]
fn no_crate_has_an_import_circle() {
    let mut found = Vec::new();
    let dirs = crate_sources();
    assert!(dirs.len() >= 8, "found only {} crate sources", dirs.len());
    for src in dirs {
        for comp in cycles(&module_graph(&src)) {
            found.push(format!("{}: circle among {}", rel(&src), comp.join(", ")));
        }
    }
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

/// The cycle finder itself, on a graph with a known circle and a known acyclic part.
#[test]
fn cycle_finder_finds_a_known_circle() {
    let m = |s: &str| s.split("::").map(String::from).collect::<Vec<_>>();
    let mut g = BTreeMap::new();
    g.insert(m("a"), BTreeSet::from([m("b")]));
    g.insert(m("b"), BTreeSet::from([m("c")]));
    g.insert(m("c"), BTreeSet::from([m("a"), m("d")]));
    g.insert(m("d"), BTreeSet::new());
    assert_eq!(
        cycles(&g),
        vec![vec!["a".to_string(), "b".into(), "c".into()]]
    );
    g.insert(m("c"), BTreeSet::from([m("d")]));
    assert!(cycles(&g).is_empty());
}

/// The path reader on the forms the crates use.
#[test]
fn path_reader_follows_groups_super_and_children() {
    let toks = tokens(
        "use crate::{a::X, b::{c, d::Y}}; fn f() { super::super::e::g(); } // crate::z\n\"crate::q\"",
    );
    let mut named = Vec::new();
    paths_from(&toks, 3, Vec::new(), &mut named);
    let names: Vec<String> = named.iter().map(|p| p.join("::")).collect();
    assert_eq!(names, ["a::X", "b::c", "b::d::Y"]);
    assert!(
        !toks.contains(&Tok::Ident("z".into())),
        "comments are dropped"
    );
    assert!(
        !toks.contains(&Tok::Ident("q".into())),
        "strings are dropped"
    );
}
