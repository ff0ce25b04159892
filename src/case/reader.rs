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
        self.opt_f64(k)?
            .ok_or_else(|| self.err(k, format!("missing (required; a number, {range})")))
    }

    pub(crate) fn opt_str(&mut self, k: &'a str) -> Result<Option<&'a str>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(k, format!("expected a string, found {}", type_name(v)))),
        }
    }

    pub(crate) fn req_str(&mut self, k: &'a str) -> Result<&'a str> {
        self.opt_str(k)?
            .ok_or_else(|| self.err(k, "missing (required; a string)"))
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

    /// Errors on any key not read.
    pub(crate) fn finish(self, allowed_hint: &str) -> Result<()> {
        for k in self.t.keys() {
            if !self.used.contains(k.as_str()) {
                return Err(self.err(k, format!("unknown key (allowed here: {allowed_hint})")));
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
