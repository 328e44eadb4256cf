//! External entities of TORCS XML, resolved by hand because roxmltree (like
//! any non-validating parser) does not load them.
//!
//! A track file's DOCTYPE declares `<!ENTITY name SYSTEM "relative/path.xml">`
//! with paths relative to the track file's folder. Each `&name;` in the body
//! is replaced by the referenced file's content (its XML declaration and
//! DOCTYPE removed, its own entities resolved the same way, relative to its
//! own folder). References to undeclared entities (e-track-4 uses
//! `&default-objects;` without declaring it) or to files that cannot be read
//! are dropped, as TORCS's loader tolerates them. Internal entities
//! (`<!ENTITY name "text">`) are substituted by their text. The five XML
//! character entities and character references (`&#...;`) are kept for the
//! XML parser. The DOCTYPE itself is removed.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::error::{Result, SimError};

/// Deepest nesting of included files (a guard against an entity cycle).
const MAX_DEPTH: usize = 8;
/// Largest resolved document, bytes (a guard against runaway inclusion).
const MAX_BYTES: usize = 64 << 20;

/// What an entity stands for.
enum Entity {
    /// A file, already joined to the declaring file's folder.
    File(PathBuf),
    /// Literal replacement text.
    Text(String),
}

/// Resolves the entities of `text`, read from a file in folder `dir`, and
/// returns the XML without its DOCTYPE. `origin` names the file in errors.
pub fn resolve(text: &str, dir: &Path, origin: &str) -> Result<String> {
    resolve_depth(text, dir, origin, 0)
}

fn resolve_depth(text: &str, dir: &Path, origin: &str, depth: usize) -> Result<String> {
    let (before, subset, after) = split_doctype(text, origin)?;
    let decls = subset.map(|s| declarations(s, dir)).unwrap_or_default();
    let mut out = String::with_capacity(text.len());
    out.push_str(before);
    substitute(after, &decls, origin, depth, &mut out)?;
    Ok(out)
}

/// Splits `text` into (before the DOCTYPE, its internal subset if any, after
/// it). Without a DOCTYPE: (text, None, "").
fn split_doctype<'a>(text: &'a str, origin: &str) -> Result<(&'a str, Option<&'a str>, &'a str)> {
    let Some(start) = find_outside_comments(text, "<!DOCTYPE") else {
        return Ok((text, None, ""));
    };
    let unterminated = || SimError::track(origin, "malformed XML: unterminated <!DOCTYPE");
    let rest = &text[start..];
    let bytes = rest.as_bytes();
    let mut i = "<!DOCTYPE".len();
    let mut quote: Option<u8> = None;
    let mut subset = None;
    while i < bytes.len() {
        let b = bytes[i];
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'[' => {
                let end = subset_end(&rest[i + 1..]).ok_or_else(unterminated)?;
                subset = Some(&rest[i + 1..i + 1 + end]);
                i += end + 1;
            }
            None if b == b'>' => {
                return Ok((&text[..start], subset, &rest[i + 1..]));
            }
            None => {}
        }
        i += 1;
    }
    Err(unterminated())
}

/// Offset of the `]` closing an internal subset, skipping comments and
/// quoted strings.
fn subset_end(s: &str) -> Option<usize> {
    let bytes = s.as_bytes();
    let mut i = 0;
    let mut quote: Option<u8> = None;
    while i < bytes.len() {
        let b = bytes[i];
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if bytes[i..].starts_with(b"<!--") => {
                i += s.get(i..)?.find("-->")? + 2;
            }
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b']' => return Some(i),
            None => {}
        }
        i += 1;
    }
    None
}

/// The first `pat` in `s` that is not inside a comment.
fn find_outside_comments(s: &str, pat: &str) -> Option<usize> {
    let mut i = 0;
    while i < s.len() {
        let rest = &s[i..];
        let next_pat = rest.find(pat)?;
        match rest.find("<!--") {
            Some(c) if c < next_pat => match rest[c..].find("-->") {
                Some(e) => i += c + e + 3,
                None => return None,
            },
            _ => return Some(i + next_pat),
        }
    }
    None
}

/// The `<!ENTITY ...>` declarations of an internal subset.
fn declarations(subset: &str, dir: &Path) -> HashMap<String, Entity> {
    let mut map = HashMap::new();
    let mut rest = subset;
    while let Some(p) = find_outside_comments(rest, "<!ENTITY") {
        rest = &rest[p + "<!ENTITY".len()..];
        let end = rest.find('>').unwrap_or(rest.len());
        let decl = &rest[..end];
        rest = &rest[end..];
        let mut words = decl.split_whitespace();
        let Some(name) = words.next() else {
            continue;
        };
        if name == "%" {
            continue; // parameter entities are DTD-only
        }
        let tail = decl.trim_start()[name.len()..].trim_start();
        let entity = if let Some(t) = tail.strip_prefix("SYSTEM") {
            quoted(t).map(|p| Entity::File(dir.join(p)))
        } else if let Some(t) = tail.strip_prefix("PUBLIC") {
            // PUBLIC "id" "uri": the second literal is the file.
            quoted(t).and_then(|id| {
                let after = t.trim_start()[id.len() + 2..].trim_start();
                quoted(after).map(|p| Entity::File(dir.join(p)))
            })
        } else {
            quoted(tail).map(|v| Entity::Text(v.to_string()))
        };
        if let Some(e) = entity {
            // The first declaration of a name is binding (XML 1.0, 4.2).
            map.entry(name.to_string()).or_insert(e);
        }
    }
    map
}

