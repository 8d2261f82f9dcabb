//! The crate's modules import only downwards: inside `src/pipeline`, `src/model` and
//! `src/vehicle` no import circle at all (a `mod.rs` that children import from and that
//! imports them is one) and, in the pipeline, no import of a higher layer; in every other
//! folder module no circle among sibling files (the parent-child facade, a `mod.rs` holding
//! items its children use and re-exporting them, is left to be cut there).
//!
//! The graph is read from the code itself: every path that starts with `crate::`, `super::`
//! or `self::` (in `use` trees and inline, tests included), outside comments and literals,
//! resolved to the file that defines it, through `pub use` re-exports. A file stands above
//! everything it imports; a folder's `mod.rs` that only declares and re-exports its children
//! stands above them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers of `src/pipeline`, bottom up: a file or folder directly under it, and its layer.
const PIPELINE_LAYERS: [(&str, usize); 12] = [
    ("error", 0),
    ("files", 0),
    ("layout", 0),
    ("shard", 0),
    ("spec", 1),
    ("plan", 2),
    ("folder", 3),
    ("runs", 4),
    ("tables", 5),
    ("sweep", 6),
    ("verify", 7),
    ("mod", 8),
];

/// A module path, `crate::a::b`, as its segments after `crate`.
type ModPath = Vec<String>;

struct Source {
    file: PathBuf,
    module: ModPath,
    /// The code, comments and literals blanked.
    code: String,
}

