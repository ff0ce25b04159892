//! A checked reader over TOML tables: it knows the key path of every value (for messages),
//! reads typed values, and reports unknown keys with the keys allowed there.

use std::collections::BTreeSet;
use std::path::Path;

use crate::error::{Error, Result};
use crate::system::limits::Limit;

pub(crate) struct Ctx<'a> {
    pub(crate) file: &'a Path,
}

impl Ctx<'_> {
    pub(crate) fn err(&self, key: &str, message: impl Into<String>) -> Error {
        Error::Config {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            message: message.into(),
        }
    }
}

pub(crate) struct Table<'a, 'c> {
    pub(crate) ctx: &'c Ctx<'c>,
    prefix: String,
    t: &'a toml::Table,
    used: BTreeSet<&'a str>,
}

pub(crate) fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

impl<'a, 'c> Table<'a, 'c> {
    pub(crate) fn new(ctx: &'c Ctx<'c>, prefix: impl Into<String>, t: &'a toml::Table) -> Self {
        Table {
            ctx,
            prefix: prefix.into(),
            t,
            used: BTreeSet::new(),
        }
    }

    pub(crate) fn key(&self, k: &str) -> String {
        if self.prefix.is_empty() {
            k.to_string()
        } else {
            format!("{}.{}", self.prefix, k)
        }
    }

    pub(crate) fn err(&self, k: &str, m: impl Into<String>) -> Error {
        self.ctx.err(&self.key(k), m)
    }

    pub(crate) fn get(&mut self, k: &'a str) -> Option<&'a toml::Value> {
        let v = self.t.get(k);
        if v.is_some() {
            self.used.insert(k);
        }
        v
    }

    pub(crate) fn has(&self, k: &str) -> bool {
        self.t.contains_key(k)
    }

    pub(crate) fn opt_f64(&mut self, k: &'a str) -> Result<Option<f64>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::Float(x)) => {
                if x.is_finite() {
                    Ok(Some(*x))
                } else {
                    Err(self.err(k, format!("{x} is not a finite number")))
                }
            }
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(v) => Err(self.err(k, format!("expected a number, found {}", type_name(v)))),
        }
    }

    pub(crate) fn req_f64(&mut self, k: &'a str, range: &str) -> Result<f64> {
        self.opt_f64(k)?.ok_or_else(|| {
            self.err(
                k,
                format!("missing (required; a number, {range}){}", self.misspelt(k)),
            )
        })
    }

    /// For a missing key `k`: a note naming a key of the table that looks like a misspelling
    /// of it (case or up to two letters), or nothing.
    pub(crate) fn misspelt(&self, k: &str) -> String {
        let found = self
            .t
            .keys()
            .filter(|x| !self.used.contains(x.as_str()) && x.as_str() != k)
            .find(|x| near(x, k));
        match found {
            Some(x) => {
                format!("; the table has `{x}`: did you mean `{k}`? (keys are case-sensitive)")
            }
            None => String::new(),
        }
    }

    pub(crate) fn opt_str(&mut self, k: &'a str) -> Result<Option<&'a str>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(k, format!("expected a string, found {}", type_name(v)))),
        }
    }

    pub(crate) fn req_str(&mut self, k: &'a str) -> Result<&'a str> {
        self.opt_str(k)?.ok_or_else(|| {
            self.err(
                k,
                format!("missing (required; a string){}", self.misspelt(k)),
            )
        })
    }

    pub(crate) fn opt_bool(&mut self, k: &'a str) -> Result<Option<bool>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::Boolean(b)) => Ok(Some(*b)),
            Some(v) => Err(self.err(k, format!("expected true or false, found {}", type_name(v)))),
        }
    }

    pub(crate) fn opt_table(&mut self, k: &'a str) -> Result<Option<&'a toml::Table>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::Table(t)) => Ok(Some(t)),
            Some(v) => Err(self.err(k, format!("expected a table, found {}", type_name(v)))),
        }
    }

    /// Errors on any key not read, suggesting the nearest allowed key of `allowed_hint` (a
    /// list such as "a_au, e, mass_mearth | mass_mjup").
    pub(crate) fn finish(self, allowed_hint: &str) -> Result<()> {
        for k in self.t.keys() {
            if !self.used.contains(k.as_str()) {
                let suggestion = allowed_hint
                    .split([',', '|', '+'])
                    .map(str::trim)
                    .filter(|a| !a.is_empty())
                    .filter(|a| near(k, a))
                    .min_by_key(|a| edit_distance(&k.to_lowercase(), &a.to_lowercase()))
                    .map(|a| format!("; did you mean `{a}`?"))
                    .unwrap_or_default();
                return Err(self.err(
                    k,
                    format!("unknown key{suggestion} (allowed here: {allowed_hint})"),
                ));
            }
        }
        Ok(())
    }
}

impl Table<'_, '_> {
    /// `x` (the value of key `k`) against its limit: the error names the file and key.
    pub(crate) fn check(&self, k: &str, x: f64, limit: &Limit) -> Result<f64> {
        if limit.contains(x) {
            Ok(x)
        } else {
            Err(self.err(k, limit.message(x)))
        }
    }
}

/// Levenshtein distance (characters).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Whether `a` looks like a misspelling of `b`: equal ignoring case, or within two edits
/// (one for keys of four letters or fewer).
pub(crate) fn near(a: &str, b: &str) -> bool {
    let (la, lb) = (a.to_lowercase(), b.to_lowercase());
    let max = if lb.len() <= 4 { 1 } else { 2 };
    la == lb || edit_distance(&la, &lb) <= max
}

pub(crate) use crate::io::{read_text, MAX_CASE_BYTES, MAX_CSV_BYTES};