/// The content of the quoted literal `s` starts with (after whitespace).
fn quoted(s: &str) -> Option<&str> {
    let s = s.trim_start();
    let q = s.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let body = &s[1..];
    body.find(q).map(|e| &body[..e])
}

/// Copies `body` to `out`, replacing entity references outside comments
/// and CDATA sections.
fn substitute(
    body: &str,
    decls: &HashMap<String, Entity>,
    origin: &str,
    depth: usize,
    out: &mut String,
) -> Result<()> {
    let mut i = 0;
    while i < body.len() {
        let rest = &body[i..];
        let verbatim = [("<!--", "-->"), ("<![CDATA[", "]]>")]
            .into_iter()
            .find(|(open, _)| rest.starts_with(open));
        if let Some((_, close)) = verbatim {
            let end = rest.find(close).map_or(rest.len(), |e| e + close.len());
            out.push_str(&rest[..end]);
            i += end;
            continue;
        }
        let c = rest.chars().next().unwrap_or(' ');
        if c == '&'
            && let Some(semi) = rest[1..].find(';')
        {
            let name = &rest[1..1 + semi];
            if is_name(name) && !matches!(name, "amp" | "lt" | "gt" | "quot" | "apos") {
                match decls.get(name) {
                    Some(Entity::Text(t)) => out.push_str(t),
                    Some(Entity::File(p)) if depth < MAX_DEPTH => {
                        if let Ok(inner) = super::read_text(p) {
                            let inner_dir = p.parent().unwrap_or(Path::new("."));
                            let resolved = resolve_depth(&inner, inner_dir, origin, depth + 1)?;
                            out.push_str(strip_xml_decl(&resolved));
                            if out.len() > MAX_BYTES {
                                return Err(SimError::track(
                                    origin,
                                    format!(
                                        "entity &{name}; expands the file beyond {} MiB",
                                        MAX_BYTES >> 20
                                    ),
                                ));
                            }
                        }
                    }
                    _ => {} // undeclared, unreadable or too deep: dropped
                }
                i += semi + 2;
                continue;
            }
        }
        out.push(c);
        i += c.len_utf8();
    }
    Ok(())
}

/// Whether `s` is an XML name (not a character reference like `#38`).
fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_alphabetic() || c == '_' || c == ':')
        && chars.all(|c| c.is_alphanumeric() || matches!(c, '_' | ':' | '-' | '.'))
}

/// `s` without a leading byte-order mark and `<?xml ...?>` declaration.
fn strip_xml_decl(s: &str) -> &str {
    let t = s.trim_start_matches('\u{feff}').trim_start();
    if t.starts_with("<?xml")
        && let Some(e) = t.find("?>")
    {
        return &t[e + 2..];
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_undeclared_and_missing_and_keeps_char_entities() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("inc.xml"),
            "<?xml version=\"1.0\"?>\n<!DOCTYPE x>\n<b>inc</b>",
        )
        .unwrap();
        let text = "<?xml version=\"1.0\"?>\n<!DOCTYPE p SYSTEM \"x.dtd\" [\n<!-- c ] -->\n\
                    <!ENTITY inc SYSTEM \"inc.xml\">\n<!ENTITY gone SYSTEM \"nope.xml\">\n\
                    <!ENTITY t \"txt\">\n]>\n<p>&inc;&gone;&undeclared;&t;&amp;&#38;<!-- &inc; --></p>";
        let out = resolve(text, dir.path(), "f.xml").unwrap();
        assert!(!out.contains("DOCTYPE"), "{out}");
        assert!(
            out.contains("<b>inc</b>txt&amp;&#38;<!-- &inc; --></p>"),
            "{out}"
        );
    }

    proptest::proptest! {
        #[test]
        fn never_panics(parts in proptest::collection::vec(
            proptest::sample::select(vec![
                "<!DOCTYPE", "[", "]", ">", "<!--", "-->", "&", ";", "a", "é", "\"",
                "<!ENTITY", " SYSTEM ", " PUBLIC ", "'", "<![CDATA[", "]]>", "&amp;", "&#38;",
            ]),
            0..40,
        )) {
            let text: String = parts.concat();
            let _ = resolve(&text, Path::new("/nonexistent"), "f.xml");
        }
    }

    #[test]
    fn unterminated_doctype_is_an_error() {
        let e = resolve("<!DOCTYPE p [ <!ENTITY a \"b\">", Path::new("."), "f.xml").unwrap_err();
        assert!(e.to_string().contains("f.xml"), "{e}");
    }
}
