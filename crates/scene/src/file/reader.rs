//! A typed reader over the spanned TOML tree (`toml::de::DeTable`), so that every value read
//! and every check made after parsing (NaN, ranges, zero-length directions, missing files)
//! reports the file, line, column, key and table.
//!
//! The scene format is read by hand rather than with `#[derive(Deserialize)]`: serde's
//! messages for a wrong type do not name the key, and its untagged / internally tagged enums
//! (a mesh is a primitive or a file, a rotation is angles or an axis) lose every span inside
//! them. Here each table lists its keys ([`Table::check_keys`]) and unknown keys are errors.

use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::{ErrorKind, Location, SceneError};

/// The largest magnitude a number in a scene file may have.
const MAX_MAGNITUDE: f64 = 1e15;

/// The smallest non-zero magnitude a number in a scene file may have.
const MIN_MAGNITUDE: f64 = 1e-15;

/// The document being read: its text, its name for messages and its folder for paths.
pub(crate) struct Doc<'s> {
    pub src: &'s str,
    pub file: String,
    pub base_dir: PathBuf,
}

pub(crate) type Result<T> = std::result::Result<T, SceneError>;

impl Doc<'_> {
    /// The 1-based line and column (in characters) of a byte offset, and that line's text.
    pub fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.src.len());
        // Back up to a character boundary (spans are on boundaries; this is defence).
        let mut offset = offset;
        while !self.src.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.src[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.src[offset..]
            .find('\n')
            .map_or(self.src.len(), |i| offset + i);
        Location {
            file: self.file.clone(),
            line: Some(before.matches('\n').count() + 1),
            column: Some(self.src[line_start..offset].chars().count() + 1),
            source_line: Some(
                self.src[line_start..line_end]
                    .trim_end_matches('\r')
                    .to_owned(),
            ),
        }
    }

    /// An error at a span.
    pub fn error(&self, span: &Range<usize>, kind: ErrorKind) -> SceneError {
        SceneError::new(self.location(span.start), kind)
    }

    /// A path from the file, resolved against the scene file's folder.
    pub fn resolve(&self, path: &str) -> PathBuf {
        let p = Path::new(path);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base_dir.join(p)
        }
    }
}

/// A table being read, with the words that name it in messages (`[camera]`,
/// `` `mesh` of [[object]] #2 ``).
pub(crate) struct Table<'a, 's> {
    pub doc: &'a Doc<'s>,
    pub map: &'a DeTable<'s>,
    pub span: Range<usize>,
    pub ctx: String,
}

/// A value being read, with its key and table for messages.
pub(crate) struct Value<'a, 's> {
    pub doc: &'a Doc<'s>,
    pub v: &'a Spanned<DeValue<'s>>,
    pub key: String,
    pub ctx: String,
}

/// Damerau-free Levenshtein distance, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest of `options` to `word`, when it is close (at most a third of its letters off).
pub(crate) fn suggest(word: &str, options: &[&str]) -> Option<String> {
    let lower = word.to_lowercase();
    options
        .iter()
        .map(|o| (edit_distance(&lower, o), *o))
        .filter(|(d, o)| {
            // Close in spelling, or one a prefix of the other (`fov` for `fov_y`).
            *d <= (o.len().max(word.len()) / 3).max(1)
                || (lower.len() >= 3 && (o.starts_with(&lower) || lower.starts_with(o)))
        })
        .min_by_key(|(d, _)| *d)
        .map(|(_, o)| o.to_owned())
}

/// How a TOML value's type is described in messages.
pub(crate) fn describe(v: &DeValue) -> String {
    match v {
        DeValue::String(s) => format!("the string \"{s}\""),
        DeValue::Integer(i) => format!("the integer {i}"),
        DeValue::Float(f) => format!("the number {f}"),
        DeValue::Boolean(b) => format!("the boolean {b}"),
        DeValue::Datetime(d) => format!("the date-time {d}"),
        DeValue::Array(a) => match a.len() {
            0 => "an empty array".to_owned(),
            1 => "an array of 1 value".to_owned(),
            n => format!("an array of {n} values"),
        },
        DeValue::Table(_) => "a table".to_owned(),
    }
}

