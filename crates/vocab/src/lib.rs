//! One vocabulary per concept.
//!
//! Each enum a user names — an environment layout, a projection, a lookup filter, a mirror
//! algorithm, where env-map coordinates are computed — implements [`Vocabulary`] once, in the
//! crate that owns the concept: the list of every value, each value's name, the other
//! spellings it is known by, and a one-line description. Everything that reads or shows a
//! name is built from that list: scene files and every command-line flag accept exactly the
//! same words, error messages list the same names, the viewer cycles through the same values
//! and help text describes them in the same words. Adding a value to the list is all it takes
//! for every front end to accept it.
//!
//! This crate sits below every other speculum crate and depends on nothing.

use std::fmt;

/// A concept whose values users name: one list, one name per value, its aliases, and a
/// description.
pub trait Vocabulary: Copy + PartialEq + Sized + 'static {
    /// What a value of this concept is called in messages ("layout", "mirror algorithm").
    const CONCEPT: &'static str;
    /// Every value, in the order help text lists them and the viewer cycles through them.
    const ALL: &'static [Self];

    /// The value's name, the one every front end prints.
    fn name(self) -> &'static str;

    /// Other spellings accepted for this value everywhere a name is read (never printed).
    fn aliases(self) -> &'static [&'static str] {
        &[]
    }

    /// One line on what the value is, for help text.
    fn description(self) -> &'static str;

    /// The value named `text`: its name or one of its aliases, ignoring ASCII case and
    /// surrounding white space; `_` and `-` are the same.
    fn from_name(text: &str) -> Result<Self, UnknownName> {
        let wanted = normalize(text);
        Self::ALL
            .iter()
            .copied()
            .find(|v| {
                normalize(v.name()) == wanted || v.aliases().iter().any(|a| normalize(a) == wanted)
            })
            .ok_or_else(|| UnknownName {
                concept: Self::CONCEPT,
                given: text.to_string(),
                known: names::<Self>(),
            })
    }

    /// The value after this one in [`Vocabulary::ALL`], wrapping around (the viewer's keys).
    fn next(self) -> Self {
        let i = Self::ALL.iter().position(|v| *v == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }
}

fn normalize(s: &str) -> String {
    s.trim().to_ascii_lowercase().replace('_', "-")
}

/// Every name of `T`, comma-separated, in list order (what errors and help print).
pub fn names<T: Vocabulary>() -> String {
    T::ALL
        .iter()
        .map(|v| v.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Every value of `T` with its description, one per line as `name: description`.
pub fn describe<T: Vocabulary>() -> String {
    T::ALL
        .iter()
        .map(|v| format!("{}: {}", v.name(), v.description()))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A name that is no value of a vocabulary.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// What kind of value was asked for ("layout").
    pub concept: &'static str,
    /// The text given.
    pub given: String,
    /// Every accepted name, comma-separated.
    pub known: String,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} {:?}: use one of {}",
            self.concept, self.given, self.known
        )
    }
}

impl std::error::Error for UnknownName {}

/// Implements [`std::fmt::Display`] (the name) and [`std::str::FromStr`] (name or alias) for
/// a type that implements [`Vocabulary`], so `value.to_string()` and `text.parse()` use the
/// one list.
#[macro_export]
macro_rules! display_and_from_str {
    ($t:ty) => {
        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::Vocabulary::name(*self))
            }
        }
        impl ::std::str::FromStr for $t {
            type Err = $crate::UnknownName;
            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                <$t as $crate::Vocabulary>::from_name(s)
            }
        }
    };
}
