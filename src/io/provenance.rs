//! Where an output came from: milank's version and the git commit of its source tree.

/// The git commit of the source tree milank was built from, when `git` finds one.
pub fn git_commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

/// milank's version (Cargo.toml).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
