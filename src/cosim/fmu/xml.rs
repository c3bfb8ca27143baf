//! The model description's text where `fmi` 0.8 does not read it: start tags and attributes,
//! the units of FMI 2 and FMI 3 variables, and an FMI 3 description (or archive) without the
//! float attributes its strict schema refuses.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

/// The text of every start tag `<tag ...>` in `xml` (attributes included, without the `<`).
pub(super) fn start_tags<'a>(xml: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag}");
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        // `<Float64` must not match `<Float64Type`.
        if after.starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/') {
            let end = after.find('>').unwrap_or(after.len());
            out.push(&after[..end]);
        }
        rest = after;
    }
    out
}

/// The value of attribute `name` in a start tag's text.
pub(super) fn attr(tag: &str, name: &str) -> Option<String> {
    let mut rest = tag;
    let key = format!("{name}=");
    while let Some(i) = rest.find(&key) {
        let before_ok = i == 0 || rest[..i].ends_with(char::is_whitespace);
        let after = &rest[i + key.len()..];
        let quote = after.chars().next()?;
        if before_ok && (quote == '"' || quote == '\'') {
            let body = &after[1..];
            let end = body.find(quote)?;
            return Some(
                body[..end]
                    .replace("&quot;", "\"")
                    .replace("&apos;", "'")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&"),
            );
        }
        rest = after;
    }
    None
}

/// The attributes of FMI 3 float variables that `fmi-schema` 0.8 does not know and refuses
/// (its parser is strict): the units are read here from the text, the rest is not used.
const FMI3_FLOAT_ATTRIBUTES_UNKNOWN_TO_FMI_SCHEMA: [&str; 6] = [
    "quantity",
    "unit",
    "displayUnit",
    "relativeQuantity",
    "unbounded",
    "nominal",
];

/// An FMI 3 model description `fmi-schema` 0.8 parses: its float variables without the
/// attributes it does not know (an FMU that gives a variable's unit directly would be
/// refused otherwise). Unchanged where there are none.
pub(super) fn fmi3_for_schema(xml: &str) -> std::borrow::Cow<'_, str> {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    let mut changed = false;
    while let Some(i) = rest.find("<Float") {
        let after = &rest[i..];
        let name_end = after[1..]
            .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
            .map_or(after.len(), |e| e + 1);
        let tag_name = &after[1..name_end];
        let end = after.find('>').map_or(after.len(), |e| e + 1);
        out.push_str(&rest[..i]);
        if tag_name == "Float64" || tag_name == "Float32" {
            let mut tag = after[..end].to_string();
            for a in FMI3_FLOAT_ATTRIBUTES_UNKNOWN_TO_FMI_SCHEMA {
                while let Some(t) = without_attr(&tag, a) {
                    tag = t;
                    changed = true;
                }
            }
            out.push_str(&tag);
        } else {
            out.push_str(&after[..end]);
        }
        rest = &after[end..];
    }
    if !changed {
        return std::borrow::Cow::Borrowed(xml);
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

/// A start tag's text without attribute `name` (and the space before it); None if it has
/// none.
fn without_attr(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=");
    let mut from = 0;
    while let Some(i) = tag[from..].find(&key).map(|i| i + from) {
        let starts_word = tag[..i].ends_with(char::is_whitespace);
        let body = &tag[i + key.len()..];
        let quote = body.chars().next()?;
        if starts_word && (quote == '"' || quote == '\'') {
            let close = body[1..].find(quote)? + 1;
            let start = tag[..i].trim_end().len();
            return Some(format!("{}{}", &tag[..start], &body[close + 1..]));
        }
        from = i + key.len();
    }
    None
}

/// The archive with its model description made parsable by `fmi-schema` 0.8
/// ([`fmi3_for_schema`]), in memory; None where it parses as it is.
pub(super) fn fmi3_archive_for_schema(path: &Path) -> Result<Option<Vec<u8>>, String> {
    let bad = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let f = std::fs::File::open(path).map_err(|e| bad(&e))?;
    let mut zip = zip::ZipArchive::new(f).map_err(|e| bad(&e))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| bad(&e))?
        .read_to_string(&mut xml)
        .map_err(|e| bad(&e))?;
    let fixed = fmi3_for_schema(&xml);
    if matches!(fixed, std::borrow::Cow::Borrowed(_)) {
        return Ok(None);
    }
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..zip.len() {
        let mut e = zip.by_index(i).map_err(|e| bad(&e))?;
        let name = e.name().to_string();
        if e.is_dir() {
            out.add_directory(name, zip::write::SimpleFileOptions::default())
                .map_err(|e| bad(&e))?;
            continue;
        }
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).map_err(|e| bad(&e))?;
        if name == "modelDescription.xml" {
            bytes = fixed.as_bytes().to_vec();
        }
        out.start_file(name, zip::write::SimpleFileOptions::default())
            .map_err(|e| bad(&e))?;
        std::io::Write::write_all(&mut out, &bytes).map_err(|e| bad(&e))?;
    }
    let cursor = out.finish().map_err(|e| bad(&e))?;
    Ok(Some(cursor.into_inner()))
}

