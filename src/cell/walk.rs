//! Walking toml's span-keeping tree (`DeTable`) by hand, so that every check of a cell file can
//! point at the exact key or value it is about: typed reads of values, unknown keys with a
//! nearest-key suggestion, and the constructors of the located errors.

use std::ops::Range;
use std::sync::Arc;

use miette::{NamedSource, SourceSpan};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::error::{CellFileError, CellSource};
use crate::bounds::Range as Bound;
use crate::suggest::nearest_key;

pub(super) type Value<'i> = Spanned<DeValue<'i>>;

pub(super) fn span(range: Range<usize>) -> SourceSpan {
    (range.start, range.end - range.start).into()
}

/// `table`'s entry for `key`, with the key's own span.
pub(super) fn entry<'t, 'i>(
    table: &'t DeTable<'i>,
    key: &str,
) -> Option<(Range<usize>, &'t Value<'i>)> {
    table
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .map(|(k, v)| (k.span(), v))
}

/// A TOML type with its article, for messages.
fn a_type(value: &DeValue<'_>) -> &'static str {
    match value {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// The text being loaded and its name; builds the located errors.
pub(super) struct Ctx<'a> {
    pub text: &'a str,
    pub file: Arc<str>,
    /// What a key means, as a help line.
    pub meaning: fn(&str) -> &'static str,
    /// The range of a key's numbers (`None`: any finite number).
    pub range: fn(&str) -> Option<Bound>,
}

impl Ctx<'_> {
    pub fn src(&self) -> CellSource {
        Arc::new(NamedSource::new(&*self.file, self.text.to_owned()).with_language("toml"))
    }

    /// Fails on the first key of `table` not in `known`; `extra_help` (if any) replaces the
    /// meaning-based hint, for keys that exist elsewhere (another sensor kind's).
    pub fn check_keys(
        &self,
        table: &DeTable<'_>,
        known: &[&str],
        where_: &str,
        elsewhere: impl Fn(&str) -> Option<String>,
    ) -> Result<(), CellFileError> {
        for (key, _) in table.iter() {
            let name = key.get_ref().as_ref();
            if known.contains(&name) {
                continue;
            }
            let list = known.join(", ");
            let help = match (elsewhere(name), nearest_key(name, known)) {
                (Some(why), _) => format!("{why}; known keys here: {list}"),
                (None, Some(guess)) => format!("did you mean `{guess}`? known keys here: {list}"),
                (None, None) => format!("known keys here: {list}"),
            };
            return Err(CellFileError::UnknownKey {
                file: self.file.clone(),
                key: name.to_owned(),
                table: where_.to_owned(),
                src: self.src(),
                span: span(key.span()),
                help,
            });
        }
        Ok(())
    }

    pub fn missing(&self, field: &str, where_: &str, at: Range<usize>) -> CellFileError {
        CellFileError::MissingField {
            file: self.file.clone(),
            field: field.to_owned(),
            table: where_.to_owned(),
            src: self.src(),
            span: span(at),
            help: (self.meaning)(field).to_owned(),
        }
    }

    pub fn wrong_type(
        &self,
        key: &str,
        label: &str,
        expected: &'static str,
        value: &Value<'_>,
    ) -> CellFileError {
        CellFileError::WrongType {
            file: self.file.clone(),
            field: label.to_owned(),
            expected,
            found: a_type(value.get_ref()),
            src: self.src(),
            span: span(value.span()),
            help: (self.meaning)(key).to_owned(),
        }
    }

    pub fn invalid(
        &self,
        key: &str,
        label: &str,
        reason: String,
        at: Range<usize>,
    ) -> CellFileError {
        CellFileError::InvalidValue {
            file: self.file.clone(),
            field: label.to_owned(),
            reason,
            src: self.src(),
            span: span(at),
            help: (self.meaning)(key).to_owned(),
        }
    }

    pub fn string<'v>(
        &self,
        key: &str,
        label: &str,
        value: &'v Value<'_>,
    ) -> Result<&'v str, CellFileError> {
        value
            .get_ref()
            .as_str()
            .ok_or_else(|| self.wrong_type(key, label, "a string", value))
    }

    pub fn boolean(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<bool, CellFileError> {
        value
            .get_ref()
            .as_bool()
            .ok_or_else(|| self.wrong_type(key, label, "a boolean (true or false)", value))
    }

    pub fn integer(&self, key: &str, label: &str, value: &Value<'_>) -> Result<i64, CellFileError> {
        let DeValue::Integer(i) = value.get_ref() else {
            return Err(self.wrong_type(key, label, "an integer", value));
        };
        i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
            .map_err(|_| self.invalid(key, label, "not a 64-bit integer".to_owned(), value.span()))
    }

    pub fn number(&self, key: &str, label: &str, value: &Value<'_>) -> Result<f64, CellFileError> {
        let parsed = match value.get_ref() {
            DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .map(|n| n as f64)
                .ok(),
            DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
            _ => return Err(self.wrong_type(key, label, "a number", value)),
        };
        match parsed {
            // A number of the wrong sign for a positive quantity is left to the caller's
            // clearer "must be positive" (`positive`, `non_negative`).
            Some(n) if n.is_finite() => match (self.range)(key) {
                Some(range) if !range.contains(n) && (n > 0.0 || range.min < 0.0) => {
                    Err(CellFileError::OutOfRange {
                        file: self.file.clone(),
                        field: label.to_owned(),
                        reason: range.refusal(n),
                        src: self.src(),
                        span: span(value.span()),
                        help: (self.meaning)(key).to_owned(),
                    })
                }
                _ => Ok(n),
            },
            _ => Err(self.invalid(key, label, "not a finite number".to_owned(), value.span())),
        }
    }

    /// An array of exactly `N` numbers.
    pub fn numbers<const N: usize>(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<[f64; N], CellFileError> {
        let Some(array) = value.get_ref().as_array() else {
            let expected = match N {
                2 => "an array of 2 numbers",
                3 => "an array of 3 numbers",
                _ => "an array of numbers",
            };
            return Err(self.wrong_type(key, label, expected, value));
        };
        if array.len() != N {
            return Err(CellFileError::WrongLength {
                file: self.file.clone(),
                field: label.to_owned(),
                expected: N,
                found: array.len(),
                src: self.src(),
                span: span(value.span()),
                help: (self.meaning)(key).to_owned(),
            });
        }
        let mut out = [0.0; N];
        for (slot, element) in out.iter_mut().zip(array.iter()) {
            *slot = self.number(key, label, element)?;
        }
        Ok(out)
    }

    /// A number above zero.
    pub fn positive(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<f64, CellFileError> {
        let n = self.number(key, label, value)?;
        if n > 0.0 {
            Ok(n)
        } else {
            Err(self.invalid(
                key,
                label,
                format!("must be positive, found {n}", n = crate::numtext::Num(n)),
                value.span(),
            ))
        }
    }

    /// A number at or above zero.
    pub fn non_negative(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<f64, CellFileError> {
        let n = self.number(key, label, value)?;
        if n >= 0.0 {
            Ok(n)
        } else {
            Err(self.invalid(
                key,
                label,
                format!(
                    "must not be negative, found {n}",
                    n = crate::numtext::Num(n)
                ),
                value.span(),
            ))
        }
    }

    /// An array of `N` numbers, each above zero (sizes).
    pub fn positive_numbers<const N: usize>(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<[f64; N], CellFileError> {
        let values = self.numbers::<N>(key, label, value)?;
        let elements = value
            .get_ref()
            .as_array()
            .map(|a| a.iter().collect::<Vec<_>>());
        for (i, n) in values.iter().enumerate() {
            if *n <= 0.0 {
                let at = elements
                    .as_ref()
                    .and_then(|e| e.get(i))
                    .map_or(value.span(), |e| e.span());
                return Err(self.invalid(
                    key,
                    label,
                    format!("must be positive, found {n}", n = crate::numtext::Num(*n)),
                    at,
                ));
            }
        }
        Ok(values)
    }

    /// An input signal number, 1001..1999.
    pub fn input_signal(
        &self,
        key: &str,
        label: &str,
        value: &Value<'_>,
    ) -> Result<i64, CellFileError> {
        let signal = self.integer(key, label, value)?;
        if (1001..=1999).contains(&signal) {
            Ok(signal)
        } else {
            Err(CellFileError::BadSignal {
                file: self.file.clone(),
                field: label.to_owned(),
                signal,
                src: self.src(),
                span: span(value.span()),
            })
        }
    }

    /// The elements of an array of tables (`[[boxes]]`), each with its span; absent: none.
    pub fn tables<'t, 'i>(
        &self,
        root: &'t DeTable<'i>,
        key: &str,
    ) -> Result<Vec<(&'t DeTable<'i>, Range<usize>)>, CellFileError> {
        let Some((_, value)) = entry(root, key) else {
            return Ok(Vec::new());
        };
        let label = format!("`{key}`");
        let Some(array) = value.get_ref().as_array() else {
            let expected = match key {
                "boxes" => "an array of tables ([[boxes]])",
                "obstacles" => "an array of tables ([[obstacles]])",
                "sensors" => "an array of tables ([[sensors]])",
                _ => "an array of tables ([[events]])",
            };
            return Err(self.wrong_type(key, &label, expected, value));
        };
        let max = super::ranges::max_entries(key);
        if let Some(first_extra) = array.get(max) {
            return Err(CellFileError::TooMany {
                file: self.file.clone(),
                what: key.to_owned(),
                count: array.len(),
                max,
                src: self.src(),
                span: span(first_extra.span()),
            });
        }
        array
            .iter()
            .enumerate()
            .map(|(i, element)| match element.get_ref().as_table() {
                Some(table) => Ok((table, element.span())),
                None => Err(self.wrong_type(
                    key,
                    &format!("`{key}` entry {}", i + 1),
                    "a table",
                    element,
                )),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_key_suggestion() {
        let keys = ["name", "size", "xyz", "rpy", "mass", "colour"];
        assert_eq!(nearest_key("color", &keys), Some("colour"));
        assert_eq!(nearest_key("Mass", &keys), Some("mass"));
        assert_eq!(nearest_key("weight", &keys), None);
    }
}