impl<'a, 's> Table<'a, 's> {
    /// The keys in the order they appear in the file, with their spans.
    pub fn keys(&self) -> Vec<(&'a str, Range<usize>)> {
        let mut keys: Vec<_> = self
            .map
            .iter()
            .map(|(k, _)| (k.get_ref().as_ref(), k.span()))
            .collect();
        keys.sort_by_key(|(_, span)| span.start);
        keys
    }

    /// Fails on the first key (in file order) not in `allowed`.
    pub fn check_keys(&self, allowed: &[&str]) -> Result<()> {
        self.check_keys_listing(allowed, allowed)
    }

    /// Fails on the first key (in file order) not in `known`, listing (and suggesting from)
    /// `listed`: the keys that apply here, when the table's kind is already known.
    pub fn check_keys_listing(&self, known: &[&str], listed: &[&str]) -> Result<()> {
        for (key, span) in self.keys() {
            if !known.contains(&key) {
                return Err(self.doc.error(
                    &span,
                    ErrorKind::UnknownKey {
                        key: key.to_owned(),
                        context: self.ctx.clone(),
                        expected: listed.iter().map(|s| s.to_string()).collect(),
                        suggestion: suggest(key, listed).or_else(|| suggest(key, known)),
                    },
                ));
            }
        }
        Ok(())
    }

    /// Fails on the first key (in file order) that is in `all` but not in `applicable`:
    /// a key of the format that does not apply to `owner` (a `rings` on a box).
    pub fn check_applicable(&self, applicable: &[&str], owner: &str) -> Result<()> {
        for (key, span) in self.keys() {
            if !applicable.contains(&key) {
                return Err(self.doc.error(
                    &span,
                    ErrorKind::KeyNotApplicable {
                        key: key.to_owned(),
                        owner: owner.to_owned(),
                        context: self.ctx.clone(),
                        allowed: applicable.iter().map(|s| s.to_string()).collect(),
                    },
                ));
            }
        }
        Ok(())
    }

    /// The span of a key, when present.
    pub fn key_span(&self, key: &str) -> Option<Range<usize>> {
        self.map.get_key_value(key).map(|(k, _)| k.span())
    }

    /// Whether a key is present.
    pub fn has(&self, key: &str) -> bool {
        self.map.contains_key(key)
    }

    /// A key's value, when present.
    pub fn get(&self, key: &str) -> Option<Value<'a, 's>> {
        self.map.get(key).map(|v| Value {
            doc: self.doc,
            v,
            key: key.to_owned(),
            ctx: self.ctx.clone(),
        })
    }

    /// A key that must be present.
    pub fn require(&self, key: &str, hint: Option<&str>) -> Result<Value<'a, 's>> {
        self.get(key).ok_or_else(|| {
            self.doc.error(
                &self.span,
                ErrorKind::MissingKey {
                    key: key.to_owned(),
                    context: self.ctx.clone(),
                    hint: hint.map(str::to_owned),
                },
            )
        })
    }

    /// An error naming this table.
    pub fn error(&self, kind: ErrorKind) -> SceneError {
        self.doc.error(&self.span, kind)
    }

    /// Reads an optional key with `read`, or gives `default`.
    pub fn opt<T>(
        &self,
        key: &str,
        default: T,
        read: impl FnOnce(&Value<'a, 's>) -> Result<T>,
    ) -> Result<T> {
        match self.get(key) {
            Some(v) => read(&v),
            None => Ok(default),
        }
    }
}

impl<'a, 's> Value<'a, 's> {
    /// The value's span.
    pub fn span(&self) -> Range<usize> {
        self.v.span()
    }

    /// An error at this value.
    pub fn error(&self, kind: ErrorKind) -> SceneError {
        self.doc.error(&self.v.span(), kind)
    }

    /// A wrong-type error: the value is not what `expected` describes.
    pub fn wrong(&self, expected: &str) -> SceneError {
        self.error(ErrorKind::WrongType {
            key: self.key.clone(),
            context: self.ctx.clone(),
            expected: expected.to_owned(),
            found: describe(self.v.get_ref()),
        })
    }

