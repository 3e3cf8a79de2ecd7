//! A typed reader over the spanned TOML tree (`toml::de::DeTable`), so that every value read
//! and every check made after parsing (NaN, ranges, zero-length directions, missing files)
//! reports the file, line, column, key and table.
//!
//! The scene format is read by hand rather than with `#[derive(Deserialize)]`: serde's
//! messages for a wrong type do not name the key, and its untagged / internally tagged enums
//! (a mesh is a primitive or a file, a rotation is angles or an axis) lose every span inside
//! them. Here each table records the keys its reader takes, and [`Table::finish`] reports
//! every other key as unknown: a key is named once, where it is read.

use std::cell::RefCell;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::{ErrorKind, Location, SceneError, printable};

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
/// `` `mesh` of [[object]] #2 ``), and the keys its reader has taken so far, in the order
/// taken: those are the keys the table knows, listed when another key is refused.
pub(crate) struct Table<'a, 's> {
    pub doc: &'a Doc<'s>,
    pub map: &'a DeTable<'s>,
    pub span: Range<usize>,
    pub ctx: String,
    taken: RefCell<Vec<String>>,
}

/// A key a reader needs, taken (so [`Table::finish`] knows it) before its absence is
/// reported: [`Wanted::get`] after the table is finished reports an unknown key first.
pub(crate) struct Wanted<'t, 'a, 's> {
    table: &'t Table<'a, 's>,
    key: String,
    hint: Option<String>,
}

impl<'a, 's> Wanted<'_, 'a, 's> {
    /// The value, or a missing-key error (a misspelling of the key, when one is written,
    /// is reported as an unknown key suggesting it).
    pub fn get(self) -> Result<Value<'a, 's>> {
        match self.table.map.get(self.key.as_str()) {
            Some(v) => Ok(self.table.value(&self.key, v)),
            None => Err(self.table.missing(&self.key, self.hint.as_deref())),
        }
    }
}

/// A value being read, with its key and table for messages.
pub(crate) struct Value<'a, 's> {
    pub doc: &'a Doc<'s>,
    pub v: &'a Spanned<DeValue<'s>>,
    pub key: String,
    pub ctx: String,
}

/// Damerau-free Levenshtein distance, for "did you mean".
#[allow(
    clippy::indexing_slicing,
    reason = "j < b.len() and both rows hold b.len() + 1 entries"
)]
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

/// The longest word [`suggest`] compares: the edit distance costs the product of the two
/// lengths, and a word this long is no misspelling of a key or a name.
const MAX_SUGGEST_CHARS: usize = 64;

