//! The crate's shape: no import circle between the files of one module, none between the
//! top-level modules, and the module map of `src/lib.rs` true (every arrow between top-level
//! modules in the code is in its "depends on" column, and every module there depends only on
//! modules above it, so that no lower module imports a higher one).
//!
//! The checker ([`imports`]) reads every `.rs` file of the library (`src/lib.rs` and the modules
//! it declares) and of the binary (`src/bin/visuomotor/main.rs` and its modules) with `syn`, and
//! resolves, per module, the paths it uses to the file that defines what they name:
//! - `use` lines, with groups (`a::{b, c::{d, self}}`), renames, globs, `self`, `super`,
//!   `crate`, `pub use`, a child module's name (`use child::X` in a `mod.rs`) and names
//!   brought in by another `use`;
//! - paths written inline in code (`crate::x::y::Z`, `super::super::f()`, `Imported::new()`),
//!   also inside macro calls (`format!("{}", crate::x::f())`) and in serde's string attributes
//!   (`#[serde(with = "exact::array")]`);
//! - a name re-exported by a module (`pub use trial::TrialStatus` in `experiment/mod.rs`) is
//!   followed to the file that defines it, so `use super::TrialStatus` in a sibling is an arrow
//!   to `trial.rs`, not to `mod.rs`. A module's `pub use` of an item of its own subtree is its
//!   index, not an arrow, unless the module's own code names the item too; any other `use` is
//!   one.
//!
//! A module is its file (`foo.rs` or `foo/mod.rs`; `foo.rs` with a folder `foo/` of children, as
//! `src/experiment/run.rs` and `src/experiment/run/`). The graph is checked at every level of
//! the module tree: at the level of module `P`, the nodes are `P`'s own file and each child
//! module with everything below it, so a circle between files anywhere shows as a circle at the
//! level where its files' modules part.
//!
//! Not seen: method calls (`self.receive()` in a file other than the one that defines the method:
//! no path is written) and names a glob import (`use super::*`) brings in, which count as an arrow
//! to the glob's module. Excluded: test code, i.e. every item under `#[cfg(test)]`
//! (`#[cfg(test)] mod tests` blocks and files such as `src/learn/tests/`), and what is there for
//! the documentation only: doc comments and `#[cfg(doc)]` items (a doc link is no dependency).

use crate::common::root;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Circles known for now, each to be fixed by the lead's branch (issue 28), which empties this
/// list: the test fails for a circle not listed here and for an entry that is no circle any
/// more. Each entry is a circle as [`imports::Circle::id`] names it.
const KNOWN_CIRCLES: &[&str] = &[];

