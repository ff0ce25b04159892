//! The documentation held true to the code (README.md, docs/commands.md, docs/case-file.md).
//!
//! - Commands: every subcommand of `milank --help` has a section headed `## milank <name>` in
//!   docs/commands.md; every long flag its `milank <name> --help` prints is written in that
//!   section, and every flag written there is one of them (`--help` and `--version` aside).
//!   README.md names every subcommand, and its example commands use only real subcommands
//!   and their flags.
//! - Case files: every key written as `key = ...` (commented out or not) in the TOML blocks of
//!   docs/case-file.md, under its table's header, is accepted by the case reader in that
//!   table, and every key the reader accepts is written there
//!   ([`milank::case::case_tables`], the reader's own key lists); and the blocks read as
//!   cases (the element case with the optional tables, the state-vector case, and the
//!   tides case).
//! - Resource bounds: every row of README.md's table names a constant and states its value.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use milank::case::{Case, RunOverrides};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    let p = root().join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Standard output of `milank ARGS` (which must succeed).
fn milank(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args(args)
        .output()
        .expect("run milank");
    assert!(
        out.status.success(),
        "milank {args:?}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 help")
}

/// The subcommands listed under `Commands:` by `milank --help` (without `help`).
fn subcommands() -> Vec<String> {
    let help = milank(&["--help"]);
    let mut lines = help.lines().skip_while(|l| l.trim() != "Commands:").skip(1);
    let mut names = Vec::new();
    for l in lines.by_ref() {
        if l.trim().is_empty() {
            break;
        }
        // "  name  description"; a wrapped description is indented further.
        if l.starts_with("  ") && !l.starts_with("   ") {
            let name = l.split_whitespace().next().unwrap_or_default();
            if name != "help" {
                names.push(name.to_string());
            }
        }
    }
    assert!(names.len() >= 10, "commands parsed from --help: {names:?}");
    names
}

/// The long flags of the option lines of `milank CMD --help` (`--help`, `--version` left
/// out). Option lines are indented by at most 6 spaces (`  -h, --help`, `      --out <OUT>`);
/// descriptions, which may name other commands' flags, are indented further.
fn help_flags(cmd: &str) -> BTreeSet<String> {
    let help = milank(&[cmd, "--help"]);
    let mut flags = BTreeSet::new();
    let mut in_options = false;
    for l in help.lines() {
        if l.trim().is_empty() {
            continue;
        }
        if !l.starts_with(' ') {
            in_options = l.trim_end() == "Options:";
            continue;
        }
        let indent = l.len() - l.trim_start().len();
        if !in_options || indent > 6 {
            continue;
        }
        let mut t = l.trim_start();
        // A short form first: "-h, --help".
        let b = t.as_bytes();
        if b.len() > 4 && b[0] == b'-' && b[1].is_ascii_alphabetic() && &t[2..4] == ", " {
            t = &t[4..];
        }
        if let Some(rest) = t.strip_prefix("--") {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            if !name.is_empty() && name != "help" && name != "version" {
                flags.insert(name);
            }
        }
    }
    flags
}

/// Long flags written in a text: `--name` with a letter first, not part of a longer run of
/// dashes or of a word (`---` of a table, `a--b`).
fn written_flags(text: &str) -> BTreeSet<String> {
    let b = text.as_bytes();
    let mut flags = BTreeSet::new();
    let mut i = 0;
    while i + 2 < b.len() {
        let starts = b[i] == b'-'
            && b[i + 1] == b'-'
            && b[i + 2].is_ascii_lowercase()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'-'));
        if starts {
            let name: String = text[i + 2..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            i += 2 + name.len();
            let name = name.trim_end_matches('-').to_string();
            if name != "help" && name != "version" {
                flags.insert(name);
            }
        } else {
            i += 1;
        }
    }
    flags
}

/// The sections of docs/commands.md headed `## milank <name>`, each up to the next `## `.
fn command_sections(text: &str) -> BTreeMap<String, String> {
    let mut sections = BTreeMap::new();
    let mut current: Option<(String, String)> = None;
    for l in text.lines() {
        if l.starts_with("## ") {
            if let Some((name, body)) = current.take() {
                sections.insert(name, body);
            }
            if let Some(name) = l.strip_prefix("## milank ") {
                let name = name.trim().to_string();
                assert!(
                    !sections.contains_key(&name),
                    "two sections `## milank {name}`"
                );
                current = Some((name, String::new()));
            }
        } else if let Some((_, body)) = current.as_mut() {
            body.push_str(l);
            body.push('\n');
        }
    }
    if let Some((name, body)) = current {
        sections.insert(name, body);
    }
    sections
}