fn module_of(src: &Path, file: &Path) -> ModPath {
    let rel = file.strip_prefix(src).expect("under src");
    let mut segs: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    let last = segs.pop().expect("a file");
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        segs.push(stem.to_string());
    }
    segs
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a readable folder") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code with comments, strings and character literals replaced by spaces (lifetimes kept).
fn blank(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !ident_before(&b, i) {
            // A raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            i = j;
            out.push_str("\"\"");
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' {
            // A character literal ('x', '\n', '\u{..}'), else a lifetime.
            let close = if next == Some('\\') {
                (i + 2..b.len().min(i + 12)).find(|&j| b[j] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match close {
                Some(j) => {
                    out.push_str("' '");
                    i = j + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_before(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Ident(String),
    Colons,
    Punct(char),
}

fn tokens(code: &str) -> Vec<Token> {
    let b: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push(Token::Ident(b[start..i].iter().collect()));
        } else if c == ':' && b.get(i + 1) == Some(&':') {
            out.push(Token::Colons);
            i += 2;
        } else {
            if !c.is_whitespace() {
                out.push(Token::Punct(c));
            }
            i += 1;
        }
    }
    out
}

/// Every path a file names that starts at `crate`, `super` or `self`, made absolute; `use`
/// trees are flattened. Inline modules (`mod tests { ... }`) shift `super` and `self`.
fn paths(source: &Source) -> Vec<ModPath> {
    let toks = tokens(&source.code);
    let mut out = Vec::new();
    // The inline modules open at each brace depth.
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < toks.len() {
        let here = || {
            let mut m = source.module.clone();
            m.extend(inline.iter().map(|(n, _)| n.clone()));
            m
        };
        match &toks[i] {
            Token::Punct('{') => depth += 1,
            Token::Punct('}') => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            Token::Ident(k)
                if k == "mod"
                    && matches!(toks.get(i + 1), Some(Token::Ident(_)))
                    && toks.get(i + 2) == Some(&Token::Punct('{')) =>
            {
                if let Some(Token::Ident(name)) = toks.get(i + 1) {
                    inline.push((name.clone(), depth));
                }
                depth += 1;
                i += 3;
                continue;
            }
            Token::Ident(k) if k == "use" => {
                let end = (i..toks.len())
                    .find(|&j| toks[j] == Token::Punct(';'))
                    .unwrap_or(toks.len());
                for p in use_tree(&toks[i + 1..end]) {
                    if let Some(abs) = absolute(&p, &here()) {
                        out.push(abs);
                    }
                }
                i = end;
                continue;
            }
            Token::Ident(k) if toks.get(i + 1) == Some(&Token::Colons) => {
                let prev_colons = i > 0 && toks[i - 1] == Token::Colons;
                if !prev_colons {
                    let mut p = vec![k.clone()];
                    let mut j = i + 1;
                    while toks.get(j) == Some(&Token::Colons) {
                        match toks.get(j + 1) {
                            Some(Token::Ident(n)) => p.push(n.clone()),
                            _ => break,
                        }
                        j += 2;
                    }
                    if p.len() > 1
                        && let Some(abs) = absolute(&p, &here())
                    {
                        out.push(abs);
                    }
                    i = j;
                    continue;
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The paths of a `use` tree (`a::{b, c::{d, e}}`), `as` renames dropped.
fn use_tree(toks: &[Token]) -> Vec<Vec<String>> {
    fn walk(toks: &[Token], prefix: &[String], out: &mut Vec<Vec<String>>) {
        let mut path = prefix.to_vec();
        let mut i = 0;
        while i < toks.len() {
            match &toks[i] {
                Token::Ident(n) if n == "as" => {
                    i += 2;
                    continue;
                }
                Token::Ident(n) if n == "pub" => {
                    // `pub(crate) use` is cut before `use`; a bare `pub` never reaches here.
                }
                Token::Ident(n) => path.push(n.clone()),
                Token::Punct('*') => path.push("*".into()),
                Token::Punct('{') => {
                    let mut depth = 0;
                    let mut start = i + 1;
                    for j in i..toks.len() {
                        match toks[j] {
                            Token::Punct('{') => depth += 1,
                            Token::Punct('}') => {
                                depth -= 1;
                                if depth == 0 {
                                    walk(&toks[start..j], &path, out);
                                    return;
                                }
                            }
                            Token::Punct(',') if depth == 1 => {
                                walk(&toks[start..j], &path, out);
                                start = j + 1;
                            }
                            _ => {}
                        }
                    }
                    return;
                }
                _ => {}
            }
            i += 1;
        }
        if path.len() > prefix.len() {
            out.push(path);
        }
    }
    let mut out = Vec::new();
    walk(toks, &[], &mut out);
    out
}

/// A path made absolute (segments after `crate`). A path that starts elsewhere is taken
/// relative to `here` (a child module's item, `use child::Item`); one that names no child
/// module (an external crate's, a local name's) resolves to the file itself and is no edge.
fn absolute(path: &[String], here: &[String]) -> Option<ModPath> {
    let mut base: Vec<String> = match path.first()?.as_str() {
        "crate" => Vec::new(),
        _ => here.to_vec(),
    };
    let mut rest = path;
    if rest[0] == "crate" || rest[0] == "self" {
        rest = &rest[1..];
    }
    while rest.first().is_some_and(|s| s == "super") {
        base.pop();
        rest = &rest[1..];
    }
    base.extend(rest.iter().filter(|s| *s != "self").cloned());
    Some(base)
}

struct Crate {
    sources: Vec<Source>,
    /// Module path -> index of its file.
    files: BTreeMap<ModPath, usize>,
    /// Per file, its `pub use` re-exports: the name and the absolute path it stands for.
    reexports: Vec<BTreeMap<String, ModPath>>,
}

impl Crate {
    fn read(src: &Path) -> Crate {
        let mut files = Vec::new();
        rust_files(src, &mut files);
        files.sort();
        let sources: Vec<Source> = files
            .into_iter()
            .filter(|f| !f.starts_with(src.join("cli")) && !f.ends_with("main.rs"))
            .map(|file| Source {
                module: module_of(src, &file),
                code: blank(&std::fs::read_to_string(&file).expect("a readable file")),
                file,
            })
            .collect();
        let files = (sources.iter().enumerate())
            .map(|(i, s)| (s.module.clone(), i))
            .collect();
        let reexports = sources.iter().map(reexports).collect();
        Crate {
            sources,
            files,
            reexports,
        }
    }

    /// The file that defines an absolute path's item: the longest module prefix that is a
    /// file, followed through its re-exports.
    fn defining_file(&self, path: &[String], hops: usize) -> Option<usize> {
        let n = (0..=path.len())
            .rev()
            .find(|&n| self.files.contains_key(&path[..n]))?;
        let file = self.files[&path[..n]];
        if hops < 8
            && let Some(name) = path.get(n)
            && let Some(target) = self.reexports[file].get(name)
        {
            let mut t = target.clone();
            t.extend(path[n + 1..].iter().cloned());
            return self.defining_file(&t, hops + 1).or(Some(file));
        }
        Some(file)
    }

    /// The edges file -> file (each file's imports), no self-edges.
    fn edges(&self) -> BTreeMap<usize, BTreeSet<usize>> {
        let mut edges: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
        for (i, s) in self.sources.iter().enumerate() {
            let out = edges.entry(i).or_default();
            for p in paths(s) {
                if let Some(j) = self.defining_file(&p, 0)
                    && j != i
                {
                    out.insert(j);
                }
            }
        }
        edges
    }

    fn name(&self, i: usize) -> String {
        self.sources[i].file.display().to_string()
    }
}

/// A file's `pub use` (any visibility) re-exports: each name and its absolute path.
fn reexports(s: &Source) -> BTreeMap<String, ModPath> {
    let toks = tokens(&s.code);
    let mut out = BTreeMap::new();
    for i in 0..toks.len() {
        if toks[i] != Token::Ident("use".into()) || i == 0 {
            continue;
        }
        let public = match &toks[i - 1] {
            Token::Ident(p) => p == "pub",
            Token::Punct(')') => true,
            _ => false,
        };
        if !public {
            continue;
        }
        let end = (i..toks.len())
            .find(|&j| toks[j] == Token::Punct(';'))
            .unwrap_or(toks.len());
        for p in use_tree(&toks[i + 1..end]) {
            if let (Some(name), Some(abs)) = (p.last(), absolute(&p, &s.module))
                && name != "*"
            {
                out.insert(name.clone(), abs);
            }
        }
    }
    out
}

/// The import circles among the files of a folder (and its sub-folders), each as its files.
fn circles(krate: &Crate, edges: &BTreeMap<usize, BTreeSet<usize>>, folder: &Path) -> Vec<String> {
    let inside: BTreeSet<usize> = (0..krate.sources.len())
        .filter(|&i| krate.sources[i].file.starts_with(folder))
        .collect();
    // Tarjan's strongly connected components over the folder's files.
    struct State<'a> {
        edges: &'a BTreeMap<usize, BTreeSet<usize>>,
        inside: &'a BTreeSet<usize>,
        index: BTreeMap<usize, usize>,
        low: BTreeMap<usize, usize>,
        stack: Vec<usize>,
        on_stack: BTreeSet<usize>,
        components: Vec<Vec<usize>>,
    }
    fn visit(s: &mut State<'_>, v: usize) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        let next: Vec<usize> = s.edges[&v]
            .iter()
            .copied()
            .filter(|w| s.inside.contains(w))
            .collect();
        for w in next {
            if !s.index.contains_key(&w) {
                visit(s, w);
                let low = s.low[&v].min(s.low[&w]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(&w) {
                let low = s.low[&v].min(s.index[&w]);
                s.low.insert(v, low);
            }
        }
        if s.low[&v] == s.index[&v] {
            let mut component = Vec::new();
            loop {
                let w = s.stack.pop().expect("on the stack");
                s.on_stack.remove(&w);
                component.push(w);
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                s.components.push(component);
            }
        }
    }
    let mut s = State {
        edges,
        inside: &inside,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        components: Vec::new(),
    };
    for &v in &inside {
        if !s.index.contains_key(&v) {
            visit(&mut s, v);
        }
    }
    s.components
        .into_iter()
        .map(|c| {
            let mut names: Vec<String> = c.into_iter().map(|i| krate.name(i)).collect();
            names.sort();
            names.join(", ")
        })
        .collect()
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The edges between files of which neither is the other's ancestor module (a `mod.rs` and its
/// descendants).
fn sibling_edges(
    krate: &Crate,
    edges: &BTreeMap<usize, BTreeSet<usize>>,
) -> BTreeMap<usize, BTreeSet<usize>> {
    let module = |i: usize| &krate.sources[i].module;
    let related = |a: &ModPath, b: &ModPath| a.starts_with(b) || b.starts_with(a);
    (edges.iter())
        .map(|(&from, to)| {
            let to = to
                .iter()
                .copied()
                .filter(|&t| !related(module(from), module(t)));
            (from, to.collect())
        })
        .collect()
}

fn circles_in(
    krate: &Crate,
    edges: &BTreeMap<usize, BTreeSet<usize>>,
    folders: &[PathBuf],
) -> Vec<String> {
    let mut found = Vec::new();
    for folder in folders {
        for c in circles(krate, edges, folder) {
            found.push(format!("{}: {c}", folder.display()));
        }
    }
    found
}

#[test]
fn no_import_circle_in_the_pipeline_the_model_or_the_vehicle() {
    let krate = Crate::read(&src());
    let edges = krate.edges();
    let folders = ["pipeline", "model", "vehicle"].map(|f| src().join(f));
    let found = circles_in(&krate, &edges, &folders);
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn no_folder_module_has_an_import_circle_between_siblings() {
    let krate = Crate::read(&src());
    let edges = sibling_edges(&krate, &krate.edges());
    let folders: BTreeSet<PathBuf> = (krate.sources.iter())
        .filter_map(|s| s.file.parent().map(Path::to_path_buf))
        .filter(|d| *d != src())
        .collect();
    let found = circles_in(&krate, &edges, &folders.into_iter().collect::<Vec<_>>());
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn the_pipeline_imports_only_from_lower_layers() {
    let krate = Crate::read(&src());
    let edges = krate.edges();
    let pipeline = src().join("pipeline");
    let layer = |i: usize| -> Option<(usize, String)> {
        let rel = krate.sources[i].file.strip_prefix(&pipeline).ok()?;
        let top = rel.iter().next()?.to_string_lossy();
        let top = top.trim_end_matches(".rs").to_string();
        let (_, l) = PIPELINE_LAYERS
            .iter()
            .find(|(n, _)| *n == top)
            .unwrap_or_else(|| panic!("{top}: not in PIPELINE_LAYERS"));
        Some((*l, top))
    };
    let mut upward = Vec::new();
    for (&from, to) in &edges {
        let Some((lf, nf)) = layer(from) else {
            continue;
        };
        for &t in to {
            if let Some((lt, nt)) = layer(t)
                && lt > lf
            {
                upward.push(format!(
                    "{} (layer {lf}, {nf}) imports {} (layer {lt}, {nt})",
                    krate.name(from),
                    krate.name(t)
                ));
            }
        }
    }
    assert!(upward.is_empty(), "upward imports:\n{}", upward.join("\n"));
}

/// The checker itself, on a small crate whose circle it must find.
#[test]
fn a_circle_through_a_reexport_and_an_inline_path_is_found() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::create_dir_all(src.join("m")).unwrap();
    std::fs::write(src.join("lib.rs"), "pub mod m;\n").unwrap();
    std::fs::write(
        src.join("m/mod.rs"),
        "pub mod a;\npub mod b;\npub mod c;\npub use b::Thing;\n",
    )
    .unwrap();
    // a -> (re-export in mod.rs) b -> (inline path) c -> a; strings and comments do not count.
    std::fs::write(
        src.join("m/a.rs"),
        "use super::Thing; // crate::m::c::X\npub fn f() -> &'static str { \"crate::m::c::X\" }\n",
    )
    .unwrap();
    std::fs::write(
        src.join("m/b.rs"),
        "pub struct Thing;\npub fn g() { crate::m::c::h(); }\n",
    )
    .unwrap();
    std::fs::write(
        src.join("m/c.rs"),
        "pub fn h() { let _ = super::a::f(); }\n#[cfg(test)]\nmod tests { use super::*; }\n",
    )
    .unwrap();
    let krate = Crate::read(src);
    let edges = krate.edges();
    let found = circles(&krate, &edges, &src.join("m"));
    assert_eq!(found.len(), 1, "{found:?}");
    for f in ["a.rs", "b.rs", "c.rs"] {
        assert!(found[0].contains(f), "{found:?}");
    }
    assert!(!found[0].contains("mod.rs"), "{found:?}");
    // Without the inline path from b to c there is no circle.
    std::fs::write(src.join("m/b.rs"), "pub struct Thing;\n").unwrap();
    let krate = Crate::read(src);
    assert!(circles(&krate, &krate.edges(), &src.join("m")).is_empty());
    // A parent that holds an item its child imports, and re-exports the child: a circle of
    // the two, which only the strict check sees.
    std::fs::write(
        src.join("m/mod.rs"),
        "pub mod a;\npub mod b;\npub mod c;\npub use b::Thing;\npub const N: usize = 1;\n",
    )
    .unwrap();
    std::fs::write(src.join("m/b.rs"), "pub struct Thing([u8; super::N]);\n").unwrap();
    let krate = Crate::read(src);
    let found = circles(&krate, &krate.edges(), &src.join("m"));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].contains("mod.rs") && found[0].contains("b.rs"),
        "{found:?}"
    );
    assert!(
        circles(
            &krate,
            &sibling_edges(&krate, &krate.edges()),
            &src.join("m")
        )
        .is_empty()
    );
}
