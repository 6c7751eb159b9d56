//! [`PARAMS`] as command-line options: `--n-beads`, `--k-bend`, … with the declared help, unit
//! and default. Only the options given on the command line become values, so they can override a
//! sweep point read from a file.

use crate::sweep::point::Point;
use clap::builder::PossibleValuesParser;
use clap::parser::ValueSource;
use clap::{value_parser, Arg, ArgMatches, Command};
use fiber_core::params::{Kind, Param, ParamDefault, Value, PARAMS};

/// The parameter options given on the command line.
#[derive(Clone, Debug, Default)]
pub struct ParamOptions {
    /// The parameters given on the command line, in the order of `PARAMS`.
    pub given: Point,
}

/// The option's name: the key with `-` for `_`.
pub fn flag(p: &Param) -> String {
    p.key.replace('_', "-")
}

fn option(p: &Param) -> Arg {
    let unit = if p.unit.is_empty() { String::new() } else { format!(" [unit: {}]", p.unit) };
    let arg = Arg::new(p.key).long(flag(p)).value_name(p.key.to_uppercase());
    let arg = match p.kind {
        Kind::Count => arg.value_parser(value_parser!(usize)),
        Kind::Number | Kind::PerJoint => arg.value_parser(value_parser!(f64)),
        Kind::Choice(names) => arg.value_parser(PossibleValuesParser::new(names.iter().copied())),
    };
    let per_joint = if p.kind == Kind::PerJoint { " One value for every joint." } else { "" };
    match &p.default {
        ParamDefault::Value(v) => arg.default_value(v.to_string()).help(format!("{}{per_joint}{unit}", p.doc)),
        ParamDefault::Derived(how) => arg.help(format!("{}{per_joint}{unit} [default: {how}]", p.doc)),
        ParamDefault::Required => arg.help(format!("{}{per_joint}{unit} [required, unless in --sweep-point or --job]", p.doc)),
    }
}

impl clap::Args for ParamOptions {
    fn augment_args(cmd: Command) -> Command {
        PARAMS.iter().fold(cmd, |cmd, p| cmd.arg(option(p)))
    }
    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl clap::FromArgMatches for ParamOptions {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        let mut given = Point::new();
        for p in PARAMS.iter().filter(|p| matches.value_source(p.key) == Some(ValueSource::CommandLine)) {
            let value = match p.kind {
                Kind::Count => matches.get_one::<usize>(p.key).map(|n| Value::Count(*n)),
                Kind::Number | Kind::PerJoint => matches.get_one::<f64>(p.key).map(|x| Value::Number(*x)),
                Kind::Choice(names) => matches.get_one::<String>(p.key).and_then(|s| names.iter().find(|n| *n == s)).map(|n| Value::Choice(n)),
            };
            given.extend(value.map(|v| (p.key, v)));
        }
        Ok(ParamOptions { given })
    }
    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(matches)?;
        Ok(())
    }
}