/// The fenced code blocks of a Markdown text with the given info string (`sh`, `toml`).
fn code_blocks(text: &str, lang: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    // Outside a fence: None; inside: Some(block), where the block is None for another language.
    let mut fence: Option<Option<String>> = None;
    for l in text.lines() {
        let t = l.trim_start();
        match (fence.take(), t.strip_prefix("```")) {
            (None, Some(info)) => fence = Some((info.trim() == lang).then(String::new)),
            (None, None) => {}
            (Some(block), Some(_)) => blocks.extend(block),
            (Some(mut block), None) => {
                if let Some(b) = block.as_mut() {
                    b.push_str(l);
                    b.push('\n');
                }
                fence = Some(block);
            }
        }
    }
    blocks
}

/// A command line of an example, `milank CMD ...` or `cargo run --release -- CMD ...`: the
/// command and the rest of the line after `milank ` (trailing `# comment` cut off).
fn example_command(line: &str) -> Option<(&str, &str)> {
    let line = line.split(" #").next().unwrap_or_default().trim();
    let rest = line
        .strip_prefix("cargo run --release -- ")
        .or_else(|| line.strip_prefix("milank "))?;
    Some((rest.split_whitespace().next().unwrap_or_default(), rest))
}

/// A section's text with the example command lines of other commands left out (an
/// `insolation` section may show the `run` that makes its input).
fn own_lines(section: &str, cmd: &str) -> String {
    section
        .lines()
        .filter_map(|l| match example_command(l) {
            Some((c, rest)) if c == cmd => Some(rest),
            Some(_) => None,
            None => Some(l),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_command_has_its_section_with_exactly_its_flags() {
    let commands = subcommands();
    let doc = read("docs/commands.md");
    let sections = command_sections(&doc);
    let mut problems = Vec::new();
    for cmd in &commands {
        let Some(section) = sections.get(cmd) else {
            problems.push(format!("docs/commands.md: no section `## milank {cmd}`"));
            continue;
        };
        let help = help_flags(cmd);
        assert!(
            !help.is_empty(),
            "no flags parsed from `milank {cmd} --help`"
        );
        let written = written_flags(&own_lines(section, cmd));
        for f in help.difference(&written) {
            problems.push(format!(
                "docs/commands.md, `## milank {cmd}`: --{f} (in `milank {cmd} --help`) is not written"
            ));
        }
        for f in written.difference(&help) {
            problems.push(format!(
                "docs/commands.md, `## milank {cmd}`: --{f} is not a flag of `milank {cmd} --help`"
            ));
        }
    }
    for name in sections.keys() {
        if !commands.contains(name) {
            problems.push(format!(
                "docs/commands.md: section `## milank {name}`, but `milank --help` has no such command"
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn readme_and_commands_doc_name_every_command() {
    let readme = read("README.md");
    let doc = read("docs/commands.md");
    let mut problems = Vec::new();
    for cmd in subcommands() {
        if !readme.contains(&format!("milank {cmd} ")) {
            problems.push(format!("README.md does not name `milank {cmd}`"));
        }
        if !doc.contains(&format!("milank {cmd}")) {
            problems.push(format!("docs/commands.md does not name `milank {cmd}`"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn readme_example_commands_use_real_commands_and_flags() {
    let commands = subcommands();
    let mut flags: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for file in ["README.md", "docs/commands.md"] {
        for block in code_blocks(&read(file), "sh") {
            for line in block.lines() {
                let Some((cmd, rest)) = example_command(line) else {
                    continue;
                };
                let line = line.trim();
                if !commands.iter().any(|c| c == cmd) {
                    problems.push(format!("{file}: `{line}`: no command `{cmd}`"));
                    continue;
                }
                seen.insert((file, cmd.to_string()));
                let known = flags
                    .entry(cmd.to_string())
                    .or_insert_with(|| help_flags(cmd));
                for f in written_flags(rest).difference(known) {
                    problems.push(format!(
                        "{file}: `{line}`: --{f} is not a flag of `milank {cmd}`"
                    ));
                }
            }
        }
    }
    for cmd in &commands {
        if !seen.contains(&("README.md", cmd.clone())) {
            problems.push(format!("README.md: no example of `milank {cmd}`"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The keys written in the TOML blocks of docs/case-file.md, per table (as
/// [`milank::case::case_tables`] names them): `key = ...` lines, commented out or not, and
/// sub-table headers as keys of their parent table.
fn documented_keys(blocks: &[String]) -> BTreeMap<String, BTreeSet<String>> {
    let mut doc: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    doc.entry(String::new()).or_default();
    for block in blocks {
        let states_case = block.lines().any(|l| l.trim() == "[states]");
        let tides_case = is_tides_block(block);
        let run_tides = is_run_tides_block(block);
        // A tides case's own tables (`[star]`, `[[body]]` and their `tides`) are named
        // `tides.star`, ... as `case_tables` names them; `[tides]` itself is `tides`.
        let rename = |p: &str| -> String {
            if run_tides && (p == "tides" || p == "body.tides" || p == "star.tides") {
                format!("run_{p}")
                    .replace("run_body.tides", "run_tides.body.tides")
                    .replace("run_star.tides", "run_tides.star.tides")
            } else if p == "body" && states_case {
                "states.body".to_string()
            } else if tides_case && !p.is_empty() && p != "tides" {
                format!("tides.{p}")
            } else {
                p.to_string()
            }
        };
        let mut table = String::new();
        for line in block.lines() {
            let t = line.trim();
            if t.starts_with('[') {
                let header = t.split('#').next().unwrap_or_default().trim();
                let path = header.trim_matches(|c| c == '[' || c == ']').trim();
                table = rename(path);
                let (parent, key) = match path.rsplit_once('.') {
                    Some((p, k)) => (p.to_string(), k.to_string()),
                    None => (String::new(), path.to_string()),
                };
                let parent = if run_tides && path == "body.tides" {
                    "run_tides.body".to_string()
                } else if run_tides && path == "star.tides" {
                    "run_tides.star".to_string()
                } else {
                    rename(&parent)
                };
                doc.entry(parent).or_default().insert(key);
                doc.entry(table.clone()).or_default();
                continue;
            }
            // `key = value`, or `# key = value` (an optional key); not comment prose.
            let code = t.strip_prefix('#').map(str::trim_start).unwrap_or(t);
            let key: String = if let Some(q) = code.strip_prefix('"') {
                match q.split_once('"') {
                    Some((k, after)) if after.trim_start().starts_with('=') => k.to_string(),
                    _ => continue,
                }
            } else {
                let k: String = code
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let after = &code[k.len()..];
                if k.is_empty()
                    || !k.starts_with(|c: char| c.is_ascii_alphabetic())
                    || !after.trim_start().starts_with('=')
                {
                    continue;
                }
                k
            };
            doc.entry(table.clone()).or_default().insert(key);
        }
    }
    doc
}

/// Whether a TOML block of docs/case-file.md is a tides case (it has `[tides]` and its own
/// `[[body]]`).
fn is_tides_block(block: &str) -> bool {
    block.lines().any(|l| l.trim().starts_with("[tides]")) && !is_run_tides_block(block)
}

/// Whether a TOML block of docs/case-file.md is the tide of a run case: `[tides]` and
/// `[body.tides]` without a `[[body]]` of its own (it is read on top of the element case).
fn is_run_tides_block(block: &str) -> bool {
    let has = |h: &str| block.lines().any(|l| l.trim().starts_with(h));
    has("[tides]") && has("[body.tides]") && !has("[[body]]")
}

fn is_mode_label(k: &str) -> bool {
    k.len() >= 2
        && (k.starts_with('g') || k.starts_with('s'))
        && k[1..].parse::<usize>().is_ok_and(|i| i >= 1)
}

#[test]
fn case_file_doc_names_exactly_the_keys_the_reader_accepts() {
    let blocks = code_blocks(&read("docs/case-file.md"), "toml");
    assert!(
        blocks.len() >= 5,
        "TOML blocks in docs/case-file.md: {}",
        blocks.len()
    );
    let doc = documented_keys(&blocks);
    let tables = milank::case::case_tables();
    let mut problems = Vec::new();
    for (table, accepted) in &tables {
        let shown = if table.is_empty() {
            "the top level".to_string()
        } else {
            format!("[{table}]")
        };
        let Some(written) = doc.get(*table) else {
            problems.push(format!("docs/case-file.md: no TOML block shows {shown}"));
            continue;
        };
        if accepted.is_empty() {
            // Keys of the user's choosing: one example, of the right form.
            if written.is_empty() {
                problems.push(format!("docs/case-file.md: {shown} has no example key"));
            }
            if *table == "compare.mode_frequency_rel_tol" {
                for k in written.iter().filter(|k| !is_mode_label(k)) {
                    problems.push(format!(
                        "docs/case-file.md: {shown}: `{k}` is not a mode label"
                    ));
                }
            }
            continue;
        }
        for k in accepted.iter().filter(|k| !written.contains(**k)) {
            problems.push(format!(
                "docs/case-file.md: {shown}: the reader accepts `{k}`, the document does not show it"
            ));
        }
        for k in written.iter().filter(|k| !accepted.contains(&k.as_str())) {
            problems.push(format!(
                "docs/case-file.md: {shown}: `{k}` is not a key the reader accepts there (it accepts {})",
                accepted.join(", ")
            ));
        }
    }
    for table in doc.keys() {
        if !tables.iter().any(|(t, _)| t == table) {
            problems.push(format!(
                "docs/case-file.md: [{table}] is not a table of a case file"
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn case_file_doc_blocks_read_as_cases() {
    let blocks = code_blocks(&read("docs/case-file.md"), "toml");
    let has = |b: &String, h: &str| b.lines().any(|l| l.trim().starts_with(h));
    // The tides case reads as one on its own.
    let tides = blocks
        .iter()
        .find(|b| is_tides_block(b))
        .expect("a block with [tides]");
    let tides_case = milank::case::tides::TideCase::from_str(
        tides,
        &root().join("validation/cases/docs_tides_case.toml"),
        &Default::default(),
    )
    .unwrap_or_else(|e| panic!("docs/case-file.md, the tides case:\n{tides}\n{e}"));
    assert_eq!(tides_case.planet_name, "d");
    let blocks: Vec<String> = blocks.into_iter().filter(|b| !is_tides_block(b)).collect();
    let element = blocks
        .iter()
        .find(|b| has(b, "[star]"))
        .expect("a block with [star]");
    let states = blocks
        .iter()
        .find(|b| has(b, "[states]"))
        .expect("a block with [states]");
    // The optional tables on top of the element case.
    let mut text = element.clone();
    for b in blocks.iter().filter(|b| *b != element && *b != states) {
        text.push('\n');
        text.push_str(b);
    }
    // A case path two levels down, as the shipped cases, so `../../data/...` resolves.
    let path = root().join("validation/cases/docs_case_file.toml");
    let read_case = |text: &str, path: &Path| {
        Case::from_str(text, path, &RunOverrides::default())
            .unwrap_or_else(|e| panic!("docs/case-file.md, read as a case:\n{text}\n{e}"))
    };
    let case = read_case(&text, &path);
    assert!(case.compare.is_some() && case.insolation.is_some() && case.vplanet.is_some());
    assert!(case.system.bodies[0].spin.is_some());
    assert!(
        case.tides.is_some(),
        "the run-case [tides] block reads as the tide of body b"
    );
    // The state-vector block with a name and the element block's [run].
    let run_at = element.find("\n[run]").expect("[run] in the element block");
    let text = format!(
        "name = \"docs: state vectors\"\n{states}\n{}",
        &element[run_at..]
    );
    let case = read_case(&text, &path);
    assert!(case.system.star_state.is_some());
    assert!(case.system.bodies.len() > 1);
}

/// A byte count as README.md writes it (`1 MiB`, `4 GiB`).
fn bytes_text(b: f64) -> String {
    let gib = b / 1024f64.powi(3);
    if gib >= 1.0 {
        format!("{gib} GiB")
    } else {
        format!("{} MiB", b / 1024f64.powi(2))
    }
}

#[test]
fn readme_states_every_resource_bound_with_its_value() {
    // The table of README.md "Resource bounds": each row's bound is the constant it names.
    use milank::system::limits;
    let want: Vec<(&str, String)> = vec![
        (
            "io::MAX_CASE_BYTES",
            bytes_text(milank::io::MAX_CASE_BYTES as f64),
        ),
        (
            "io::MAX_CSV_BYTES",
            bytes_text(milank::io::MAX_CSV_BYTES as f64),
        ),
        (
            "io::MAX_TABLE_BYTES",
            bytes_text(milank::io::MAX_TABLE_BYTES as f64),
        ),
        (
            "io::MAX_SUMMARY_BYTES",
            bytes_text(milank::io::MAX_SUMMARY_BYTES as f64),
        ),
        (
            "simulate::MAX_OUTPUT_BYTES",
            bytes_text(milank::simulate::MAX_OUTPUT_BYTES),
        ),
        (
            "system::limits::MAX_OUTPUT_ROWS",
            format!("{:e}", limits::MAX_OUTPUT_ROWS),
        ),
        ("system::MAX_BODIES", milank::system::MAX_BODIES.to_string()),
        (
            "system::limits::A_AU",
            limits::A_AU.allowed.split(" (").next().unwrap().into(),
        ),
        (
            "system::limits::RADIUS_REARTH",
            limits::RADIUS_REARTH.allowed.into(),
        ),
        (
            "spin::MAX_ALPHA_OVER_SPIN",
            format!("{:e}", milank::spin::MAX_ALPHA_OVER_SPIN),
        ),
        ("grid::MAX_POINTS", milank::grid::MAX_POINTS.to_string()),
        (
            "analysis::sweep::MAX_POINTS",
            milank::analysis::sweep::MAX_POINTS.to_string(),
        ),
        (
            "analysis::sweep_sample::MAX_DRAWS",
            milank::analysis::sweep_sample::MAX_DRAWS.to_string(),
        ),
        (
            "analysis::insolation::MAX_FIELD_VALUES",
            milank::analysis::insolation::MAX_FIELD_VALUES.to_string(),
        ),
        (
            "milank_cli::app::sweep::MAX_THREADS_PER_CORE",
            format!("{} per core", milank_cli::app::sweep::MAX_THREADS_PER_CORE),
        ),
    ];
    let readme = read("README.md");
    let section = readme
        .split("## Resource bounds")
        .nth(1)
        .expect("README.md has a Resource bounds section");
    let section = section.split("\n## ").next().unwrap();
    let rows: Vec<Vec<&str>> = section
        .lines()
        .filter(|l| l.starts_with('|') && !l.starts_with("|---") && !l.starts_with("| What"))
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    for (name, value) in &want {
        let row = rows
            .iter()
            .find(|r| r.get(2) == Some(&format!("`{name}`").as_str()))
            .unwrap_or_else(|| panic!("README.md Resource bounds: no row for {name}"));
        assert_eq!(row[1], value.as_str(), "README.md row of {name}");
    }
    assert_eq!(
        rows.len(),
        want.len(),
        "a row of README.md names no constant the test checks"
    );
}

#[test]
fn case_file_doc_shows_exactly_the_sampling_keys() {
    // The sampling block (fenced `toml sweep`, so not read as a case) against the reader's
    // key lists of `[sample]`, `[[sample.key]]`, `[[sample.posterior]]` and `[stats]`.
    use milank::case::sweep_sample as ss;
    let blocks = code_blocks(&read("docs/case-file.md"), "toml sweep");
    assert_eq!(blocks.len(), 1, "one sampling block in docs/case-file.md");
    let doc = documented_keys(&blocks);
    let split = |hint: &'static str| -> BTreeSet<String> {
        hint.split([',', '|', '+'])
            .map(|k| k.trim().to_string())
            .filter(|k| !k.is_empty())
            .collect()
    };
    for (table, hint) in [
        ("sample", ss::SAMPLE_KEYS),
        ("sample.key", ss::SAMPLE_KEY_KEYS),
        ("sample.posterior", ss::POSTERIOR_KEYS),
        ("stats", ss::STATS_KEYS),
    ] {
        assert_eq!(
            doc.get(table).cloned().unwrap_or_default(),
            split(hint),
            "docs/case-file.md, [{table}]"
        );
    }
    // The block is valid TOML.
    let t: toml::Table = toml::from_str(&blocks[0]).unwrap();
    assert_eq!(t["sample"]["draws"].as_integer(), Some(200));
}