/// FMI 2 units by variable name: the Real element's unit, else its declared type's.
pub(super) fn fmi2_units(xml: &str) -> BTreeMap<String, String> {
    let mut types = BTreeMap::new();
    // <SimpleType name="X"> <Real unit="U"/> </SimpleType>
    let mut rest = xml;
    while let Some(i) = rest.find("<SimpleType") {
        let block_end = rest[i..]
            .find("</SimpleType>")
            .map_or(rest.len(), |e| i + e);
        let block = &rest[i..block_end];
        if let (Some(name), Some(real)) = (
            start_tags(block, "SimpleType")
                .first()
                .and_then(|t| attr(t, "name")),
            start_tags(block, "Real").first().copied(),
        ) {
            if let Some(u) = attr(real, "unit") {
                types.insert(name, u);
            }
        }
        rest = &rest[block_end.max(i + 1)..];
    }
    let mut units = BTreeMap::new();
    let mut rest = xml;
    while let Some(i) = rest.find("<ScalarVariable") {
        let block_end = rest[i..]
            .find("</ScalarVariable>")
            .map_or(rest.len(), |e| i + e);
        let block = &rest[i..block_end];
        let name = start_tags(block, "ScalarVariable")
            .first()
            .and_then(|t| attr(t, "name"));
        if let (Some(name), Some(real)) = (name, start_tags(block, "Real").first().copied()) {
            let unit = attr(real, "unit")
                .or_else(|| attr(real, "declaredType").and_then(|t| types.get(&t).cloned()));
            if let Some(u) = unit {
                units.insert(name, u);
            }
        }
        rest = &rest[block_end.max(i + 1)..];
    }
    units
}

/// FMI 3 units by variable name: the Float element's unit, else its declared type's.
pub(super) fn fmi3_units(xml: &str) -> BTreeMap<String, String> {
    let mut types = BTreeMap::new();
    for tag in ["Float64Type", "Float32Type"] {
        for t in start_tags(xml, tag) {
            if let (Some(n), Some(u)) = (attr(t, "name"), attr(t, "unit")) {
                types.insert(n, u);
            }
        }
    }
    let mut units = BTreeMap::new();
    for tag in ["Float64", "Float32"] {
        for t in start_tags(xml, tag) {
            let Some(name) = attr(t, "name") else {
                continue;
            };
            let unit = attr(t, "unit")
                .or_else(|| attr(t, "declaredType").and_then(|d| types.get(&d).cloned()));
            if let Some(u) = unit {
                units.insert(name, u);
            }
        }
    }
    units
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi3_float_attributes_fmi_schema_refuses_are_taken_out_for_it() {
        let xml = r#"<ModelVariables><Float64 name="p" valueReference="1" unit="Pa" quantity='Pressure' causality="output"/><Float64Type name="P" unit="Pa"/><Int32 name="n" valueReference="2"/></ModelVariables>"#;
        let fixed = fmi3_for_schema(xml);
        assert_eq!(
            fixed,
            r#"<ModelVariables><Float64 name="p" valueReference="1" causality="output"/><Float64Type name="P" unit="Pa"/><Int32 name="n" valueReference="2"/></ModelVariables>"#
        );
        assert!(matches!(
            fmi3_for_schema("<Float64 name=\"q\"/>"),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn attributes_and_tags_are_read_from_the_description_text() {
        let xml = r#"<a><Float64Type name="P" unit="Pa"/><Float64 name="p" declaredType="P"/><Float64 name='q' unit="m"/></a>"#;
        assert_eq!(start_tags(xml, "Float64").len(), 2);
        let u = fmi3_units(xml);
        assert_eq!(u.get("p").map(String::as_str), Some("Pa"));
        assert_eq!(u.get("q").map(String::as_str), Some("m"));
        assert_eq!(
            attr(r#"x name="a &amp; b""#, "name").as_deref(),
            Some("a & b")
        );
        let xml2 = r#"<TypeDefinitions><SimpleType name="F"><Real unit="N"/></SimpleType></TypeDefinitions><ModelVariables><ScalarVariable name="f"><Real declaredType="F"/></ScalarVariable><ScalarVariable name="x"><Real unit="m" start="0"/></ScalarVariable><ScalarVariable name="n"><Integer/></ScalarVariable></ModelVariables>"#;
        let u2 = fmi2_units(xml2);
        assert_eq!(u2.get("f").map(String::as_str), Some("N"));
        assert_eq!(u2.get("x").map(String::as_str), Some("m"));
        assert!(!u2.contains_key("n"));
    }
}
