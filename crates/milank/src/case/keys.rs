//! Case keys by path: `star.<key>`, `star.tides.<key>` (the `[star.tides]` of a run case),
//! `run.<key>`, `body.<name>.<key>`, `body.<name>.spin.<key>` and `body.<name>.tides.<key>`
//! (the `[body.tides]` of a run case with `[tides]`) resolved against a case's TOML table
//! and set there. Used by
//! `milank sweep` (axes and `[set]`) and by `--set KEY=VALUE` of `run`, `map` and `compare`.
//!
//! A key the case does not have is refused with the nearest valid key; setting one of a set
//! of alternatives (`mass_mearth | mass_mjup | mass_msun`, `psi_plus_longa_deg |
//! precession_angle_deg | pole_ra_deg + pole_dec_deg`) removes the others from its table.
//! The value is then read and checked by the case reader like any other.

use super::body::{BODY_KEYS, RUN_KEYS, SPIN_KEYS, STATE_BODY_KEYS};
use super::reader::edit_distance;

/// Keys of the tables that take no number (refused as sweep axes).
const NOT_NUMERIC: [&str; 10] = [
    "name",
    "gr",
    "force_eq_spin",
    "spin",
    "row",
    "model",
    "plane",
    "elements",
    "nbody_output",
    "nbody_map",
];

/// Keys of `[star]`.
pub(super) const STAR_KEYS: &str = "mass_msun, luminosity_lsun";

/// Every table of a case file with the keys the case reader accepts in it, read from the
/// reader's own key lists (the lists its "unknown key" check uses), so that documentation can
/// be checked against the reader (`tests/docs.rs` holds `docs/case-file.md` to it).
///
/// Tables are named by their TOML path: `""` is the top level, `"body"` the `[[body]]`
/// tables of an element case and `"states.body"` those of a state-vector case (`[states]`),
/// `"body.spin"` their `[body.spin]`. A sub-table is among its parent's keys (`star` at the
/// top level, `spin` in `body`). Two tables take keys of the user's choosing and are listed
/// with none: `compare.mode_frequency_rel_tol` (mode labels `g1`, `s2`, ...) and
/// `vplanet.output_order` (body names). A tides case (a top-level `[tides]`,
/// [`super::tides`]) has its own `[star]`, `[[body]]` and their `tides` sub-tables, named
/// here `tides.star`, `tides.body`, `tides.star.tides` and `tides.body.tides` (its top-level
/// keys are among the top level's); `tides` is its `[tides]` table. A run case with a tide
/// (`[tides]` beside `[run]`, [`super::tides::RunTides`]) names its `[tides]` `run_tides`
/// and its `[body.tides]` `run_tides.body.tides` (the one key it adds to a `[[body]]`,
/// `tides`, is `run_tides.body`'s), its `[star.tides]` `run_tides.star.tides` (a key of
/// `run_tides.star`).
pub fn case_tables() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![
        ("", keys_of(super::ROOT_KEYS)),
        ("star", keys_of(STAR_KEYS)),
        ("body", keys_of(BODY_KEYS)),
        ("states", keys_of(super::states::STATES_KEYS)),
        ("states.body", keys_of(STATE_BODY_KEYS)),
        ("body.spin", keys_of(SPIN_KEYS)),
        ("run", keys_of(RUN_KEYS)),
        ("insolation", keys_of(super::insolation::KEYS)),
        ("compare", keys_of(super::compare::COMPARE_KEYS)),
        ("compare.mode_frequency_rel_tol", Vec::new()),
        ("compare.ll2", keys_of(super::compare::MODEL_KEYS)),
        ("compare.rd4", keys_of(super::compare::MODEL_KEYS)),
        ("vplanet", keys_of(super::vplanet::LAYOUT_KEYS)),
        ("vplanet.output_order", Vec::new()),
        ("tides", keys_of(super::tides::TIDES_KEYS)),
        ("tides.star", keys_of(super::tides::STAR_KEYS)),
        ("tides.body", keys_of(super::tides::BODY_KEYS)),
        ("tides.star.tides", keys_of(super::tides::BODY_TIDE_KEYS)),
        ("tides.body.tides", keys_of(super::tides::BODY_TIDE_KEYS)),
        ("run_tides", keys_of(super::tides::RUN_TIDES_KEYS)),
        ("run_tides.body", vec!["tides"]),
        (
            "run_tides.body.tides",
            keys_of(super::tides::RUN_BODY_TIDE_KEYS),
        ),
        ("run_tides.star", vec!["tides"]),
        (
            "run_tides.star.tides",
            keys_of(super::tides::RUN_STAR_TIDE_KEYS),
        ),
    ]
}

