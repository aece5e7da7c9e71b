//! Parameter files: `name = value` for fields of [`Params::FIELDS`] (what `identify --out`
//! writes), loaded by a scenario as the controller's model (`[controller] model = "FILE"`) or as
//! the plant's parameters (`[plant] params = "FILE"`). Fields a file does not name keep the
//! published values; unknown names are refused with their line.

use std::collections::BTreeMap;
use std::path::Path;

use ce150_core::Params;
use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::file::FileError;

/// Values for some fields of [`Params`], in the order of [`Params::FIELDS`]; `None` keeps the
/// value of the parameters it is applied to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ParamSet {
    /// The values set, by field.
    pub values: [Option<f64>; Params::FIELDS.len()],
}

impl ParamSet {
    /// Whether it sets nothing.
    pub fn is_empty(&self) -> bool {
        self.values.iter().all(Option::is_none)
    }

    /// `base` with these values set (unchecked: validate afterwards).
    pub fn apply(&self, base: &Params) -> Params {
        let mut p = *base;
        for (f, v) in Params::FIELDS.iter().zip(&self.values) {
            if let Some(v) = v {
                (f.set)(&mut p, *v);
            }
        }
        p
    }

    /// Every field of `p`.
    pub fn of(p: &Params) -> Self {
        Self {
            values: std::array::from_fn(|i| Some((Params::FIELDS[i].get)(p))),
        }
    }
}

/// Parses a parameter file's text; `file` names it in errors. The values must make valid
/// parameters over the published ones.
///
/// ```
/// use ce150_core::Params;
/// let set = ce150_sim::param_file::parse("mgl = 0.04\nt1 = 0.35\n", "p.toml").unwrap();
/// assert_eq!(set.apply(&Params::default()).mgl, 0.04);
/// let e = ce150_sim::param_file::parse("mass = 1.0\n", "p.toml").unwrap_err();
/// assert!(e.to_string().starts_with("p.toml:1:1: unknown parameter \"mass\""));
/// ```
pub fn parse(src: &str, file: &str) -> Result<ParamSet, FileError> {
    let position = |span: std::ops::Range<usize>| {
        let before = &src[..span.start.min(src.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    };
    let err = |span: Option<std::ops::Range<usize>>, message: String| FileError {
        file: file.to_string(),
        position: span.map(position),
        message,
    };
    let table: BTreeMap<Spanned<String>, Spanned<f64>> =
        toml::from_str(src).map_err(|e| err(e.span(), e.message().trim().replace('\n', "; ")))?;
    let mut set = ParamSet::default();
    for (k, v) in &table {
        let Some(i) = Params::FIELDS.iter().position(|f| f.name == k.get_ref()) else {
            let names: Vec<&str> = Params::FIELDS.iter().map(|f| f.name).collect();
            return Err(err(
                Some(k.span()),
                format!(
                    "unknown parameter {:?} (parameters: {})",
                    k.get_ref(),
                    names.join(", ")
                ),
            ));
        };
        set.values[i] = Some(*v.get_ref());
    }
    if let Err(e) = set.apply(&Params::default()).validate() {
        let span = table
            .keys()
            .find(|k| k.get_ref() == e.field())
            .map(Spanned::span);
        return Err(err(span, format!("invalid parameters: {e}")));
    }
    Ok(set)
}

/// Largest parameter file read, bytes.
pub const MAX_BYTES: u64 = 1 << 20;

/// Reads and parses a parameter file (a regular file of at most [`MAX_BYTES`]).
pub fn load(path: &Path) -> Result<ParamSet, FileError> {
    let name = path.display().to_string();
    let fail = |message: String| FileError {
        file: name.clone(),
        position: None,
        message,
    };
    let src = match crate::file::read_bounded(path, MAX_BYTES) {
        Ok(src) => src,
        Err(crate::file::ReadError::TooLarge) => {
            return Err(fail("larger than 1 MiB; not a parameter file".into()));
        }
        Err(e) => return Err(fail(e.to_string())),
    };
    let src = String::from_utf8(src).map_err(|_| fail("not UTF-8 text".into()))?;
    parse(&src, &name)
}
