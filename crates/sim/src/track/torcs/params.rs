//! The TORCS parameter tree (`GfParm` files): nested `<section name=...>`
//! elements holding `<attnum name val unit>` and `<attstr name val>`.
//!
//! A section's path is its names joined by `/`; subsections keep file
//! order. When a name appears twice in one section the first one counts (as
//! TORCS reads corkscrew, e-track-2, ...); a section that appears twice under
//! one parent is merged into the first. Numbers are the leading numeric part
//! of `val` (`0x` means hex, `nan` and `inf` are read as such and rejected
//! later by whoever needs a finite value), converted to SI by
//! [`super::units::unit_factor`].
//!
//! TORCS loads a file whatever its attributes say. So an `attnum` whose
//! value is not a number or whose unit is not in gfParm's table, and an
//! element gfParm does not know, do not stop the parse: the attribute is
//! left out and the trouble recorded as a [`Problem`] of its section. The
//! caller decides which sections matter ([`Params::check`]).

pub use super::units::unit_factor;
use crate::error::{Result, SimError};

/// Something in a section TORCS would pass over: an attribute left out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The section's full path (empty at the top level).
    pub section: String,
    /// What is wrong, naming the attribute.
    pub message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.section.is_empty() {
            write!(f, "top level: {}", self.message)
        } else {
            write!(f, "section \"{}\", {}", self.section, self.message)
        }
    }
}

/// One `<section>`: its attributes and subsections.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Section {
    /// The section's own name.
    pub name: String,
    /// Full path from the root, names joined by `/`.
    pub path: String,
    nums: Vec<(String, f64)>,
    strs: Vec<(String, String)>,
    children: Vec<Section>,
}

impl Section {
    /// The numeric attribute `name`, in SI units (m, rad, fraction for %).
    pub fn num(&self, name: &str) -> Option<f64> {
        self.nums.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// The string attribute `name`.
    pub fn str(&self, name: &str) -> Option<&str> {
        self.strs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The direct subsection called `name`.
    pub fn child(&self, name: &str) -> Option<&Section> {
        self.children.iter().find(|c| c.name == name)
    }

    /// The direct subsections, in file order.
    pub fn children(&self) -> &[Section] {
        &self.children
    }

    /// The subsection at relative path `path` (names joined by `/`).
    pub fn get(&self, path: &str) -> Option<&Section> {
        path.split('/')
            .filter(|p| !p.is_empty())
            .try_fold(self, |s, name| s.child(name))
    }

    fn add_num(&mut self, name: &str, v: f64) {
        if self.num(name).is_none() {
            self.nums.push((name.to_string(), v));
        }
    }

    fn add_str(&mut self, name: &str, v: &str) {
        if self.str(name).is_none() {
            self.strs.push((name.to_string(), v.to_string()));
        }
    }

    fn child_mut(&mut self, name: &str) -> &mut Section {
        let i = match self.children.iter().position(|c| c.name == name) {
            Some(i) => i,
            None => {
                let path = if self.path.is_empty() {
                    name.to_string()
                } else {
                    format!("{}/{name}", self.path)
                };
                self.children.push(Section {
                    name: name.to_string(),
                    path,
                    ..Section::default()
                });
                self.children.len() - 1
            }
        };
        &mut self.children[i]
    }
}

/// A whole parameter file: the sections under its `<params>` root.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    root: Section,
    problems: Vec<Problem>,
}

impl Params {
    /// Parses XML (entities already resolved, no DOCTYPE). `origin` names
    /// the file in errors.
    pub fn parse(xml: &str, origin: &str) -> Result<Params> {
        let doc = roxmltree::Document::parse(xml)
            .map_err(|e| SimError::track(origin, format!("malformed XML: {e}")))?;
        let mut root = Section::default();
        let mut problems = Vec::new();
        read_section(doc.root_element(), &mut root, origin, &mut problems)?;
        Ok(Params { root, problems })
    }

    /// Every attribute left out while parsing, in file order.
    pub fn problems(&self) -> &[Problem] {
        &self.problems
    }