/// A resolved case key: where in the case table it lives.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Target {
    Star(String),
    /// A key of `[star.tides]` (a run case's star tide).
    StarTides(String),
    Run(String),
    Body {
        index: usize,
        table: BodyTable,
        key: String,
    },
}

/// The table of a body a key lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BodyTable {
    /// `[[body]]` itself.
    Main,
    /// `[body.spin]`.
    Spin,
    /// `[body.tides]` of a run case with `[tides]` (docs/case-file.md, "Spin runs with tides").
    Tides,
}

impl BodyTable {
    /// The sub-table's name in `[[body]]` (None for the body's own table).
    fn name(self) -> Option<&'static str> {
        match self {
            BodyTable::Main => None,
            BodyTable::Spin => Some("spin"),
            BodyTable::Tides => Some("tides"),
        }
    }
}

/// The allowed keys of a hint list ("a, b | c, d + e").
fn keys_of(hint: &str) -> Vec<&str> {
    hint.split([',', '|', '+'])
        .map(str::trim)
        .filter(|k| !k.is_empty())
        .collect()
}

/// The alternatives of `key` in a hint list: the keys joined to it by `|` (and their `+`
/// partners).
fn alternatives<'h>(hint: &'h str, key: &str) -> Vec<&'h str> {
    for group in hint.split(',') {
        let alts: Vec<&str> = group.split('|').map(str::trim).collect();
        if alts.len() > 1 && alts.iter().any(|a| a.split('+').any(|k| k.trim() == key)) {
            return alts
                .iter()
                .filter(|a| !a.split('+').any(|k| k.trim() == key))
                .flat_map(|a| a.split('+').map(str::trim))
                .collect();
        }
    }
    Vec::new()
}

/// The nearest of `candidates` to `k` (within a third of its length), for a message.
fn nearest<'c>(k: &str, candidates: &[&'c str]) -> Option<&'c str> {
    candidates
        .iter()
        .map(|c| (edit_distance(&k.to_lowercase(), &c.to_lowercase()), *c))
        .filter(|(d, _)| *d <= (k.len() / 3).max(2))
        .min()
        .map(|(_, c)| c)
}

fn body_tables(root: &toml::Table) -> Vec<(&str, &toml::Table)> {
    match root.get("body") {
        Some(toml::Value::Array(a)) => a
            .iter()
            .filter_map(|v| v.as_table())
            .filter_map(|t| t.get("name").and_then(|n| n.as_str()).map(|n| (n, t)))
            .collect(),
        _ => Vec::new(),
    }
}

/// Which keys a value may be given for: every key of the table but sub-tables (and, for a
/// sweep axis, only those that take a number).
#[derive(Clone, Copy)]
struct Settable {
    numeric_only: bool,
}

impl Settable {
    fn allows(self, k: &str) -> bool {
        k != "spin"
            && k != "tides"
            && k != "name"
            && !(self.numeric_only && NOT_NUMERIC.contains(&k))
    }

    /// `k` if it is one of `allowed` and settable; otherwise why not, naming the nearest
    /// settable key (`prefix` is the key's table, as the user writes it).
    fn pick(self, prefix: &str, k: &str, allowed: &[&str]) -> std::result::Result<String, String> {
        if allowed.contains(&k) && self.allows(k) {
            return Ok(k.to_string());
        }
        if allowed.contains(&k) {
            return Err(if self.numeric_only {
                format!("`{prefix}{k}` does not take a number: a sweep varies numbers")
            } else {
                format!("`{prefix}{k}` cannot be set this way")
            });
        }
        let ok: Vec<&str> = allowed.iter().copied().filter(|a| self.allows(a)).collect();
        Err(match nearest(k, &ok) {
            Some(n) => format!("`{prefix}{k}` is not a case key; did you mean `{prefix}{n}`?"),
            None => format!(
                "`{prefix}{k}` is not a case key (keys there: {})",
                ok.join(", ")
            ),
        })
    }
}