/// The closest of `options` to `word`, when it is close (at most a third of its letters off).
pub(crate) fn suggest(word: &str, options: &[&str]) -> Option<String> {
    if word.chars().nth(MAX_SUGGEST_CHARS).is_some() {
        return None;
    }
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
        DeValue::String(s) => format!("the string \"{}\"", printable(s)),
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
    /// A table with no key taken yet.
    pub fn new(doc: &'a Doc<'s>, map: &'a DeTable<'s>, span: Range<usize>, ctx: String) -> Self {
        Table {
            doc,
            map,
            span,
            ctx,
            taken: RefCell::new(Vec::new()),
        }
    }

    /// Records that the reader takes `key` (whether or not it is written).
    fn take(&self, key: &str) {
        let mut taken = self.taken.borrow_mut();
        if !taken.iter().any(|k| k == key) {
            taken.push(key.to_owned());
        }
    }

    /// The keys taken so far, in the order taken.
    fn taken(&self) -> Vec<String> {
        self.taken.borrow().clone()
    }

    fn value(&self, key: &str, v: &'a Spanned<DeValue<'s>>) -> Value<'a, 's> {
        Value {
            doc: self.doc,
            v,
            key: key.to_owned(),
            ctx: self.ctx.clone(),
        }
    }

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

    /// The first key (in file order) the reader did not take.
    fn first_untaken(&self) -> Option<(&'a str, Range<usize>)> {
        let taken = self.taken.borrow();
        self.keys()
            .into_iter()
            .find(|(k, _)| !taken.iter().any(|t| t == k))
    }

    /// Ends reading: fails on the first key (in file order) the reader did not take,
    /// listing (and suggesting from) the keys it took.
    pub fn finish(&self) -> Result<()> {
        match self.first_untaken() {
            Some((key, span)) => Err(self.unknown_key(key, &span)),
            None => Ok(()),
        }
    }

    /// [`Table::finish`] for a table whose kind (`owner`: a primitive, a material type, ...)
    /// decides its keys: a key the reader did not take is a misspelling when it is close to
    /// one taken, and otherwise a key that does not apply to this kind.
    pub fn finish_kind(&self, owner: &str) -> Result<()> {
        let Some((key, span)) = self.first_untaken() else {
            return Ok(());
        };
        let taken = self.taken();
        let names: Vec<&str> = taken.iter().map(String::as_str).collect();
        if suggest(key, &names).is_some() {
            return Err(self.unknown_key(key, &span));
        }
        Err(self.doc.error(
            &span,
            ErrorKind::KeyNotApplicable {
                key: key.to_owned(),
                owner: owner.to_owned(),
                context: self.ctx.clone(),
                allowed: taken,
            },
        ))
    }

    fn unknown_key(&self, key: &str, span: &Range<usize>) -> SceneError {
        let taken = self.taken();
        let names: Vec<&str> = taken.iter().map(String::as_str).collect();
        self.doc.error(
            span,
            ErrorKind::UnknownKey {
                key: key.to_owned(),
                context: self.ctx.clone(),
                suggestion: suggest(key, &names),
                expected: taken,
            },
        )
    }

    /// The error for a required key that is absent (the key is taken); an untaken key
    /// spelled like it is reported instead, as its misspelling.
    pub fn missing(&self, key: &str, hint: Option<&str>) -> SceneError {
        self.take(key);
        let misspelt = self.keys().into_iter().find(|(k, _)| {
            !self.taken.borrow().iter().any(|t| t == k) && suggest(k, &[key]).is_some()
        });
        if let Some((k, span)) = misspelt {
            return self.unknown_key(k, &span);
        }
        self.doc.error(
            &self.span,
            ErrorKind::MissingKey {
                key: key.to_owned(),
                context: self.ctx.clone(),
                hint: hint.map(str::to_owned),
            },
        )
    }

    /// The span of a key, when present (the key is taken).
    pub fn key_span(&self, key: &str) -> Option<Range<usize>> {
        self.take(key);
        self.map.get_key_value(key).map(|(k, _)| k.span())
    }

    /// Whether a key is present (the key is taken).
    pub fn has(&self, key: &str) -> bool {
        self.take(key);
        self.map.contains_key(key)
    }

    /// A key's value, when present (the key is taken).
    pub fn get(&self, key: &str) -> Option<Value<'a, 's>> {
        self.take(key);
        self.peek(key)
    }

    /// A key's value without taking it: a key that excludes the one being read, reported
    /// as a conflict when both are written.
    pub fn peek(&self, key: &str) -> Option<Value<'a, 's>> {
        self.map.get(key).map(|v| self.value(key, v))
    }

    /// A key that must be present (the key is taken).
    pub fn require(&self, key: &str, hint: Option<&str>) -> Result<Value<'a, 's>> {
        self.want(key, hint).get()
    }

    /// Takes a key that must be present, to be read after [`Table::finish`].
    pub fn want<'t>(&'t self, key: &str, hint: Option<&str>) -> Wanted<'t, 'a, 's> {
        self.take(key);
        Wanted {
            table: self,
            key: key.to_owned(),
            hint: hint.map(str::to_owned),
        }
    }

    /// The text a key's value is written as (the key is not taken).
    pub fn written(&self, key: &str) -> &'s str {
        self.map
            .get(key)
            .and_then(|v| self.doc.src.get(v.span()))
            .unwrap_or("")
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

    /// Where this value is, for an error about the file it names found later.
    pub fn origin(&self) -> crate::error::FileOrigin {
        crate::error::FileOrigin {
            location: self.doc.location(self.v.span().start),
            key: self.key.clone(),
            context: self.ctx.clone(),
        }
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

    /// Refuses `path` (this value, resolved) when it is a folder (unless `folder_ok`), a
    /// pipe, a device or a socket, saying what it is and `wanted`: what the key takes.
    pub fn require_file(&self, path: &Path, wanted: &str, folder_ok: bool) -> Result<()> {
        match crate::mesh::non_file_kind(path) {
            Some(what) if !(folder_ok && what == "a folder") => {
                Err(self.error(ErrorKind::NotAFile {
                    key: self.key.clone(),
                    context: self.ctx.clone(),
                    path: path.to_path_buf(),
                    what: what.to_owned(),
                    wanted: wanted.to_owned(),
                }))
            }
            _ => Ok(()),
        }
    }

    /// A value of a vocabulary ([`vocab::Vocabulary`]): its name or an alias, as every
    /// command-line flag of the same concept accepts; an unknown name is reported with the
    /// vocabulary's names.
    pub fn vocab<T: vocab::Vocabulary>(&self) -> Result<T> {
        let names: Vec<&str> = T::ALL.iter().map(|v| v.name()).collect();
        let s = match self.v.get_ref() {
            DeValue::String(s) => s.as_ref(),
            _ => return Err(self.wrong(&format!("a string, one of: {}", names.join(", ")))),
        };
        T::from_name(s).map_err(|_| {
            self.error(ErrorKind::UnknownName {
                key: self.key.clone(),
                context: self.ctx.clone(),
                what: T::CONCEPT.to_owned(),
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
            DeValue::Table(t) => Ok(Table::new(self.doc, t, self.v.span(), ctx)),
            _ => Err(self.wrong("a table")),
        }
    }
}
