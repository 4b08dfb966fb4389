//! The page itself: the HTML template with its style, data, plotting library and script
//! inlined, and a Content-Security-Policy that lets exactly those two scripts run and forbids
//! every fetch (`default-src 'none'`: no script, style sheet, image, font or connection can
//! come from anywhere), so the page opens offline and cannot reach a network even if asked.

use base64::engine::general_purpose::STANDARD;
use base64::Engine;
use sha2::{Digest, Sha256};

/// The page's skeleton.
const TEMPLATE: &str = include_str!("page.html");
/// Its style sheet.
const STYLE: &str = include_str!("style.css");
/// Its script.
const APP: &str = include_str!("app.js");
/// The plotting library: a build of Apache ECharts (see `vendor/README.md`).
const LIBRARY: &str = include_str!("vendor/echarts.min.js");

/// The CSP source of an inline script: its SHA-256 in base64.
fn script_hash(text: &str) -> String {
    format!(
        "'sha256-{}'",
        STANDARD.encode(Sha256::digest(text.as_bytes()))
    )
}

/// The policy: only these scripts run; inline styles (the library sets them on its own
/// elements) and nothing else.
fn policy() -> String {
    format!(
        "default-src 'none'; script-src {} {}; style-src 'unsafe-inline'; img-src 'none'; font-src 'none'; connect-src 'none'; base-uri 'none'; form-action 'none'",
        script_hash(LIBRARY),
        script_hash(APP)
    )
}

/// Escapes text for HTML content and attribute values.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The template's slots, in the order they appear in it.
const SLOTS: [&str; 6] = [
    "<!--POLICY-->",
    "<!--TITLE-->",
    "/*STYLE*/",
    "<!--DATA-->",
    "<!--LIBRARY-->",
    "<!--APP-->",
];

/// The page: `title` (plain text) and `data_json` (already safe inside `<script>`).
pub fn assemble(title: &str, data_json: &str) -> String {
    let fills = [
        escape_html(&policy()),
        escape_html(title),
        STYLE.to_string(),
        data_json.to_string(),
        LIBRARY.to_string(),
        APP.to_string(),
    ];
    let mut out =
        String::with_capacity(TEMPLATE.len() + fills.iter().map(String::len).sum::<usize>());
    let mut rest = TEMPLATE;
    // Each slot is filled once, in order, from the template alone: the text filled in (the
    // library, the data) is never searched for slots.
    for (slot, fill) in SLOTS.iter().zip(&fills) {
        let at = rest
            .find(slot)
            .unwrap_or_else(|| panic!("page.html lacks its slot {slot}"));
        out.push_str(&rest[..at]);
        out.push_str(fill);
        rest = &rest[at + slot.len()..];
    }
    out.push_str(rest);
    out
}

/// Bytes of the page around its data (template, style, library, script).
pub fn fixed_bytes() -> usize {
    TEMPLATE.len() + STYLE.len() + LIBRARY.len() + APP.len() + policy().len() + 200
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_inlined_can_close_its_element() {
        for (name, text) in [("library", LIBRARY), ("script", APP)] {
            assert!(
                !text.to_ascii_lowercase().contains("</script"),
                "the {name} contains </script"
            );
        }
        assert!(!STYLE.to_ascii_lowercase().contains("</style"));
    }

    #[test]
    fn the_policy_names_the_scripts_that_run_and_forbids_fetching() {
        let page = assemble("a <b> & c", "{\"format\":1}");
        assert!(page.contains("<title>a &lt;b&gt; &amp; c"));
        assert!(page.contains("default-src &#39;none&#39;"));
        // The hashes are of exactly the text inside each <script> element.
        let between = |from: &str| {
            let start = page.find(from).unwrap() + from.len();
            let end = start + page[start..].find("</script>").unwrap();
            &page[start..end]
        };
        assert_eq!(between("<script id=\"chutesweep-library\">"), LIBRARY);
        assert_eq!(between("<script id=\"chutesweep-app\">"), APP);
        assert!(page.contains(&escape_html(&script_hash(LIBRARY))));
        assert!(page.contains(&escape_html(&script_hash(APP))));
        assert!(page.contains(
            "<script type=\"application/json\" id=\"chutesweep-data\">{\"format\":1}</script>"
        ));
        for slot in SLOTS {
            assert!(
                !page.contains(slot) || LIBRARY.contains(slot),
                "{slot} left"
            );
        }
    }
}
