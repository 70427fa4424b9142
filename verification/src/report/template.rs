//! Report prose kept in Markdown templates beside the studies (`studies/*.md`), so that a study
//! file holds its configuration, gates and sections, and every figure in the prose comes from
//! the results or the code's constants.
//!
//! A template file holds sections, each opened by a line `<!-- section: NAME -->`; a section's
//! text runs to the next such line (or the end), trimmed of blank lines at either end.
//! Placeholders are `{name}`, filled by [`fill`]; `{{` and `}}` stand for braces.

use std::fmt::Display;

/// The template text of one study, compiled in (`include_str!`).
#[derive(Clone, Copy)]
pub struct Template(pub &'static str);

impl Template {
    /// The text of section `name`. A missing section is a bug of the harness, not of the
    /// user's input, and panics naming it (every study's quick report runs in `cargo test`).
    pub fn section(&self, name: &str) -> &'static str {
        let opening = format!("<!-- section: {name} -->");
        let start = self
            .0
            .find(&opening)
            .unwrap_or_else(|| panic!("report template: no section {name:?}"))
            + opening.len();
        let rest = &self.0[start..];
        let end = rest.find("<!-- section: ").unwrap_or(rest.len());
        rest[..end].trim_matches('\n')
    }

    /// Section `name` with its placeholders filled ([`fill`]).
    pub fn fill(&self, name: &str, values: &[(&str, &dyn Display)]) -> String {
        fill(self.section(name), values)
    }
}

/// `text` with every `{name}` replaced by its value. A placeholder without a value, or a value
/// that no placeholder uses, panics naming it: either is a template out of step with its study.
pub fn fill(text: &str, values: &[(&str, &dyn Display)]) -> String {
    let mut out = String::with_capacity(text.len());
    let mut used = vec![false; values.len()];
    let mut rest = text;
    while let Some(i) = rest.find(['{', '}']) {
        out.push_str(&rest[..i]);
        let tail = &rest[i..];
        if tail.starts_with("{{") || tail.starts_with("}}") {
            out.push_str(&tail[..1]);
            rest = &tail[2..];
            continue;
        }
        let close = tail
            .find('}')
            .filter(|_| tail.starts_with('{'))
            .unwrap_or_else(|| panic!("report template: unmatched brace in {tail:.40?}"));
        let name = &tail[1..close];
        let k = values
            .iter()
            .position(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("report template: no value for {{{name}}}"));
        used[k] = true;
        out.push_str(&values[k].1.to_string());
        rest = &tail[close + 1..];
    }
    out.push_str(rest);
    if let Some(k) = used.iter().position(|u| !u) {
        panic!("report template: the value {:?} is not used", values[k].0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "<!-- section: a -->\n\nx = {x} m, {{literal}}\n\n<!-- section: b -->\nb\n";

    #[test]
    fn sections_are_cut_and_filled() {
        let t = Template(TEXT);
        assert_eq!(t.fill("a", &[("x", &1.5)]), "x = 1.5 m, {literal}");
        assert_eq!(t.section("b"), "b");
    }

    #[test]
    #[should_panic(expected = "no value for {y}")]
    fn a_placeholder_without_a_value_is_caught() {
        fill("{y}", &[]);
    }

    #[test]
    #[should_panic(expected = "is not used")]
    fn a_value_without_a_placeholder_is_caught() {
        fill("none", &[("x", &1)]);
    }

    #[test]
    #[should_panic(expected = "no section")]
    fn a_missing_section_is_caught() {
        Template(TEXT).section("c");
    }
}
