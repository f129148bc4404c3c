//! Records the git revision the binary was built from (checkpoints,
//! snapshots and generated reports store it), with `-dirty` when the code it
//! was built from had uncommitted changes.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    let revision = git(&["rev-parse", "--short=12", "HEAD"])
        .filter(|r| !r.is_empty())
        .unwrap_or_else(|| "unknown".to_string());
    // The code in the binary: a change anywhere else (docs, tests) does not
    // make it another program.
    let dirty = git(&[
        "status",
        "--porcelain",
        "--",
        "src",
        "Cargo.toml",
        "Cargo.lock",
        "build.rs",
    ])
    .is_some_and(|s| !s.is_empty());
    let suffix = if dirty && revision != "unknown" { "-dirty" } else { "" };
    println!("cargo:rustc-env=EJECTA_GIT_REVISION={revision}{suffix}");
    // A new commit moves HEAD or the branch it points to; an edit or a
    // commit of the code changes src/ or the index. Git names the files, so
    // that worktrees (where .git is a file) and packed refs are followed.
    let git_paths = ["HEAD", "index", "refs/heads", "packed-refs"]
        .map(|p| git(&["rev-parse", "--git-path", p]).unwrap_or_else(|| format!(".git/{p}")));
    for path in git_paths.iter().map(String::as_str).chain(["src"]) {
        if std::path::Path::new(path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