    /// An out-of-range error.
    pub fn out_of_range(&self, value: impl ToString, expected: &str) -> SceneError {
        self.error(ErrorKind::OutOfRange {
            key: self.key.clone(),
            context: self.ctx.clone(),
            value: value.to_string(),
            expected: expected.to_owned(),
        })
    }

    /// An "invalid value" error with a message.
    pub fn invalid(&self, message: impl Into<String>) -> SceneError {
        self.error(ErrorKind::Invalid {
            key: self.key.clone(),
            context: self.ctx.clone(),
            message: message.into(),
        })
    }

    /// An "incompatible" error with a message.
    pub fn incompatible(&self, message: impl Into<String>) -> SceneError {
        self.error(ErrorKind::Incompatible {
            key: self.key.clone(),
            context: self.ctx.clone(),
            message: message.into(),
        })
    }

    /// A sub-value (an array element) that reports under the same key.
    fn element(&self, v: &'a Spanned<DeValue<'s>>) -> Value<'a, 's> {
        Value {
            doc: self.doc,
            v,
            key: self.key.clone(),
            ctx: self.ctx.clone(),
        }
    }

    /// Whether it is a string.
    pub fn is_str(&self) -> bool {
        matches!(self.v.get_ref(), DeValue::String(_))
    }

    /// Whether it is a table.
    pub fn is_table(&self) -> bool {
        matches!(self.v.get_ref(), DeValue::Table(_))
    }

    /// Whether it is an array.
    pub fn is_array(&self) -> bool {
        matches!(self.v.get_ref(), DeValue::Array(_))
    }

    /// A finite number (TOML integer or float) of a magnitude the renderer can compute with.
    pub fn f32(&self) -> Result<f32> {
        let x = match self.v.get_ref() {
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .map(|i| i as f64)
                .map_err(|_| self.wrong("a number"))?,
            DeValue::Float(f) => {
                let text = f.as_str().replace('_', "");
                text.parse::<f64>().map_err(|_| self.wrong("a number"))?
            }
            _ => return Err(self.wrong("a number")),
        };
        let written = || self.doc.src.get(self.span()).unwrap_or("?").to_owned();
        if !x.is_finite() {
            return Err(self.error(ErrorKind::NotFinite {
                key: self.key.clone(),
                context: self.ctx.clone(),
                value: written(),
            }));
        }
        // Everything is computed in 32-bit floats: far outside this range a value overflows
        // or vanishes in the first product, and the errors it causes later would mislead.
        if x.abs() > MAX_MAGNITUDE || (x != 0.0 && x.abs() < MIN_MAGNITUDE) {
            return Err(self.out_of_range(
                written(),
                "0 or a magnitude between 1e-15 and 1e15 (the renderer computes in 32-bit floats)",
            ));
        }
        Ok(x as f32)
    }

    /// A finite number satisfying `ok`, described by `expected` otherwise.
    pub fn f32_where(&self, ok: impl Fn(f32) -> bool, expected: &str) -> Result<f32> {
        let x = self.f32()?;
        if ok(x) {
            Ok(x)
        } else {
            Err(self.out_of_range(x, expected))
        }
    }

    /// A number > 0.
    pub fn positive(&self) -> Result<f32> {
        self.f32_where(|x| x > 0.0, "must be greater than 0")
    }

    /// A number >= 0.
    pub fn non_negative(&self) -> Result<f32> {
        self.f32_where(|x| x >= 0.0, "must be 0 or more")
    }

    /// A whole number in `min..=max`.
    pub fn u32_in(&self, min: u32, max: u32) -> Result<u32> {
        let expected = format!("a whole number from {min} to {max}");
        let i = match self.v.get_ref() {
            DeValue::Integer(i) => {
                i64::from_str_radix(i.as_str(), i.radix()).map_err(|_| self.wrong(&expected))?
            }
            _ => return Err(self.wrong(&expected)),
        };
        if i < min as i64 || i > max as i64 {
            return Err(self.out_of_range(i, &expected));
        }
        Ok(i as u32)
    }