/// The library and the binary, read from the source tree.
fn crates() -> Vec<imports::Crate> {
    let root = root();
    ["src/lib.rs", "src/bin/visuomotor/main.rs"]
        .iter()
        .map(|f| imports::Crate::load(&root, Path::new(f)).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

#[test]
fn no_import_circle_between_files_or_modules() {
    let circles: Vec<imports::Circle> = crates().iter().flat_map(|c| c.circles()).collect();
    let found: BTreeSet<String> = circles.iter().map(|c| c.id()).collect();
    let new: Vec<String> = circles
        .iter()
        .filter(|c| !KNOWN_CIRCLES.contains(&c.id().as_str()))
        .map(|c| c.to_string())
        .collect();
    let gone: Vec<&&str> = KNOWN_CIRCLES
        .iter()
        .filter(|k| !found.contains(**k))
        .collect();
    assert!(
        new.is_empty(),
        "{} import circle(s):\n\n{}",
        new.len(),
        new.join("\n")
    );
    assert!(
        gone.is_empty(),
        "no circle any more (remove it from KNOWN_CIRCLES): {gone:?}"
    );
}

#[test]
fn the_module_map_in_lib_rs_is_true() {
    let lib = imports::Crate::load(&root(), Path::new("src/lib.rs")).unwrap();
    let text = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let map = imports::module_map(&text).unwrap_or_else(|e| panic!("src/lib.rs: {e}"));
    let problems = imports::check_map(&map, &lib.top_level_arrows());
    assert!(
        problems.is_empty(),
        "the module map of src/lib.rs is not the code's:\n{}",
        problems.join("\n")
    );
}

// ---- the checker checked: it finds what it must --------------------------------------------

/// A scratch crate of `files` (path, text), read from `lib.rs`.
fn fixture(name: &str, files: &[(&str, &str)]) -> imports::Crate {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("architecture-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    for (path, text) in files {
        let p = dir.join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    imports::Crate::load(&dir, Path::new("src/lib.rs")).unwrap_or_else(|e| panic!("{e}"))
}

fn ids(c: &imports::Crate) -> Vec<String> {
    c.circles().iter().map(|c| c.id()).collect()
}

#[test]
fn the_checker_finds_a_circle_of_inline_paths_and_use_groups() {
    // a -> b by a `use` group with `self`, b -> a by a path written inline in a macro call.
    let c = fixture(
        "inline",
        &[
            ("src/lib.rs", "pub mod m;\n"),
            ("src/m/mod.rs", "mod a;\nmod b;\npub use a::A;\n"),
            (
                "src/m/a.rs",
                "use super::b::{self, inner::{B}};\npub struct A;\nfn f() -> B { b::g() }\n",
            ),
            (
                "src/m/b.rs",
                "pub mod inner { pub struct B; }\npub use inner::B;\n\
                 pub fn g() -> B { let _ = format!(\"{:?}\", crate::m::a::f as fn() -> B); B }\n",
            ),
        ],
    );
    assert_eq!(ids(&c), ["src/m/a.rs <-> src/m/b.rs"]);
    // The same without the macro: no circle.
    let c = fixture(
        "no-circle",
        &[
            ("src/lib.rs", "pub mod m;\n"),
            ("src/m/mod.rs", "mod a;\nmod b;\npub use a::A;\n"),
            (
                "src/m/a.rs",
                "use super::b;\npub struct A;\nfn f() { b::g() }\n",
            ),
            ("src/m/b.rs", "pub fn g() {}\n"),
        ],
    );
    assert_eq!(ids(&c), Vec::<String>::new());
}

#[test]
fn the_checker_follows_re_exports_super_super_and_nested_module_folders() {
    // x/run.rs with x/run/ (a nested module folder); x/run/save.rs reaches x/trial.rs through
    // the re-export of x/mod.rs and `super::super`; x/trial.rs reaches back into run.rs.
    let c = fixture(
        "nested",
        &[
            ("src/lib.rs", "pub mod x;\npub mod y;\n"),
            (
                "src/x/mod.rs",
                "mod run;\nmod trial;\npub use trial::Status;\npub use run::go;\n",
            ),
            ("src/x/run.rs", "mod save;\npub fn go() {}\n"),
            (
                "src/x/run/save.rs",
                "fn f() -> super::super::Status { todo!() }\n",
            ),
            (
                "src/x/trial.rs",
                "pub enum Status { A }\nfn g() { super::go(); }\n",
            ),
            // y -> x by a path in a serde attribute (no arrow back: no circle at the top).
            (
                "src/y.rs",
                "#[derive(serde::Serialize)]\nstruct S { #[serde(with = \"crate::x::Status\")] s: u8 }\n",
            ),
        ],
    );
    assert_eq!(ids(&c), ["src/x/run.rs <-> src/x/trial.rs"]);
    let arrows = c.top_level_arrows();
    assert_eq!(arrows["y"], BTreeSet::from(["x".to_string()]));
    // A circle of top-level modules, and a file under #[cfg(test)] that is not counted.
    let c = fixture(
        "top",
        &[
            ("src/lib.rs", "pub mod p;\npub mod q;\n"),
            ("src/p.rs", "use crate::q::Q;\npub struct P(Q);\n"),
            (
                "src/q/mod.rs",
                "mod inner;\n#[cfg(test)]\nmod tests;\npub use inner::Q;\n",
            ),
            (
                "src/q/inner.rs",
                "pub struct Q;\nimpl Q { fn p(&self) -> Option<crate::p::P> { None } }\n",
            ),
            ("src/q/tests.rs", "use crate::p::P;\n"),
        ],
    );
    assert_eq!(ids(&c), ["src/p.rs <-> src/q/mod.rs"]);
    let c = fixture(
        "top-test-only",
        &[
            ("src/lib.rs", "pub mod p;\npub mod q;\n"),
            ("src/p.rs", "use crate::q::Q;\npub struct P(Q);\n"),
            ("src/q/mod.rs", "#[cfg(test)]\nmod tests;\npub struct Q;\n"),
            ("src/q/tests.rs", "use crate::p::P;\n"),
        ],
    );
    assert_eq!(ids(&c), Vec::<String>::new());
}

#[test]
fn a_re_export_is_an_arrow_only_where_the_module_uses_it() {
    // r.rs re-exports state::S (its index) and defines E, which state.rs uses: no circle...
    let files = |r: &'static str| {
        [
            ("src/lib.rs", "pub mod r;\n"),
            ("src/r.rs", r),
            ("src/r/state.rs", "pub struct S(pub super::E);\n"),
        ]
    };
    let index = fixture(
        "index",
        &files("mod state;\npub use state::S;\npub struct E;\n"),
    );
    assert_eq!(ids(&index), Vec::<String>::new());
    // ... but when r.rs names S in its own code (the `Rig` trait's `RigState`), it is one.
    let used = fixture(
        "index-used",
        &files("mod state;\npub use state::S;\npub struct E;\npub trait T { fn f(&self) -> S; }\n"),
    );
    assert_eq!(ids(&used), ["src/r/state.rs <-> src/r.rs"]);
}

#[test]
fn the_module_map_check_finds_a_wrong_row() {
    let text = "//! | module | owns | depends on |\n//! |---|---|---|\n\
                //! | [`a`] | a thing | - |\n//! | [`b`] | b thing (more) | a (its types) |\n\
                //! | [`c`] | c | a, b |\n";
    let map = imports::module_map(text).unwrap();
    let mut arrows: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    arrows.insert("a".into(), BTreeSet::new());
    arrows.insert("b".into(), ["a".into()].into());
    arrows.insert("c".into(), ["a".into(), "b".into()].into());
    assert!(imports::check_map(&map, &arrows).is_empty());
    // An arrow the map does not list, one it lists that the code does not have, and an arrow
    // up the table.
    arrows.insert("a".into(), ["c".into()].into());
    arrows.get_mut("c").unwrap().remove("b");
    let problems = imports::check_map(&map, &arrows);
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(problems[0].contains("a -> c"), "{problems:?}");
    assert!(problems[1].contains("c -> b"), "{problems:?}");
    let up = "//! | module | owns | depends on |\n//! |---|---|---|\n\
              //! | [`a`] | a thing | b |\n//! | [`b`] | b thing | - |\n";
    let map = imports::module_map(up).unwrap();
    let arrows = BTreeMap::from([
        ("a".to_string(), BTreeSet::from(["b".to_string()])),
        ("b".to_string(), BTreeSet::new()),
    ]);
    let problems = imports::check_map(&map, &arrows);
    assert!(problems.iter().any(|p| p.contains("below")), "{problems:?}");
    assert!(imports::module_map("//! | module | owns | depends on |\n//! |---|---|---|\n//! | [`a`] | x | the config types of the above |\n").is_err());
}

/// The import graph of one crate, resolved from its source files.
mod imports {
    use proc_macro2::{Spacing, TokenStream, TokenTree};
    use std::collections::{BTreeMap, BTreeSet};
    use std::fmt;
    use std::path::{Path, PathBuf};
    use syn::visit::Visit;

    /// How deep `use` chains and re-exports are followed (a guard against a loop of `use`s).
    const MAX_DEPTH: usize = 32;

    /// One `use` binding: `use a::b::c as d;` is path `[a, b, c]`, name `d`.
    #[derive(Debug, Clone)]
    struct Use {
        path: Vec<String>,
        /// The name it binds, `None` for a glob (`a::b::*`, path `[a, b]`).
        name: Option<String>,
        /// `pub`, `pub(crate)`, `pub(super)`, ...: a re-export.
        public: bool,
    }

    /// A module: a file, or an inline `mod m { ... }` in one.
    #[derive(Debug)]
    struct Module {
        /// From the crate root: `["experiment", "run", "checkpoint"]`.
        path: Vec<String>,
        /// Relative to the crate's folder, e.g. `src/experiment/run/checkpoint.rs`.
        file: PathBuf,
        /// The module that has this module's file (itself for a file module).
        file_module: usize,
        parent: Option<usize>,
        children: BTreeMap<String, usize>,
        /// Names of the items defined in it.
        defined: BTreeSet<String>,
        uses: Vec<Use>,
        /// Paths of two or more segments written in code, as written.
        paths: Vec<Vec<String>>,
        /// Names written alone in code (a path of one segment, any identifier in a macro call):
        /// whether the module uses a name it re-exports.
        names: BTreeSet<String>,
    }

    /// A crate's modules.
    #[derive(Debug)]
    pub struct Crate {
        modules: Vec<Module>,
    }

    /// Files of one level that import each other in a circle.
    #[derive(Debug)]
    pub struct Circle {
        /// The files, sorted.
        pub files: Vec<PathBuf>,
        /// Every arrow between them: (from, to, an example `file: path`).
        pub arrows: Vec<(PathBuf, PathBuf, String)>,
    }

    impl Circle {
        /// `a.rs <-> b.rs <-> c.rs`, the files sorted: what [`super::KNOWN_CIRCLES`] lists.
        pub fn id(&self) -> String {
            self.files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(" <-> ")
        }
    }

    impl fmt::Display for Circle {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            writeln!(f, "{}", self.id())?;
            for (from, to, why) in &self.arrows {
                writeln!(f, "    {} -> {} ({why})", from.display(), to.display())?;
            }
            Ok(())
        }
    }

    /// Whether an item is test code or there for the documentation only: `#[cfg(test)]`,
    /// `#[cfg(doc)]` (a `use` that only makes a doc link resolve is no dependency).
    fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
        attrs.iter().any(|a| {
            a.path().is_ident("cfg")
                && a.parse_args::<syn::Meta>()
                    .is_ok_and(|m| m.path().is_ident("test") || m.path().is_ident("doc"))
        })
    }

    /// The uses of a `use` tree under `prefix`.
    fn expand_use(tree: &syn::UseTree, prefix: &mut Vec<String>, public: bool, out: &mut Vec<Use>) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                expand_use(&p.tree, prefix, public, out);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let name = n.ident.to_string();
                let (path, name) = if name == "self" {
                    (prefix.clone(), prefix.last().cloned())
                } else {
                    let mut path = prefix.clone();
                    path.push(name.clone());
                    (path, Some(name))
                };
                out.push(Use { path, name, public });
            }
            syn::UseTree::Rename(r) => {
                let mut path = prefix.clone();
                if r.ident != "self" {
                    path.push(r.ident.to_string());
                }
                let name = Some(r.rename.to_string());
                out.push(Use { path, name, public });
            }
            syn::UseTree::Glob(_) => out.push(Use {
                path: prefix.clone(),
                name: None,
                public,
            }),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    expand_use(t, prefix, public, out);
                }
            }
        }
    }

    /// Paths of the form `a::b::c` (two or more segments) in a token stream, recursively, into
    /// `out`; every identifier into `names`.
    fn token_paths(tokens: TokenStream, out: &mut Vec<Vec<String>>, names: &mut BTreeSet<String>) {
        let tokens: Vec<TokenTree> = tokens.into_iter().collect();
        let mut i = 0;
        while i < tokens.len() {
            match &tokens[i] {
                TokenTree::Group(g) => {
                    token_paths(g.stream(), out, names);
                    i += 1;
                }
                TokenTree::Ident(id) => {
                    names.insert(id.to_string());
                    let mut path = vec![id.to_string()];
                    let mut j = i + 1;
                    while let (
                        Some(TokenTree::Punct(a)),
                        Some(TokenTree::Punct(b)),
                        Some(TokenTree::Ident(next)),
                    ) = (tokens.get(j), tokens.get(j + 1), tokens.get(j + 2))
                    {
                        if a.as_char() != ':' || a.spacing() != Spacing::Joint || b.as_char() != ':'
                        {
                            break;
                        }
                        names.insert(next.to_string());
                        path.push(next.to_string());
                        j += 3;
                    }
                    if path.len() >= 2 {
                        out.push(path);
                    }
                    i = j;
                }
                _ => i += 1,
            }
        }
    }

    /// String literals in a token stream, recursively (serde's `with = "a::b"` and the like).
    fn token_strings(tokens: TokenStream, out: &mut Vec<String>) {
        for t in tokens {
            match t {
                TokenTree::Group(g) => token_strings(g.stream(), out),
                TokenTree::Literal(l) => {
                    if let Ok(syn::Lit::Str(s)) = syn::parse_str::<syn::Lit>(&l.to_string()) {
                        out.push(s.value());
                    }
                }
                _ => {}
            }
        }
    }

    /// Collects a module's uses and paths from its items (not from inline modules: each is a
    /// module of its own; not from test code).
    #[derive(Default)]
    struct Collector {
        uses: Vec<Use>,
        paths: Vec<Vec<String>>,
        names: BTreeSet<String>,
    }

    impl<'ast> Visit<'ast> for Collector {
        fn visit_item(&mut self, i: &'ast syn::Item) {
            let attrs = match i {
                syn::Item::Const(x) => &x.attrs,
                syn::Item::Enum(x) => &x.attrs,
                syn::Item::Fn(x) => &x.attrs,
                syn::Item::Impl(x) => &x.attrs,
                syn::Item::Mod(x) => &x.attrs,
                syn::Item::Static(x) => &x.attrs,
                syn::Item::Struct(x) => &x.attrs,
                syn::Item::Trait(x) => &x.attrs,
                syn::Item::Type(x) => &x.attrs,
                syn::Item::Use(x) => &x.attrs,
                _ => return syn::visit::visit_item(self, i),
            };
            if !is_cfg_test(attrs) {
                syn::visit::visit_item(self, i);
            }
        }
        fn visit_impl_item_fn(&mut self, i: &'ast syn::ImplItemFn) {
            if !is_cfg_test(&i.attrs) {
                syn::visit::visit_impl_item_fn(self, i);
            }
        }
        fn visit_item_mod(&mut self, _: &'ast syn::ItemMod) {
            // A module of its own (or test code); see `Crate::collect`.
        }
        fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
            let public = !matches!(u.vis, syn::Visibility::Inherited);
            expand_use(&u.tree, &mut Vec::new(), public, &mut self.uses);
        }
        fn visit_path(&mut self, p: &'ast syn::Path) {
            if p.leading_colon.is_none() {
                if p.segments.len() == 1 {
                    self.names.insert(p.segments[0].ident.to_string());
                } else {
                    self.paths
                        .push(p.segments.iter().map(|s| s.ident.to_string()).collect());
                }
            }
            syn::visit::visit_path(self, p);
        }
        fn visit_macro(&mut self, m: &'ast syn::Macro) {
            token_paths(m.tokens.clone(), &mut self.paths, &mut self.names);
            syn::visit::visit_macro(self, m);
        }
        fn visit_attribute(&mut self, a: &'ast syn::Attribute) {
            if a.path().is_ident("serde")
                && let syn::Meta::List(list) = &a.meta
            {
                let mut strings = Vec::new();
                token_strings(list.tokens.clone(), &mut strings);
                for s in strings {
                    if let Ok(p) = syn::parse_str::<syn::Path>(&s)
                        && p.segments.len() >= 2
                    {
                        self.paths
                            .push(p.segments.iter().map(|s| s.ident.to_string()).collect());
                    }
                }
            }
        }
    }

    fn item_name(item: &syn::Item) -> Option<String> {
        Some(match item {
            syn::Item::Const(x) => x.ident.to_string(),
            syn::Item::Enum(x) => x.ident.to_string(),
            syn::Item::Fn(x) => x.sig.ident.to_string(),
            syn::Item::Macro(x) => x.ident.as_ref()?.to_string(),
            syn::Item::Mod(x) => x.ident.to_string(),
            syn::Item::Static(x) => x.ident.to_string(),
            syn::Item::Struct(x) => x.ident.to_string(),
            syn::Item::Trait(x) => x.ident.to_string(),
            syn::Item::TraitAlias(x) => x.ident.to_string(),
            syn::Item::Type(x) => x.ident.to_string(),
            syn::Item::Union(x) => x.ident.to_string(),
            _ => return None,
        })
    }

    fn item_attrs(item: &syn::Item) -> &[syn::Attribute] {
        match item {
            syn::Item::Const(x) => &x.attrs,
            syn::Item::Enum(x) => &x.attrs,
            syn::Item::ExternCrate(x) => &x.attrs,
            syn::Item::Fn(x) => &x.attrs,
            syn::Item::ForeignMod(x) => &x.attrs,
            syn::Item::Impl(x) => &x.attrs,
            syn::Item::Macro(x) => &x.attrs,
            syn::Item::Mod(x) => &x.attrs,
            syn::Item::Static(x) => &x.attrs,
            syn::Item::Struct(x) => &x.attrs,
            syn::Item::Trait(x) => &x.attrs,
            syn::Item::TraitAlias(x) => &x.attrs,
            syn::Item::Type(x) => &x.attrs,
            syn::Item::Union(x) => &x.attrs,
            syn::Item::Use(x) => &x.attrs,
            _ => &[],
        }
    }

    impl Crate {
        /// Read the crate whose root file is `root_file` (relative to `dir`) and every module
        /// it declares, except those under `#[cfg(test)]`.
        pub fn load(dir: &Path, root_file: &Path) -> Result<Crate, String> {
            let mut c = Crate {
                modules: Vec::new(),
            };
            c.load_file(dir, root_file, Vec::new(), None)?;
            Ok(c)
        }

        fn add(
            &mut self,
            path: Vec<String>,
            file: &Path,
            parent: Option<usize>,
            inline: bool,
        ) -> usize {
            let id = self.modules.len();
            let file_module = match (inline, parent) {
                (true, Some(p)) => self.modules[p].file_module,
                _ => id,
            };
            if let (Some(p), Some(name)) = (parent, path.last()) {
                self.modules[p].children.insert(name.clone(), id);
            }
            self.modules.push(Module {
                path,
                file: file.to_path_buf(),
                file_module,
                parent,
                children: BTreeMap::new(),
                defined: BTreeSet::new(),
                uses: Vec::new(),
                paths: Vec::new(),
                names: BTreeSet::new(),
            });
            id
        }

        fn load_file(
            &mut self,
            dir: &Path,
            file: &Path,
            path: Vec<String>,
            parent: Option<usize>,
        ) -> Result<usize, String> {
            let text = std::fs::read_to_string(dir.join(file))
                .map_err(|e| format!("{}: {e}", file.display()))?;
            let ast = syn::parse_file(&text).map_err(|e| format!("{}: {e}", file.display()))?;
            let id = self.add(path, file, parent, false);
            // The folder of this module's children: `foo/` for `foo.rs`, the file's folder for
            // `mod.rs`, `lib.rs` and `main.rs`.
            let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            let folder = if parent.is_none() || stem == "mod" {
                file.parent().unwrap_or(Path::new("")).to_path_buf()
            } else {
                file.with_extension("")
            };
            self.collect(dir, id, &ast.items, &folder)?;
            Ok(id)
        }

        fn collect(
            &mut self,
            dir: &Path,
            id: usize,
            items: &[syn::Item],
            folder: &Path,
        ) -> Result<(), String> {
            let mut collector = Collector::default();
            for item in items {
                if is_cfg_test(item_attrs(item)) {
                    continue;
                }
                if let Some(name) = item_name(item) {
                    self.modules[id].defined.insert(name);
                }
                match item {
                    syn::Item::Mod(m) => {
                        let name = m.ident.to_string();
                        let mut path = self.modules[id].path.clone();
                        path.push(name.clone());
                        match &m.content {
                            Some((_, inner)) => {
                                let file = self.modules[id].file.clone();
                                let child = self.add(path, &file, Some(id), true);
                                self.collect(dir, child, inner, &folder.join(&name))?;
                            }
                            None => {
                                let flat = folder.join(format!("{name}.rs"));
                                let nested = folder.join(&name).join("mod.rs");
                                let file = if dir.join(&flat).is_file() {
                                    flat
                                } else if dir.join(&nested).is_file() {
                                    nested
                                } else {
                                    return Err(format!(
                                        "module `{}` declared in {}: neither {} nor {}",
                                        name,
                                        self.modules[id].file.display(),
                                        flat.display(),
                                        nested.display()
                                    ));
                                };
                                self.load_file(dir, &file, path, Some(id))?;
                            }
                        }
                    }
                    other => collector.visit_item(other),
                }
            }
            let m = &mut self.modules[id];
            m.uses.extend(collector.uses);
            m.paths.extend(collector.paths);
            m.names.extend(collector.names);
            Ok(())
        }

        /// `segs`, written in module `from`, as a path from the crate root; `None` for a path
        /// outside the crate (another crate's, or a local name). The path of a `use` is
        /// resolved without the names of globs (`globs` false): a glob's own path would
        /// otherwise be looked up in the globs, itself among them.
        fn absolute(
            &self,
            from: usize,
            segs: &[String],
            depth: usize,
            globs: bool,
        ) -> Option<Vec<String>> {
            if depth > MAX_DEPTH || segs.is_empty() {
                return None;
            }
            let m = &self.modules[from];
            let first = segs[0].as_str();
            match first {
                "crate" => return Some(segs[1..].to_vec()),
                "self" => return Some([m.path.clone(), segs[1..].to_vec()].concat()),
                "super" => {
                    let mut at = from;
                    let mut k = 0;
                    while segs.get(k).is_some_and(|s| s == "super") {
                        at = self.modules[at].parent?;
                        k += 1;
                    }
                    return Some([self.modules[at].path.clone(), segs[k..].to_vec()].concat());
                }
                _ => {}
            }
            // A child module (`use child::X` in a `mod.rs`) or an item of this module.
            if m.children.contains_key(first) || m.defined.contains(first) {
                return Some([m.path.clone(), segs.to_vec()].concat());
            }
            // A name a `use` brought in (`use serde;` names another crate).
            if let Some(u) = m.uses.iter().find(|u| u.name.as_deref() == Some(first)) {
                if u.path.len() == 1 {
                    return None;
                }
                let mut abs = self.absolute(from, &u.path, depth + 1, false)?;
                abs.extend_from_slice(&segs[1..]);
                return Some(abs);
            }
            if !globs {
                return None;
            }
            // A name a glob brought in.
            for u in m.uses.iter().filter(|u| u.name.is_none()) {
                if let Some(g) = self.absolute(from, &u.path, depth + 1, false)
                    && let Some(gm) = self.module_at(&g)
                    && self.find_item(gm, first, depth + 1).is_some()
                {
                    return Some([g, segs.to_vec()].concat());
                }
            }
            None
        }

        /// The module at exactly `path`.
        fn module_at(&self, path: &[String]) -> Option<usize> {
            let mut m = 0;
            for s in path {
                m = *self.modules[m].children.get(s)?;
            }
            Some(m)
        }

        /// The module that defines `name` as seen from module `m` (following its `use`s and
        /// re-exports), or `None` if `m` does not know it.
        fn find_item(&self, m: usize, name: &str, depth: usize) -> Option<usize> {
            if depth > MAX_DEPTH {
                return None;
            }
            let module = &self.modules[m];
            if let Some(c) = module.children.get(name) {
                return Some(*c);
            }
            if module.defined.contains(name) {
                return Some(m);
            }
            for u in &module.uses {
                if u.name.as_deref() == Some(name) {
                    let abs = self.absolute(m, &u.path, depth + 1, false)?;
                    return self.locate(&abs, depth + 1);
                }
            }
            for u in module.uses.iter().filter(|u| u.name.is_none()) {
                if let Some(g) = self.absolute(m, &u.path, depth + 1, false)
                    && let Some(gm) = self.module_at(&g)
                    && let Some(t) = self.find_item(gm, name, depth + 1)
                {
                    return Some(t);
                }
            }
            None
        }

        /// The module that defines what the path from the root `abs` names: the deepest
        /// module on it, then the item after it followed to its definition.
        fn locate(&self, abs: &[String], depth: usize) -> Option<usize> {
            let mut m = 0;
            for s in abs {
                match self.modules[m].children.get(s) {
                    Some(c) => m = *c,
                    None => return Some(self.find_item(m, s, depth).unwrap_or(m)),
                }
            }
            Some(m)
        }

        fn is_within(&self, m: usize, ancestor: usize) -> bool {
            let mut at = Some(m);
            while let Some(a) = at {
                if a == ancestor {
                    return true;
                }
                at = self.modules[a].parent;
            }
            false
        }

        /// Every arrow between file modules: (from, to) -> an example `file: path`.
        fn arrows(&self) -> BTreeMap<(usize, usize), String> {
            let mut out = BTreeMap::new();
            for (id, m) in self.modules.iter().enumerate() {
                let from = m.file_module;
                let mut add = |to: usize, why: String| {
                    let to = self.modules[to].file_module;
                    if to != from {
                        out.entry((from, to)).or_insert(why);
                    }
                };
                for u in &m.uses {
                    let Some(abs) = self.absolute(id, &u.path, 0, false) else {
                        continue;
                    };
                    let Some(to) = self.locate(&abs, 0) else {
                        continue;
                    };
                    // A module's `pub use` of its own subtree is its index, unless the module
                    // itself uses the name.
                    let used_here = u.name.as_ref().is_some_and(|n| m.names.contains(n));
                    if u.public && to != id && self.is_within(to, id) && !used_here {
                        continue;
                    }
                    let what = u.path.join("::") + if u.name.is_none() { "::*" } else { "" };
                    add(to, format!("{}: use {what}", m.file.display()));
                }
                for p in &m.paths {
                    let Some(abs) = self.absolute(id, p, 0, true) else {
                        continue;
                    };
                    if let Some(to) = self.locate(&abs, 0) {
                        add(to, format!("{}: {}", m.file.display(), p.join("::")));
                    }
                }
            }
            out
        }

        /// At the level of file module `level`: the node of file module `m` (`level` itself, or
        /// the file module of its child on the way to `m`), `None` outside `level`'s subtree.
        fn node_at(&self, level: usize, m: usize) -> Option<usize> {
            let mut at = m;
            loop {
                if at == level {
                    return Some(level);
                }
                let parent = self.modules[at].parent?;
                if self.modules[parent].file_module == level {
                    return Some(self.modules[at].file_module);
                }
                at = parent;
            }
        }

        /// Every circle: at each level, the files that reach each other.
        pub fn circles(&self) -> Vec<Circle> {
            let arrows = self.arrows();
            let mut circles = Vec::new();
            let levels: BTreeSet<usize> = self.modules.iter().map(|m| m.file_module).collect();
            for level in levels {
                let mut edges: BTreeMap<(usize, usize), String> = BTreeMap::new();
                for ((a, b), why) in &arrows {
                    if let (Some(x), Some(y)) = (self.node_at(level, *a), self.node_at(level, *b))
                        && x != y
                    {
                        edges.entry((x, y)).or_insert_with(|| why.clone());
                    }
                }
                let nodes: BTreeSet<usize> = edges.keys().flat_map(|(a, b)| [*a, *b]).collect();
                let reach = |start: usize| -> BTreeSet<usize> {
                    let mut seen = BTreeSet::new();
                    let mut todo = vec![start];
                    while let Some(n) = todo.pop() {
                        for (a, b) in edges.keys() {
                            if *a == n && seen.insert(*b) {
                                todo.push(*b);
                            }
                        }
                    }
                    seen
                };
                let reaches: BTreeMap<usize, BTreeSet<usize>> =
                    nodes.iter().map(|n| (*n, reach(*n))).collect();
                let mut done = BTreeSet::new();
                for n in &nodes {
                    if done.contains(n) || !reaches[n].contains(n) {
                        continue;
                    }
                    let scc: BTreeSet<usize> = nodes
                        .iter()
                        .filter(|m| reaches[n].contains(m) && reaches[m].contains(n))
                        .copied()
                        .collect();
                    done.extend(scc.iter().copied());
                    let mut files: Vec<PathBuf> =
                        scc.iter().map(|m| self.modules[*m].file.clone()).collect();
                    files.sort();
                    let arrows = edges
                        .iter()
                        .filter(|((a, b), _)| scc.contains(a) && scc.contains(b))
                        .map(|((a, b), why)| {
                            (
                                self.modules[*a].file.clone(),
                                self.modules[*b].file.clone(),
                                why.clone(),
                            )
                        })
                        .collect();
                    circles.push(Circle { files, arrows });
                }
            }
            circles.sort_by_key(|c| c.id());
            circles
        }

        /// The arrows between top-level modules: module -> the modules it uses.
        pub fn top_level_arrows(&self) -> BTreeMap<String, BTreeSet<String>> {
            let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
            for name in self.modules[0].children.keys() {
                out.entry(name.clone()).or_default();
            }
            for (a, b) in self.arrows().keys() {
                let (Some(x), Some(y)) = (self.node_at(0, *a), self.node_at(0, *b)) else {
                    continue;
                };
                if x != y && x != 0 && y != 0 {
                    out.entry(self.modules[x].path[0].clone())
                        .or_default()
                        .insert(self.modules[y].path[0].clone());
                }
            }
            out
        }
    }

    /// The module map's rows, in order: (module, its "depends on" column).
    pub type Map = Vec<(String, BTreeSet<String>)>;

    /// The table of the doc comment `text` (`//! | module | owns | depends on |`): each row's
    /// module, and its dependencies, a comma-separated list of modules each with an optional
    /// note in parentheses (`experiment (its result types)`), or `-` for none.
    pub fn module_map(text: &str) -> Result<Map, String> {
        let rows: Vec<&str> = text
            .lines()
            .filter_map(|l| l.trim().strip_prefix("//!"))
            .map(str::trim)
            .filter(|l| l.starts_with('|'))
            .collect();
        let mut map = Map::new();
        let mut cols = None;
        for row in rows {
            let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
            if cells.first() == Some(&"module") {
                cols = cells.iter().position(|c| *c == "depends on");
                continue;
            }
            if cells
                .iter()
                .all(|c| c.chars().all(|ch| ch == '-' || ch == ':'))
            {
                continue;
            }
            let col = cols.ok_or("no `| module | ... | depends on |` header")?;
            let module = cells[0].trim_matches(|c| c == '[' || c == ']' || c == '`');
            let deps = cells
                .get(col)
                .ok_or(format!("row `{module}`: no column {col}"))?;
            let mut set = BTreeSet::new();
            if *deps != "-" {
                let mut depth = 0;
                let mut entries = vec![String::new()];
                for ch in deps.chars() {
                    match ch {
                        '(' => depth += 1,
                        ')' => depth -= 1,
                        ',' if depth == 0 => entries.push(String::new()),
                        _ if depth == 0 => entries.last_mut().unwrap().push(ch),
                        _ => {}
                    }
                }
                for e in entries {
                    let e = e.trim();
                    if e.is_empty() || !e.chars().all(|c| c.is_ascii_lowercase() || c == '_') {
                        return Err(format!(
                            "row `{module}`: `{deps}` is not a list of modules (`a, b (a note)`)"
                        ));
                    }
                    set.insert(e.to_string());
                }
            }
            map.push((module.to_string(), set));
        }
        if map.is_empty() {
            return Err("no module map".into());
        }
        Ok(map)
    }

    /// What is untrue of `map` for the code's `arrows`: a module missing from it or listed twice,
    /// an arrow it does not list, a dependency it lists that the code does not have, and a
    /// dependency on a module below in the table.
    pub fn check_map(map: &Map, arrows: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
        let mut problems = Vec::new();
        let order: BTreeMap<&str, usize> = map
            .iter()
            .enumerate()
            .map(|(k, (m, _))| (m.as_str(), k))
            .collect();
        if order.len() != map.len() {
            problems.push("a module is listed twice".into());
        }
        for m in arrows.keys() {
            if !order.contains_key(m.as_str()) {
                problems.push(format!("`{m}` is not in the map"));
            }
        }
        for (k, (m, deps)) in map.iter().enumerate() {
            let Some(used) = arrows.get(m) else {
                problems.push(format!("`{m}` is in the map, not in the crate"));
                continue;
            };
            for d in used.difference(deps) {
                let why = if order.get(d.as_str()).is_some_and(|&j| j > k) {
                    ", and it is below it in the table"
                } else {
                    ""
                };
                problems.push(format!(
                    "{m} -> {d}: the code has it, the map's row `{m}` does not list it{why}"
                ));
            }
            for d in deps.difference(used) {
                problems.push(format!(
                    "{m} -> {d}: the map lists it, the code has no such arrow"
                ));
            }
            for d in deps {
                if order.get(d.as_str()).is_some_and(|&j| j > k) {
                    problems.push(format!(
                        "{m} -> {d}: `{d}` is below `{m}` in the table (a module depends only \
                         on modules above it)"
                    ));
                }
            }
        }
        problems
    }
}