/// Resolves a sweep key against a case table, or says why not (naming the nearest valid
/// key).
pub(crate) fn resolve(
    root: &toml::Table,
    key: &str,
    numeric_only: bool,
) -> std::result::Result<Target, String> {
    let rules = Settable { numeric_only };
    if let Some(k) = key.strip_prefix("star.tides.") {
        let has = root
            .get("star")
            .and_then(|s| s.get("tides"))
            .is_some_and(|t| t.is_table());
        if !has {
            return Err(format!(
                "`{key}`: the case has no [star.tides] table (the star's tide of a run case \
                 under RD4) to set it in"
            ));
        }
        return rules
            .pick("star.tides.", k, &keys_of(super::tides::RUN_STAR_TIDE_KEYS))
            .map(Target::StarTides);
    }
    if let Some(k) = key.strip_prefix("star.") {
        if root.contains_key("states") {
            return Err("a state-vector case takes the star from [states]: no star.* keys".into());
        }
        return rules
            .pick("star.", k, &keys_of(STAR_KEYS))
            .map(Target::Star);
    }
    if let Some(k) = key.strip_prefix("run.") {
        return rules.pick("run.", k, &keys_of(RUN_KEYS)).map(Target::Run);
    }
    let Some(rest) = key.strip_prefix("body.") else {
        let first = key.split('.').next().unwrap_or(key);
        let hint = nearest(first, &["star", "run", "body"])
            .map(|n| format!("; did you mean `{n}.`?"))
            .unwrap_or_default();
        return Err(format!(
            "`{key}` is not a case key: keys start with star., run. or body.<name>.{hint}"
        ));
    };
    resolve_body_key(root, key, rest, rules)
}

/// Resolves `body.<name>.<key>` (`rest` is the key after `body.`): the body named by the
/// longest matching name, then its key or its `spin.` key.
fn resolve_body_key(
    root: &toml::Table,
    key: &str,
    rest: &str,
    rules: Settable,
) -> std::result::Result<Target, String> {
    let bodies = body_tables(root);
    let found = bodies
        .iter()
        .enumerate()
        .filter(|(_, (n, _))| rest.starts_with(&format!("{n}.")))
        .max_by_key(|(_, (n, _))| n.len());
    let Some((index, (name, bt))) = found else {
        let names: Vec<&str> = bodies.iter().map(|b| b.0).collect();
        let given = rest.split('.').next().unwrap_or(rest);
        let hint = nearest(given, &names)
            .map(|n| format!("; did you mean `body.{n}.`?"))
            .unwrap_or_default();
        return Err(format!(
            "`{key}`: the base case has no body \"{given}\" (bodies: {}){hint}",
            names.join(", ")
        ));
    };
    let k = &rest[name.len() + 1..];
    for (table, sub, hint) in [
        (BodyTable::Spin, "spin", SPIN_KEYS),
        (BodyTable::Tides, "tides", super::tides::RUN_BODY_TIDE_KEYS),
    ] {
        let Some(sk) = k.strip_prefix(sub).and_then(|r| r.strip_prefix('.')) else {
            continue;
        };
        if !bt.contains_key(sub) {
            return Err(format!(
                "`{key}`: body \"{name}\" of the base case has no [body.{sub}] table"
            ));
        }
        let key = rules.pick(&format!("body.{name}.{sub}."), sk, &keys_of(hint))?;
        return Ok(Target::Body { index, table, key });
    }
    let body_keys = if root.contains_key("states") {
        STATE_BODY_KEYS
    } else {
        BODY_KEYS
    };
    let key = rules.pick(&format!("body.{name}."), k, &keys_of(body_keys))?;
    Ok(Target::Body {
        index,
        table: BodyTable::Main,
        key,
    })
}

