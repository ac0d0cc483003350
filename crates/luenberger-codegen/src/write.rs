//! Atomic writes: everything is rendered first, each file goes to a temporary name in the output
//! directory and is renamed into place, and a failure removes what this run wrote.

use crate::error::CodegenError;
use crate::render::GeneratedFile;
use std::path::{Path, PathBuf};

/// Writes `files` under `dir` (created if missing). Without `force`, a directory that exists and
/// is not empty is refused before anything is written; with it, only the files generated are
/// replaced (others are left alone).
///
/// # Errors
/// [`CodegenError::OutputExists`] for a non-empty directory without `force`; [`CodegenError::Io`]
/// when the directory cannot be created or a file cannot be written (then the files this call had
/// already renamed into place are removed again, unless they replaced a file under `force`).
pub fn write_all(dir: &Path, files: &[GeneratedFile], force: bool) -> Result<Vec<PathBuf>, CodegenError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CodegenError::Io { path, source }
    };
    if dir.exists() {
        if !dir.is_dir() {
            return Err(CodegenError::Io {
                path: dir.to_path_buf(),
                source: std::io::Error::other("exists and is not a directory"),
            });
        }
        let non_empty = std::fs::read_dir(dir).map_err(io(dir))?.next().is_some();
        if non_empty && !force {
            return Err(CodegenError::OutputExists { path: dir.to_path_buf() });
        }
    } else {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let mut temps: Vec<(PathBuf, PathBuf)> = Vec::new();
    let cleanup = |temps: &[(PathBuf, PathBuf)]| {
        for (t, _) in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for f in files {
        let target = dir.join(&f.path);
        let parent = target.parent().unwrap_or(dir).to_path_buf();
        let file_name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let temp = parent.join(format!(".{file_name}.tmp-{}", std::process::id()));
        if let Err(e) = std::fs::create_dir_all(&parent) {
            cleanup(&temps);
            return Err(CodegenError::Io { path: parent, source: e });
        }
        if let Err(e) = std::fs::write(&temp, &f.contents) {
            let _ = std::fs::remove_file(&temp);
            cleanup(&temps);
            return Err(CodegenError::Io { path: temp, source: e });
        }
        temps.push((temp, target));
    }
    let mut done: Vec<PathBuf> = Vec::new();
    for (i, (temp, target)) in temps.iter().enumerate() {
        let existed = target.exists();
        if let Err(e) = std::fs::rename(temp, target) {
            cleanup(&temps[i..]);
            for p in &done {
                let _ = std::fs::remove_file(p);
            }
            return Err(CodegenError::Io { path: target.clone(), source: e });
        }
        if !existed {
            done.push(target.clone());
        }
    }
    Ok(temps.into_iter().map(|(_, t)| t).collect())
}
