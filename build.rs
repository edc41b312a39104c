//! Embeds the git revision and whether the tree was dirty into the binary, for run provenance.
use std::process::Command;

fn main() {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let rev = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
        .map(|s| !s.is_empty())
        .unwrap_or(false);
    println!("cargo:rustc-env=CELLSPH_GIT_REV={rev}");
    println!("cargo:rustc-env=CELLSPH_GIT_DIRTY={dirty}");
    // the files that change with the revision or the index; asked of git, since in a worktree
    // `.git` is a file (a path that does not exist would rerun this script on every build)
    for file in ["HEAD", "index"] {
        let path =
            git(&["rev-parse", "--git-path", file]).unwrap_or_else(|| format!(".git/{file}"));
        println!("cargo:rerun-if-changed={path}");
    }
}
