//! Flags whose values are the library's spellings ([`milank::simulate::Model`],
//! [`milank::analysis::insolation::QuantityName`]): clap takes the possible values, their
//! help and the parser from the library's one definition of each spelling, so the command
//! line, the case file and Python spell every value alike.

use clap::builder::PossibleValue;
use milank::analysis::insolation::QuantityName;
use milank::simulate::Model;

/// A library enum with one spelling per value.
pub trait Spelled: Copy + Send + Sync + 'static {
    /// Every value, in help order.
    const ALL: &'static [Self];
    /// The value's spelling.
    fn spelling(&self) -> &'static str;
    /// The value's help.
    fn help(&self) -> &'static str;
}

impl Spelled for Model {
    const ALL: &'static [Model] = &Model::ALL;
    fn spelling(&self) -> &'static str {
        self.as_str()
    }
    fn help(&self) -> &'static str {
        self.description()
    }
}

impl Spelled for QuantityName {
    const ALL: &'static [QuantityName] = &QuantityName::ALL;
    fn spelling(&self) -> &'static str {
        self.as_str()
    }
    fn help(&self) -> &'static str {
        self.description()
    }
}

/// The value parser of a flag taking `T`'s spellings (`#[arg(value_parser =
/// spelled::parser::<T>())]`): the possible values and their help from `T::ALL`.
pub fn parser<T: Spelled>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::{PossibleValuesParser, TypedValueParser};
    let values = T::ALL
        .iter()
        .map(|v| PossibleValue::new(v.spelling()).help(v.help()));
    PossibleValuesParser::new(values).map(|s: String| {
        *T::ALL
            .iter()
            .find(|v| v.spelling() == s)
            .expect("PossibleValuesParser passes only listed spellings")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value `parser::<T>()` gives for `--x <arg>`, or the error.
    fn parse<T: Spelled>(arg: &str) -> Result<T, clap::Error> {
        let cmd =
            clap::Command::new("t").arg(clap::Arg::new("x").long("x").value_parser(parser::<T>()));
        cmd.try_get_matches_from(["t", "--x", arg])
            .map(|m| *m.get_one::<T>("x").expect("given"))
    }

    #[test]
    fn every_spelling_parses_back_to_its_value() {
        for m in Model::ALL {
            assert_eq!(parse::<Model>(m.as_str()).unwrap(), m);
        }
        for q in QuantityName::ALL {
            assert_eq!(parse::<QuantityName>(q.as_str()).unwrap(), q);
        }
        assert!(parse::<QuantityName>("caloric-summer").is_err());
        assert!(parse::<Model>("rk4").is_err());
    }
}