    /// A boolean.
    pub fn bool(&self) -> Result<bool> {
        match self.v.get_ref() {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.wrong("true or false")),
        }
    }

    /// A string.
    pub fn str(&self) -> Result<&'a str> {
        match self.v.get_ref() {
            DeValue::String(s) => Ok(s.as_ref()),
            _ => Err(self.wrong("a string")),
        }
    }

    /// One of the named choices (exact, lower case as documented).
    pub fn choice<T: Copy>(&self, what: &str, options: &[(&str, T)]) -> Result<T> {
        let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
        let s = match self.v.get_ref() {
            DeValue::String(s) => s.as_ref(),
            _ => return Err(self.wrong(&format!("a string, one of: {}", names.join(", ")))),
        };
        options
            .iter()
            .find(|(n, _)| *n == s)
            .map(|&(_, t)| t)
            .ok_or_else(|| {
                self.error(ErrorKind::UnknownName {
                    key: self.key.clone(),
                    context: self.ctx.clone(),
                    what: what.to_owned(),
                    value: s.to_owned(),
                    expected: names.iter().map(|s| s.to_string()).collect(),
                    suggestion: suggest(s, &names),
                })
            })
    }

    /// An array's elements.
    pub fn array(&self, expected: &str) -> Result<Vec<Value<'a, 's>>> {
        match self.v.get_ref() {
            DeValue::Array(a) => Ok(a.iter().map(|v| self.element(v)).collect()),
            _ => Err(self.wrong(expected)),
        }
    }

    /// `N` finite numbers `[a, b, ...]`.
    pub fn numbers<const N: usize>(&self, expected: &str) -> Result<[f32; N]> {
        let items = self.array(expected)?;
        if items.len() != N {
            return Err(self.wrong(expected));
        }
        let mut out = [0.0; N];
        for (o, item) in out.iter_mut().zip(&items) {
            if !matches!(item.v.get_ref(), DeValue::Integer(_) | DeValue::Float(_)) {
                return Err(self.wrong(expected));
            }
            *o = item.f32()?;
        }
        Ok(out)
    }

    /// A vector `[x, y, z]`.
    pub fn vec3(&self) -> Result<Vec3> {
        self.numbers::<3>("an array of 3 numbers [x, y, z]")
            .map(Vec3::from)
    }

    /// A pair `[a, b]`.
    pub fn vec2(&self) -> Result<Vec2> {
        self.numbers::<2>("an array of 2 numbers").map(Vec2::from)
    }

    /// A direction `[x, y, z]` of nonzero length, normalized.
    pub fn direction(&self) -> Result<Vec3> {
        let v = self.vec3()?;
        v.try_normalize().ok_or_else(|| {
            self.error(ErrorKind::ZeroLength {
                key: self.key.clone(),
                context: self.ctx.clone(),
            })
        })
    }

    /// A linear RGB colour `[r, g, b]`, each at least 0 (above 1 is allowed: HDR).
    pub fn color(&self) -> Result<Vec3> {
        let c = self
            .numbers::<3>("a colour [r, g, b] (linear, 0 to 1 for ordinary surfaces)")
            .map(Vec3::from)?;
        if c.min_element() < 0.0 {
            return Err(self.out_of_range(
                format!("[{}, {}, {}]", c.x, c.y, c.z),
                "colour channels must be 0 or more",
            ));
        }
        Ok(c)
    }

    /// A table, named in messages as `` `key` of <ctx> ``.
    pub fn table(&self) -> Result<Table<'a, 's>> {
        self.table_named(format!("`{}` of {}", self.key, self.ctx))
    }

    /// A table with the given name for messages.
    pub fn table_named(&self, ctx: String) -> Result<Table<'a, 's>> {
        match self.v.get_ref() {
            DeValue::Table(t) => Ok(Table {
                doc: self.doc,
                map: t,
                span: self.v.span(),
                ctx,
            }),
            _ => Err(self.wrong("a table")),
        }
    }
}
