//! The binary's build identity: a SHA-256 over the workspace's Rust sources (the binary's `src/`
//! and every crate's), manifests, build scripts and Cargo.lock, which decide what the binary
//! computes, so that a campaign never resumes or merges across builds that could compute
//! different rows. The binary passes it down to the campaign runner (`canopy_campaign::Build`).
//! Works from a tarball; the git commit is added as information when `git` can tell it.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Command;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn main() {
    // the workspace root: the root package's directory, or the parent of the Python package's
    // (python/, which builds with this script too, so that it records the same build)
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let root = match manifest.join("crates").is_dir() {
        true => manifest,
        false => manifest.parent().map(Path::to_path_buf).unwrap_or(manifest),
    };
    let mut files: Vec<PathBuf> = ["Cargo.toml", "Cargo.lock"]
        .iter()
        .map(|f| root.join(f))
        .filter(|p| p.is_file())
        .collect();
    if root.join("build.rs").is_file() {
        files.push(root.join("build.rs"));
    }
    let mut crate_dirs: Vec<PathBuf> = vec![root.clone()];
    if let Ok(entries) = std::fs::read_dir(root.join("crates")) {
        crate_dirs.extend(entries.flatten().map(|e| e.path()).filter(|p| p.is_dir()));
    }
    for d in &crate_dirs {
        if d != &root {
            for f in ["Cargo.toml", "build.rs"] {
                if d.join(f).is_file() {
                    files.push(d.join(f));
                }
            }
        }
        rust_files(&d.join("src"), &mut files);
    }
    let mut rel: Vec<(String, PathBuf)> = files
        .into_iter()
        .map(|p| {
            let r = p.strip_prefix(&root).unwrap_or(&p).to_string_lossy();
            (r.replace('\\', "/"), p)
        })
        .collect();
    rel.sort();
    rel.dedup_by(|a, b| a.0 == b.0);
    let mut h = Sha256::new();
    for (name, path) in &rel {
        let bytes = std::fs::read(path).unwrap_or_default();
        h.update(name.as_bytes());
        h.update([0]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=CANOPY_BUILD_SOURCE_SHA256={hex}");
    println!("cargo:rustc-env=CANOPY_BUILD_SOURCE_FILES={}", rel.len());
    for watched in ["Cargo.toml", "Cargo.lock", "build.rs", "src", "crates"] {
        let p = root.join(watched);
        if p.exists() {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
    // the commit, as information only (a tarball has none)
    let git = |args: &[&str]| -> Option<String> {
        let out = Command::new("git")
            .arg("-C")
            .arg(&root)
            .args(args)
            .output()
            .ok()?;
        let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
        (out.status.success() && !s.is_empty()).then_some(s)
    };
    if let Some(commit) = git(&["rev-parse", "HEAD"]) {
        println!("cargo:rustc-env=CANOPY_GIT_COMMIT={commit}");
        // rerun when HEAD moves, so the commit is not stale
        let mut watch = vec!["HEAD".to_string()];
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watch.push(r);
        }
        watch.push("packed-refs".into());
        for w in watch {
            if let Some(p) = git(&["rev-parse", "--path-format=absolute", "--git-path", &w])
                && Path::new(&p).exists()
            {
                println!("cargo:rerun-if-changed={p}");
            }
        }
    }
}
