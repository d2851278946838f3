//! The kinds of value a parameter can take, each knowing its range check, its command-line
//! parser and how its range and default read in the help (params/table.rs uses them).

use super::{parse_finite, parse_vec3};
use crate::checks::{check_color, check_odd, check_range, check_whole};
use crate::error::Result;

use std::marker::PhantomData;

pub trait Kind {
    type Value: Clone + Send + Sync + 'static;
    /// Checks a value against the range; `name` is the flag.
    fn check(&self, name: &str, value: &Self::Value) -> Result<()>;
    /// The option: `long` flag, value name, help with range and default, value parser.
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &Self::Value)
        -> clap::Arg;
    /// The value given on the command line, if it was.
    fn given(&self, matches: &clap::ArgMatches, flag: &'static str) -> Option<Self::Value> {
        matches.get_one::<Self::Value>(flag).cloned()
    }
    /// The value as the command line writes it: parsing the text gives the value back
    /// exactly (numbers print as the shortest text that reads back to the same f32).
    fn text(&self, value: &Self::Value) -> String;
    /// How the viewer's panel edits the value (its widget), with the row's range.
    fn control(&self) -> Control;
}

/// What a row's value is to an editor (the viewer's panel builds its widget from it), with
/// the range `check` holds it to; the text the widget produces is parsed as the command
/// line's (`Kind::arg`).
#[derive(Clone, Debug, PartialEq)]
pub enum Control {
    /// A number in [min, max].
    Number(f32, f32),
    /// A whole number in [min, max]; every other one from min when `odd`.
    Whole {
        /// The least.
        min: u32,
        /// The greatest.
        max: u32,
        /// Odd numbers only.
        odd: bool,
    },
    /// Two numbers "X,Y", each in [min, max].
    Pair(f32, f32),
    /// A linear RGB colour "R,G,B".
    Color,
    /// true or false.
    Switch,
    /// One of these command-line names.
    Choice(Vec<String>),
    /// Free text the row's parser reads (--lod: auto, off or a triangle count; --tile: WxH).
    Text,
}

fn option(flag: &'static str, value_name: Option<&'static str>, help: String) -> clap::Arg {
    let upper = flag.to_uppercase().replace('-', "_");
    clap::Arg::new(flag).long(flag).value_name(value_name.map(str::to_string).unwrap_or(upper)).help(help)
}

/// A finite number in [min, max].
pub struct Number(pub f32, pub f32);

impl Kind for Number {
    type Value = f32;
    fn check(&self, name: &str, value: &f32) -> Result<()> {
        check_range(name, *value, self.0, self.1)
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &f32) -> clap::Arg {
        option(flag, value_name, format!("{help}, {} to {}. [default: {default}]", self.0, self.1))
            .value_parser(parse_finite)
            .allow_negative_numbers(true)
    }
    fn control(&self) -> Control {
        Control::Number(self.0, self.1)
    }
    fn text(&self, value: &f32) -> String {
        value.to_string()
    }
}

/// A whole number parsed wide, so that one the type cannot hold (a negative one, say) gets
/// the range check's message rather than "not a whole number".
fn whole_parser(
    flag: &'static str,
    check: impl Fn(&str, i128) -> Result<()> + Clone + Send + Sync + 'static,
) -> impl Fn(&str) -> std::result::Result<u32, String> + Clone + Send + Sync + 'static {
    move |text| {
        let value: i128 = text.trim().parse().map_err(|_| format!("{text:?} is not a whole number"))?;
        check(&format!("--{flag}"), value).map_err(|e| e.to_string())?;
        u32::try_from(value).map_err(|_| format!("{value} is out of range"))
    }
}

/// A whole number in [min, max].
pub struct Whole(pub u32, pub u32);

impl Kind for Whole {
    type Value = u32;
    fn check(&self, name: &str, value: &u32) -> Result<()> {
        check_whole(name, (*value).into(), self.0.into(), self.1.into())
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &u32) -> clap::Arg {
        let (min, max) = (self.0, self.1);
        option(flag, value_name, format!("{help}, {min} to {max}. [default: {default}]"))
            .value_parser(whole_parser(flag, move |n, v| check_whole(n, v, min.into(), max.into())))
            .allow_negative_numbers(true)
    }
    fn control(&self) -> Control {
        Control::Whole { min: self.0, max: self.1, odd: false }
    }
    fn text(&self, value: &u32) -> String {
        value.to_string()
    }
}

/// A size WxH of whole numbers, each 1 to the maximum, or 0x0 (automatic).
pub struct Size(pub u32);

impl Kind for Size {
    type Value = [u32; 2];
    fn check(&self, name: &str, value: &[u32; 2]) -> Result<()> {
        if *value == [0, 0] {
            return Ok(());
        }
        check_whole(name, value[0].into(), 1, self.0.into())?;
        check_whole(name, value[1].into(), 1, self.0.into())
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &[u32; 2]) -> clap::Arg {
        let max = self.0;
        let d = self.text(default);
        option(flag, value_name, format!("{help}, each 1 to {max}, or 0x0. [default: {d}]")).value_parser(
            move |text: &str| -> std::result::Result<[u32; 2], String> {
                let bad = || format!("{text:?} is not a size WxH (two whole numbers, e.g. 512x512)");
                let (w, h) = text.trim().split_once('x').ok_or_else(bad)?;
                let size = [w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?];
                Size(max).check(&format!("--{flag}"), &size).map_err(|e| e.to_string())?;
                Ok(size)
            },
        )
    }
    fn control(&self) -> Control {
        Control::Text
    }
    fn text(&self, value: &[u32; 2]) -> String {
        format!("{}x{}", value[0], value[1])
    }
}

