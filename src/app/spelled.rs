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

/// A flag value of a [`Spelled`] enum, for `#[arg(value_enum)]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Arg<T>(pub T);

/// `Arg(x)` for every value of `T`, made once.
fn variants<T: Spelled>() -> &'static [Arg<T>] {
    use std::any::{Any, TypeId};
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static MADE: OnceLock<Mutex<HashMap<TypeId, &'static (dyn Any + Send + Sync)>>> =
        OnceLock::new();
    let mut made = MADE
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    let v = made.entry(TypeId::of::<T>()).or_insert_with(|| {
        let list: Vec<Arg<T>> = T::ALL.iter().copied().map(Arg).collect();
        Box::leak(Box::new(list))
    });
    v.downcast_ref::<Vec<Arg<T>>>().expect("one list per type")
}

impl<T: Spelled + std::fmt::Debug> clap::ValueEnum for Arg<T> {
    fn value_variants<'a>() -> &'a [Self] {
        variants::<T>()
    }
    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.spelling()).help(self.0.help()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn every_spelling_parses_back_to_its_value() {
        for m in Model::ALL {
            assert_eq!(Arg::<Model>::from_str(m.as_str(), false), Ok(Arg(m)));
        }
        for q in QuantityName::ALL {
            assert_eq!(Arg::<QuantityName>::from_str(q.as_str(), false), Ok(Arg(q)));
        }
        assert!(Arg::<QuantityName>::from_str("caloric-summer", false).is_err());
    }
}