/// Sets `key` to `value` in a case table (removing the key's alternatives).
pub(crate) fn apply(
    root: &mut toml::Table,
    key: &str,
    value: toml::Value,
    numeric_only: bool,
) -> std::result::Result<(), String> {
    let target = resolve(root, key, numeric_only)?;
    let (table, k, hint): (&mut toml::Table, String, &str) = match target {
        Target::Star(k) => (sub_table(root, "star")?, k, STAR_KEYS),
        Target::StarTides(k) => (
            sub_table(sub_table(root, "star")?, "tides")?,
            k,
            super::tides::RUN_STAR_TIDE_KEYS,
        ),
        Target::Run(k) => (sub_table(root, "run")?, k, RUN_KEYS),
        Target::Body { index, table, key } => {
            let states_case = root.contains_key("states");
            let bodies = root
                .get_mut("body")
                .and_then(|b| b.as_array_mut())
                .ok_or("no [[body]] tables")?;
            let mut named: Vec<&mut toml::Table> = bodies
                .iter_mut()
                .filter_map(|v| v.as_table_mut())
                .filter(|t| t.get("name").and_then(|n| n.as_str()).is_some())
                .collect();
            let bt = named.swap_remove(index);
            if let Some(sub) = table.name() {
                let st = bt
                    .get_mut(sub)
                    .and_then(|s| s.as_table_mut())
                    .ok_or("the body has no such sub-table")?;
                let hint = match table {
                    BodyTable::Tides => super::tides::RUN_BODY_TIDE_KEYS,
                    _ => SPIN_KEYS,
                };
                (st, key, hint)
            } else {
                (
                    bt,
                    key,
                    if states_case {
                        STATE_BODY_KEYS
                    } else {
                        BODY_KEYS
                    },
                )
            }
        }
    };
    for alt in alternatives(hint, &k) {
        table.remove(alt);
    }
    table.insert(k, value);
    Ok(())
}

fn sub_table<'t>(
    root: &'t mut toml::Table,
    name: &str,
) -> std::result::Result<&'t mut toml::Table, String> {
    root.entry(name.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .ok_or_else(|| format!("[{name}] is not a table"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternatives_follow_the_key_lists() {
        assert_eq!(
            alternatives(SPIN_KEYS, "psi_plus_longa_deg"),
            vec!["precession_angle_deg", "pole_ra_deg", "pole_dec_deg"]
        );
        assert_eq!(
            alternatives(BODY_KEYS, "mass_mjup"),
            vec!["mass_mearth", "mass_msun"]
        );
        assert!(alternatives(SPIN_KEYS, "rot_period_days").is_empty());
    }

    #[test]
    fn keys_resolve_or_name_the_nearest() {
        let root: toml::Table = toml::from_str(
            "name='x'\n[star]\nmass_msun=1.0\n[[body]]\nname='p.2'\nmass_mearth=1.0\na_au=1.0\n\
             [body.spin]\nobliquity_deg=1.0\nrot_period_days=1.0\n[[body]]\nname='p'\n\
             mass_mearth=1.0\na_au=2.0\n[run]\nyears=1.0\noutput_years=1.0\n",
        )
        .unwrap();
        assert_eq!(
            resolve(&root, "body.p.2.spin.rot_period_days", true),
            Ok(Target::Body {
                index: 0,
                table: BodyTable::Spin,
                key: "rot_period_days".into()
            })
        );
        assert_eq!(
            resolve(&root, "body.p.e", true),
            Ok(Target::Body {
                index: 1,
                table: BodyTable::Main,
                key: "e".into()
            })
        );
        let e = resolve(&root, "body.p.2.spin.rot_perod_days", true).unwrap_err();
        assert!(
            e.contains("did you mean `body.p.2.spin.rot_period_days`"),
            "{e}"
        );
        let e = resolve(&root, "body.q.e", true).unwrap_err();
        assert!(e.contains("no body \"q\""), "{e}");
        let e = resolve(&root, "body.p.spin.obliquity_deg", true).unwrap_err();
        assert!(e.contains("no [body.spin]"), "{e}");
        let e = resolve(&root, "run.model", true).unwrap_err();
        assert!(e.contains("does not take a number"), "{e}");
        let e = resolve(&root, "stra.mass_msun", true).unwrap_err();
        assert!(e.contains("did you mean `star.`"), "{e}");
    }
}
