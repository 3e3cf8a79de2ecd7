//! Command-line values from a [`vocab::Vocabulary`]: every flag that takes a layout, a
//! projection, a filter or an algorithm accepts exactly the names (and aliases) the scene
//! files accept, and its help lists each value with its one-line description — all from the
//! list in the crate that owns the concept.

use std::ffi::OsStr;
use std::marker::PhantomData;

use clap::builder::{PossibleValue, TypedValueParser};
use clap::error::{ContextKind, ContextValue, ErrorKind};
use vocab::Vocabulary;

/// A clap value parser for any vocabulary: `#[arg(value_parser = names::<Layout>())]`.
pub fn names<T: Vocabulary + Send + Sync>() -> VocabParser<T> {
    VocabParser(PhantomData)
}

/// The parser [`names`] returns.
pub struct VocabParser<T>(PhantomData<fn() -> T>);

impl<T> Clone for VocabParser<T> {
    fn clone(&self) -> Self {
        VocabParser(PhantomData)
    }
}

impl<T: Vocabulary + Send + Sync> TypedValueParser for VocabParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        let text = value.to_string_lossy();
        T::from_name(&text).map_err(|_| {
            // clap's own invalid-value error: it names the flag and lists the values.
            let mut err = clap::Error::new(ErrorKind::InvalidValue).with_cmd(cmd);
            if let Some(arg) = arg {
                err.insert(
                    ContextKind::InvalidArg,
                    ContextValue::String(arg.to_string()),
                );
            }
            err.insert(
                ContextKind::InvalidValue,
                ContextValue::String(text.into_owned()),
            );
            err.insert(
                ContextKind::ValidValue,
                ContextValue::Strings(T::ALL.iter().map(|v| v.name().to_string()).collect()),
            );
            err
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(T::ALL.iter().map(|v| {
            PossibleValue::new(v.name())
                .help(v.description())
                .aliases(v.aliases().iter().copied())
        })))
    }
}

#[cfg(test)]
mod tests {
    use clap::{Arg, Command};
    use envmap::Layout;
    use vocab::Vocabulary;

    use super::names;

    fn command() -> Command {
        Command::new("t").arg(Arg::new("to").long("to").value_parser(names::<Layout>()))
    }

    #[test]
    fn every_name_and_alias_parses_as_scene_files_read_it() {
        for &layout in <Layout as Vocabulary>::ALL {
            for name in std::iter::once(layout.name()).chain(layout.aliases().iter().copied()) {
                let m = command().try_get_matches_from(["t", "--to", name]).unwrap();
                assert_eq!(m.get_one::<Layout>("to"), Some(&layout), "{name}");
            }
        }
    }

    #[test]
    fn an_unknown_name_is_refused_with_every_name_and_the_flag() {
        let e = command()
            .try_get_matches_from(["t", "--to", "cubemap"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("invalid value 'cubemap' for '--to <to>'"), "{e}");
        assert!(e.contains(&vocab::names::<Layout>()), "{e}");
    }

    #[test]
    fn help_lists_each_value_with_its_description() {
        let help = command().render_long_help().to_string();
        for &layout in <Layout as Vocabulary>::ALL {
            assert!(help.contains(layout.name()), "{help}");
            assert!(help.contains(layout.description()), "{help}");
        }
    }
}