/// An odd whole number in [min, max] (filter sizes).
pub struct Odd(pub u32, pub u32);

impl Kind for Odd {
    type Value = u32;
    fn check(&self, name: &str, value: &u32) -> Result<()> {
        check_odd(name, (*value).into(), self.0.into(), self.1.into())
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &u32) -> clap::Arg {
        let (min, max) = (self.0, self.1);
        option(flag, value_name, format!("{help}; odd, {min} to {max}. [default: {default}]"))
            .value_parser(whole_parser(flag, move |n, v| check_odd(n, v, min.into(), max.into())))
            .allow_negative_numbers(true)
    }
    fn control(&self) -> Control {
        Control::Whole { min: self.0, max: self.1, odd: true }
    }
    fn text(&self, value: &u32) -> String {
        value.to_string()
    }
}

/// A linear RGB colour "R,G,B", each channel in [0, 1].
pub struct Color;

impl Kind for Color {
    type Value = [f32; 3];
    fn check(&self, name: &str, value: &[f32; 3]) -> Result<()> {
        check_color(name, *value)
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &[f32; 3]) -> clap::Arg {
        let d = default.map(|c| c.to_string()).join(",");
        // Hyphen values: clap does not take "-1,0,0" for a negative number.
        option(flag, value_name, format!("{help}, linear RGB, each 0 to 1. [default: {d}]"))
            .value_parser(parse_vec3)
            .allow_hyphen_values(true)
    }
    fn control(&self) -> Control {
        Control::Color
    }
    fn text(&self, value: &[f32; 3]) -> String {
        value.map(|c| c.to_string()).join(",")
    }
}

/// true or false.
pub struct Switch;

impl Kind for Switch {
    type Value = bool;
    fn check(&self, _: &str, _: &bool) -> Result<()> {
        Ok(())
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &bool) -> clap::Arg {
        option(flag, value_name, format!("{help}. [default: {default}]")).value_parser(clap::value_parser!(bool))
    }
    fn control(&self) -> Control {
        Control::Switch
    }
    fn text(&self, value: &bool) -> String {
        value.to_string()
    }
}

/// One of an enum's values, by its command-line name.
pub struct Choice<T>(PhantomData<T>);

impl<T> Choice<T> {
    pub const fn new() -> Self {
        Choice(PhantomData)
    }
}

impl<T: clap::ValueEnum + Clone + Send + Sync + 'static> Kind for Choice<T> {
    type Value = T;
    fn check(&self, _: &str, _: &T) -> Result<()> {
        Ok(())
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &T) -> clap::Arg {
        let name = default.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default();
        option(flag, value_name, format!("{help}. [default: {name}]"))
            .value_parser(clap::builder::EnumValueParser::<T>::new())
    }
    fn control(&self) -> Control {
        // The names the command line takes (hidden aliases left out), in --help's order.
        let names = T::value_variants().iter().filter_map(|v| v.to_possible_value()).filter(|v| !v.is_hide_set());
        Control::Choice(names.map(|v| v.get_name().to_string()).collect())
    }
    fn text(&self, value: &T) -> String {
        super::reads::name(value.clone())
    }
}

/// `--lod`: auto, off, or a triangle budget of 1 or more (scene::lod).
pub struct LodKind;

impl Kind for LodKind {
    type Value = crate::scene::lod::Lod;
    fn check(&self, name: &str, value: &Self::Value) -> Result<()> {
        match value {
            crate::scene::lod::Lod::Triangles(n) => check_whole(name, (*n).into(), 1, u32::MAX.into()),
            _ => Ok(()),
        }
    }
    fn arg(
        &self,
        flag: &'static str,
        value_name: Option<&'static str>,
        help: &str,
        default: &Self::Value,
    ) -> clap::Arg {
        option(flag, value_name, format!("{help}. [default: {default}]"))
            .value_parser(|text: &str| crate::scene::lod::parse(text))
            .allow_negative_numbers(true)
    }
    fn control(&self) -> Control {
        Control::Text
    }
    fn text(&self, value: &Self::Value) -> String {
        value.to_string()
    }
}

/// Two finite numbers "X,Y", each in [min, max] (the camera's pan).
pub struct Pair(pub f32, pub f32);

impl Kind for Pair {
    type Value = [f32; 2];
    fn check(&self, name: &str, value: &[f32; 2]) -> Result<()> {
        check_range(name, value[0], self.0, self.1)?;
        check_range(name, value[1], self.0, self.1)
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &[f32; 2]) -> clap::Arg {
        let d = default.map(|c| c.to_string()).join(",");
        option(flag, value_name, format!("{help}, each {} to {}. [default: {d}]", self.0, self.1))
            .value_parser(|text: &str| super::parse_numbers::<2>(text, "two numbers X,Y"))
            .allow_hyphen_values(true)
    }
    fn control(&self) -> Control {
        Control::Pair(self.0, self.1)
    }
    fn text(&self, value: &[f32; 2]) -> String {
        value.map(|c| c.to_string()).join(",")
    }
}

/// `--up`: a choice whose values start with a dash (-x, -y, -z), so it takes them as its
/// value rather than as flags.
pub struct Axis;

impl Kind for Axis {
    type Value = super::Up;
    fn check(&self, name: &str, value: &super::Up) -> Result<()> {
        Choice::<super::Up>::new().check(name, value)
    }
    fn arg(&self, flag: &'static str, value_name: Option<&'static str>, help: &str, default: &super::Up) -> clap::Arg {
        Choice::<super::Up>::new().arg(flag, value_name, help, default).allow_hyphen_values(true)
    }
    fn control(&self) -> Control {
        Choice::<super::Up>::new().control()
    }
    fn text(&self, value: &super::Up) -> String {
        Choice::<super::Up>::new().text(value)
    }
}
