//! Records, for the run manifest and every Parquet file: the git revision and whether the
//! checkout had uncommitted changes (if the source is a git checkout), and the rustc
//! version that builds it.
fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs/heads");
    println!("cargo:rerun-if-changed=.git/index");
    // Any edit under these makes the tree dirty: re-read its state.
    for dir in ["src", "Cargo.toml", "build.rs"] {
        println!("cargo:rerun-if-changed={dir}");
    }
    let run = |program: &str, args: &[&str]| {
        std::process::Command::new(program)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    if let Some(rev) = run("git", &["rev-parse", "--short=12", "HEAD"]).filter(|r| !r.is_empty()) {
        println!("cargo:rustc-env=KEDSWEEP_GIT_REVISION={rev}");
        if let Some(status) = run("git", &["status", "--porcelain", "--untracked-files=no"]) {
            println!("cargo:rustc-env=KEDSWEEP_GIT_DIRTY={}", !status.is_empty());
        }
    }
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    if let Some(version) = run(&rustc, &["--version"]) {
        println!("cargo:rustc-env=KEDSWEEP_RUSTC={version}");
    }
}