    /// Splits [`Params::problems`] by whether their section is `used`: the
    /// first in a used section is an error naming `origin`, the others are
    /// returned as warnings (`origin: section ..., ...`).
    pub fn check(&self, origin: &str, used: impl Fn(&str) -> bool) -> Result<Vec<String>> {
        if let Some(p) = self.problems.iter().find(|p| used(&p.section)) {
            return Err(SimError::track(origin, p.to_string()));
        }
        Ok(self
            .problems
            .iter()
            .map(|p| format!("{origin}: {p} (ignored: the track geometry does not use it)"))
            .collect())
    }

    /// The section at `path`, e.g. `Main Track/Track Segments`.
    pub fn section(&self, path: &str) -> Option<&Section> {
        self.root.get(path)
    }

    /// The numeric attribute `name` of the section at `path`.
    pub fn num(&self, path: &str, name: &str) -> Option<f64> {
        self.section(path).and_then(|s| s.num(name))
    }

    /// The string attribute `name` of the section at `path`.
    pub fn str(&self, path: &str, name: &str) -> Option<&str> {
        self.section(path).and_then(|s| s.str(name))
    }
}

fn read_section(
    node: roxmltree::Node,
    into: &mut Section,
    origin: &str,
    problems: &mut Vec<Problem>,
) -> Result<()> {
    for el in node.children().filter(|n| n.is_element()) {
        let attr_name = el.attribute("name");
        let tag = el.tag_name().name();
        match tag {
            "section" => {
                let name = attr_name.ok_or_else(|| missing(origin, into, "section", "name"))?;
                read_section(el, into.child_mut(name), origin, problems)?;
            }
            "attnum" => {
                let name = attr_name.ok_or_else(|| missing(origin, into, "attnum", "name"))?;
                match read_number(el) {
                    Ok(v) => into.add_num(name, v),
                    Err(m) => problems.push(Problem {
                        section: into.path.clone(),
                        message: format!("attnum \"{name}\": {m}"),
                    }),
                }
            }
            "attstr" => {
                let name = attr_name.ok_or_else(|| missing(origin, into, "attstr", "name"))?;
                into.add_str(name, el.attribute("val").unwrap_or(""));
            }
            other => problems.push(Problem {
                section: into.path.clone(),
                message: format!(
                    "unknown element <{other}>{} (gfParm knows section, attnum, attstr)",
                    attr_name.map_or(String::new(), |n| format!(" \"{n}\""))
                ),
            }),
        }
    }
    Ok(())
}

/// An `attnum`'s value in SI, or what is wrong with it.
fn read_number(el: roxmltree::Node) -> std::result::Result<f64, String> {
    let val = el.attribute("val").ok_or("has no val")?;
    let v = parse_number(val).ok_or_else(|| format!("val \"{val}\" is not a number"))?;
    let factor = match el.attribute("unit") {
        None => 1.0,
        Some(u) => unit_factor(u).ok_or_else(|| {
            format!(
                "unknown unit \"{u}\" (gfParm's units: m, km, cm, mm, ft, feet, in, inch, \
                 deg, rad, s, h, hour, day, kg, lb, lbs, slug, lbf, Pa, kPa, MPa, psi, rpm, \
                 mph, %, percent, combined with '.', '/' and '2')"
            )
        })?,
    };
    Ok(v * factor)
}

fn missing(origin: &str, s: &Section, tag: &str, attr: &str) -> SimError {
    let at = if s.path.is_empty() {
        "top level".to_string()
    } else {
        format!("section \"{}\"", s.path)
    };
    SimError::track(origin, format!("{at}: a <{tag}> without a {attr}"))
}

/// The leading numeric part of `s`, as C's `strtod` reads it: decimal with
/// optional fraction and exponent, `0x` hex integers, `nan`, `inf`; `None`
/// when there is no number at all.
pub fn parse_number(s: &str) -> Option<f64> {
    let t = s.trim_start();
    let (sign, body) = match t.as_bytes().first() {
        Some(b'-') => (-1.0, &t[1..]),
        Some(b'+') => (1.0, &t[1..]),
        _ => (1.0, t),
    };
    let lower = body.to_ascii_lowercase();
    if lower.starts_with("nan") {
        return Some(f64::NAN);
    }
    if lower.starts_with("inf") {
        return Some(sign * f64::INFINITY);
    }
    if let Some(hex) = lower.strip_prefix("0x") {
        let digits: String = hex.chars().take_while(|c| c.is_ascii_hexdigit()).collect();
        if !digits.is_empty() {
            let v = digits.chars().fold(0.0, |acc, c| {
                acc * 16.0 + f64::from(c.to_digit(16).unwrap_or(0))
            });
            return Some(sign * v);
        }
    }
    let b = body.as_bytes();
    let digits = |mut i: usize| {
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let int_end = digits(0);
    let mut end = int_end;
    if end < b.len() && b[end] == b'.' {
        end = digits(end + 1);
    }
    if end == 0 || (end == 1 && int_end == 0) {
        return None; // no digits (an empty string or a lone ".")
    }
    if end < b.len() && (b[end] == b'e' || b[end] == b'E') {
        let mut j = end + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let k = digits(j);
        if k > j {
            end = k;
        }
    }
    body[..end].parse::<f64>().ok().map(|v| sign * v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_like_strtod() {
        assert_eq!(parse_number("12.5"), Some(12.5));
        assert_eq!(parse_number(" -3e2xyz"), Some(-300.0));
        assert_eq!(parse_number("0x1F"), Some(31.0));
        assert_eq!(parse_number(".5"), Some(0.5));
        assert_eq!(parse_number("7."), Some(7.0));
        assert_eq!(parse_number("2e"), Some(2.0));
        assert!(parse_number("nan").unwrap().is_nan());
        assert_eq!(parse_number("abc"), None);
        assert_eq!(parse_number("."), None);
        assert_eq!(parse_number(""), None);
    }

    #[test]
    fn first_duplicate_wins_and_units_convert() {
        let xml = r#"<params><section name="A"><attnum name="w" val="1" unit="ft"/>
            <attnum name="w" val="2"/><section name="B"><attstr name="s" val="x"/>
            <attstr name="s" val="y"/></section></section></params>"#;
        let p = Params::parse(xml, "f.xml").unwrap();
        assert_eq!(p.num("A", "w"), Some(0.304801));
        assert_eq!(p.str("A/B", "s"), Some("x"));
        assert_eq!(p.section("A/B").unwrap().path, "A/B");
    }

    #[test]
    fn unknown_unit_names_file_section_and_attribute() {
        let xml = r#"<params><section name="A"><attnum name="w" val="1" unit="furlong"/>
            <attnum name="v" val="2"/></section></params>"#;
        let p = Params::parse(xml, "f.xml").unwrap();
        assert_eq!(p.num("A", "w"), None, "the attribute is left out");
        assert_eq!(
            p.num("A", "v"),
            Some(2.0),
            "the rest of the section is kept"
        );
        let e = p.check("f.xml", |s| s == "A").unwrap_err().to_string();
        assert!(
            e.contains("f.xml")
                && e.contains("\"A\"")
                && e.contains("\"w\"")
                && e.contains("furlong"),
            "{e}"
        );
    }

    #[test]
    fn problems_in_unused_sections_are_warnings() {
        let xml = r#"<params><section name="Local Info">
            <attnum name="time of day" val="12" unit="fortnight"/>
            <attnum name="rain" val="lots"/><attbool name="x" val="1"/>
            </section><section name="A"><attnum name="w" val="3" unit="hour"/></section></params>"#;
        let p = Params::parse(xml, "f.xml").unwrap();
        assert_eq!(p.num("A", "w"), Some(3.0 * 3600.0));
        let w = p.check("f.xml", |s| s == "A").unwrap();
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(
            w[0].contains("Local Info") && w[0].contains("fortnight"),
            "{w:?}"
        );
        assert!(w[1].contains("\"rain\"") && w[1].contains("lots"), "{w:?}");
        assert!(w[2].contains("<attbool>"), "{w:?}");
    }
}
