//! `milank import VPL_IN --out CASE.toml [--drop-unsupported] [--force]`: a VPLanet run's
//! input files (`vpl.in` and the body files it names, found beside it) as a milank case
//! ([`milank::case::vplanet`]).

use std::path::{Path, PathBuf};

use milank::case::vplanet::{import, HEADER};
use milank::error::{Error, Result};

/// Arguments of `import`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// VPLanet primary input file (`vpl.in`); its `saBodyFiles` are read from its folder.
    pub vpl_in: PathBuf,
    /// The case file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Import without the modules and options milank does not model (they are listed).
    #[arg(long)]
    pub drop_unsupported: bool,
    /// Replace CASE.toml even if milank did not write it.
    #[arg(long)]
    pub force: bool,
}

/// Runs `import`.
pub fn execute(a: Args) -> Result<()> {
    let res = import(&a.vpl_in, a.drop_unsupported).map_err(|e| match e {
        Error::Config { file, key, message } if key == "saModules / options" => Error::Config {
            file,
            key,
            message: message.replace(
                "(import with dropping allowed to run without them)",
                "(--drop-unsupported imports without them)",
            ),
        },
        other => other,
    })?;
    refuse_an_input(&a.out, &res.inputs)?;
    check_target(&a.out, a.force)?;
    write_atomic(&a.out, res.toml.as_bytes())?;
    for d in &res.dropped {
        let f = d
            .file
            .file_name()
            .map(|s| s.to_string_lossy())
            .unwrap_or_default();
        eprintln!("milank: dropped {f}: {} ({})", d.item, d.lost);
    }
    eprintln!(
        "milank: {} imported to {}{}",
        res.system_name,
        a.out.display(),
        if res.dropped.is_empty() {
            String::new()
        } else {
            format!(" without {} unsupported item(s)", res.dropped.len())
        }
    );
    Ok(())
}

/// An existing `out` is replaced only when milank wrote it (its first line is the import
/// header) or with `--force`.
/// `--out` must be none of the files read (the VPLanet input and its body files), even
/// with `--force`: writing it would destroy the run being imported.
fn refuse_an_input(out: &Path, inputs: &[PathBuf]) -> Result<()> {
    let same = |p: &Path| match (out.canonicalize(), p.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    match inputs.iter().find(|p| same(p)) {
        Some(p) => Err(Error::Usage(format!(
            "--out {}: that is {}, an input of the import; it is never overwritten, even with \
             --force (choose another file)",
            out.display(),
            p.display()
        ))),
        None => Ok(()),
    }
}

fn check_target(out: &Path, force: bool) -> Result<()> {
    if !out.exists() || force {
        return Ok(());
    }
    let first = std::fs::read_to_string(out)
        .ok()
        .and_then(|t| t.lines().next().map(String::from));
    if first.as_deref() == Some(HEADER) {
        return Ok(());
    }
    Err(Error::Usage(format!(
        "--out {}: the file exists and milank did not write it (--force replaces it)",
        out.display()
    )))
}

/// Writes `bytes` to a temporary sibling and renames it onto `out` (never half a file).
fn write_atomic(out: &Path, bytes: &[u8]) -> Result<()> {
    let name = out
        .file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = out.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let io = |path: &Path, e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, out).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(out, e)
    })
}
