//! Build information for `provenance.json` (src/experiment/output/provenance.rs): the git commit
//! of the source tree and whether it had uncommitted changes, and the build profile. Where git or
//! the repository is missing (a source package), "unknown".

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    // Rerun when the commit or the sources change (so that "dirty" is the tree that was built).
    for path in [
        ".git/HEAD",
        ".git/index",
        "src",
        "Cargo.toml",
        "assets",
        "build.rs",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    // `--no-optional-locks`: `git status` would otherwise refresh and rewrite .git/index, which
    // is watched above, so the next build (e.g. the Python extension's after `cargo build`)
    // would run this script again and recompile the library for nothing.
    let dirty = match git(&[
        "--no-optional-locks",
        "status",
        "--porcelain",
        "--untracked-files=no",
    ]) {
        Some(s) => (!s.is_empty()).to_string(),
        None => "unknown".into(),
    };
    println!("cargo:rustc-env=VISUOMOTOR_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=VISUOMOTOR_GIT_DIRTY={dirty}");
    let profile = std::env::var("PROFILE").unwrap_or_else(|_| "unknown".into());
    println!("cargo:rustc-env=VISUOMOTOR_BUILD_PROFILE={profile}");
}
