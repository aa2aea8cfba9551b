//! Names from outside (CSV column names, file paths, messages) made safe
//! where they are written: in Markdown text and table cells, in XML text or
//! attributes, in a link's address, and as a file name. Used by every
//! renderer; nothing here knows a report. (HTML is escaped by its template
//! crate, maud.)

/// Text for one Markdown table cell: [`markdown_text`], and `|` escaped
/// too (GitHub's rule for a pipe inside a cell), so the cell can neither
/// end early nor break the row.
pub fn markdown_cell(text: &str) -> String {
    markdown_escape(text, Context::Cell)
}

/// Plain text for Markdown (a heading, a paragraph, a list item) that
/// renders as itself: line breaks and other control characters shown as a
/// space; `\`, `` ` ``, `*`, `~`, `$`, `<` always backslash-escaped; `_`
/// unless inside a word (`theta3_rad` stays as it is: an underscore
/// between letters or digits never emphasizes); `&` before a letter, digit
/// or `#` (an entity); `]` before `(` or `[` (a link, an image); and at the
/// start, what would open a block (`#`, `>`, `-`, `+`, `=`, `[`, `1.`,
/// `1)`) and leading spaces (a code block). What it leaves alone cannot
/// change how the text renders, so ordinary names and messages keep their
/// bytes.
pub fn markdown_text(text: &str) -> String {
    markdown_escape(text, Context::Start)
}

/// [`markdown_text`] for text that goes on after other text on its line
/// (what opens a block only matters at the start).
pub fn markdown_text_continued(text: &str) -> String {
    markdown_escape(text, Context::Inline)
}

/// [`markdown_text_continued`] for a link's text: every `[` and `]`
/// escaped too, so the text cannot end the link early.
pub fn markdown_link_text(text: &str) -> String {
    markdown_escape(text, Context::Link)
}

/// Where escaped Markdown text goes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Context {
    /// A table cell: no block opens there, but a pipe ends it.
    Cell,
    /// The start of a heading, paragraph or list item.
    Start,
    /// Further along a line.
    Inline,
    /// Between a link's brackets.
    Link,
}

fn markdown_escape(text: &str, context: Context) -> String {
    let cell = context == Context::Cell;
    let chars: Vec<char> = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let word = |i: Option<usize>| {
        i.and_then(|i| chars.get(i))
            .is_some_and(|c| c.is_alphanumeric())
    };
    // the digits of an ordered-list marker at the start: `12.` / `12)`
    let list_digits = chars.iter().take_while(|c| c.is_ascii_digit()).count();
    let list_marker =
        list_digits > 0 && list_digits <= 9 && matches!(chars.get(list_digits), Some('.' | ')'));
    let mut out = String::with_capacity(text.len() + 8);
    let mut leading = true;
    for (i, &c) in chars.iter().enumerate() {
        let at_start = leading && context == Context::Start;
        if at_start && c == ' ' {
            out.push_str("&#32;");
            continue;
        }
        leading = false;
        let escape = match c {
            '\\' | '`' | '*' | '~' | '$' | '<' => true,
            '|' => cell,
            '_' => !(word(i.checked_sub(1)) && word(Some(i + 1))),
            '&' => chars
                .get(i + 1)
                .is_some_and(|n| n.is_ascii_alphanumeric() || *n == '#'),
            '[' | ']' if context == Context::Link => true,
            ']' => matches!(chars.get(i + 1), Some('(' | '[')),
            '#' | '>' | '-' | '+' | '=' | '[' => at_start,
            '.' | ')' => context == Context::Start && list_marker && i == list_digits,
            _ => false,
        };
        if escape {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// A relative path for a Markdown link's address: every byte other than
/// ASCII letters, digits, `-`, `.`, `_`, `~` and `/` percent-encoded, so
/// the address cannot end early (a space, a parenthesis) or carry markup.
pub fn markdown_url(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/') {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Text for XML content and attribute values: markup escaped, a carriage
/// return as a character reference, and the characters XML 1.0 cannot hold
/// at all (control characters other than tab and line breaks) shown as
/// U+FFFD.
pub fn xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            // a parser reads a literal CR as a line break: keep it a CR
            '\r' => out.push_str("&#13;"),
            '\t' | '\n' => out.push(c),
            c if c.is_control() || matches!(c, '\u{FFFE}' | '\u{FFFF}') => out.push('\u{FFFD}'),
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// [`xml`] for an attribute value: tab and line breaks too as character
/// references, which a parser keeps (it turns literal ones into spaces).
pub fn xml_attr(text: &str) -> String {
    xml(text).replace('\t', "&#9;").replace('\n', "&#10;")
}

/// The longest file stem [`file_stems`] derives from a name, in bytes
/// (ASCII): far below every file system's 255, with room for a suffix.
pub const MAX_STEM: usize = 64;

/// A stable short tag of a name: the first 32 bits of its SHA-256 (only to
/// keep two names apart that sanitize alike).
fn tag(name: &str) -> u32 {
    use sha2::Digest as _;
    let digest = sha2::Sha256::digest(name.as_bytes());
    u32::from_be_bytes([digest[0], digest[1], digest[2], digest[3]])
}

/// One file stem per name, safe and unique, in the order given:
///
/// - a name made only of ASCII letters, digits, `_`, `-` and `.`, not
///   starting with `.`, and at most [`MAX_STEM`] bytes is kept as it is
///   (`theta2_rad` → `theta2_rad`);
/// - any other name has each run of characters other than ASCII letters,
///   digits, `_` and `-` replaced by one `_` (none kept at either end), is
///   cut to [`MAX_STEM`] bytes (`channel` when nothing is left), and gets
///   `-` and an 8-digit hex tag of the original name, so `a|b` and `a/b`
///   do not meet (`../x` → `x-…`, `/abs` → `abs-…`, `a|b` → `a_b-…`);
/// - a stem equal to an earlier one, ignoring case (file systems that
///   ignore case would merge them), gets `-2`, `-3`, … .
///
/// A stem never holds a path separator, never starts with a dot, and is
/// never empty: a file named after it stays in the folder it is written to.
pub fn file_stems<S: AsRef<str>>(names: &[S]) -> Vec<String> {
    file_stems_within(names, MAX_STEM)
}

/// [`file_stems`] with stems of at most `max` bytes before the tag (a
/// sweep's figure names two parameter keys).
pub fn file_stems_within<S: AsRef<str>>(names: &[S], max: usize) -> Vec<String> {
    let mut taken: Vec<String> = Vec::with_capacity(names.len());
    let mut stems = Vec::with_capacity(names.len());
    for name in names {
        let name = name.as_ref();
        let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
        let kept = !name.is_empty()
            && name.len() <= max
            && !name.starts_with('.')
            && name.chars().all(plain);
        let base = if kept {
            name.to_owned()
        } else {
            // runs of anything but letters, digits, '_' and '-' become one
            // '_'; none at either end
            let mut s = String::new();
            for c in name.chars() {
                if c.is_ascii_alphanumeric() || matches!(c, '_' | '-') {
                    s.push(c);
                } else if !s.ends_with('_') {
                    s.push('_');
                }
            }
            let mut s = s.trim_matches('_').to_owned();
            s.truncate(max);
            if s.is_empty() {
                s.push_str("channel");
            }
            format!("{s}-{:08x}", tag(name))
        };
        let mut stem = base.clone();
        let mut k = 2;
        while taken.contains(&stem.to_ascii_lowercase()) {
            stem = format!("{base}-{k}");
            k += 1;
        }
        taken.push(stem.to_ascii_lowercase());
        stems.push(stem);
    }
    stems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regress_a_pipe_cannot_split_a_markdown_cell() {
        assert_eq!(markdown_cell("a|b"), "a\\|b");
        assert_eq!(markdown_cell("a\\|b"), "a\\\\\\|b");
        assert_eq!(markdown_cell("a\nb\r|"), "a b \\|");
        // a row built from escaped cells has exactly its own separators
        let row = format!("| {} | {} |", markdown_cell("x|y"), markdown_cell("|"));
        let unescaped = row.replace("\\\\", "").replace("\\|", "");
        assert_eq!(unescaped.matches('|').count(), 3, "{row}");
    }

    #[test]
    fn val_a_file_stem_tag_is_the_sha256_prefix_of_the_name() {
        // `printf '%s' 'a|b' | sha256sum` → 0eab8a0a…; '../../../escaped' → e9d20ae4…
        assert_eq!(file_stems(&["a|b"]), ["a_b-0eab8a0a"]);
        assert_eq!(file_stems(&["../../../escaped"]), ["escaped-e9d20ae4"]);
    }

    #[test]
    fn ordinary_names_and_messages_keep_their_bytes_in_markdown() {
        for text in [
            "theta3_rad",
            "omega3_rad_per_s",
            "contact t ref. [ms]",
            "peak head acceleration [g]",
            "theta3_rad: max |difference| 1.600e-2 rad > tolerance 5.0e-4, worst at t = 0.0612 s",
            "a: judge it by an absolute bound: --max-abs a=VALUE (compare) or [tolerance] max_abs = { a = VALUE } (check)",
            "Compared span: 0–0.0099 s of the reference's 0–0.0199 s",
            "/tmp/x/scenarios/paper_impact.toml",
        ] {
            assert_eq!(markdown_text(text), text);
        }
        assert_eq!(markdown_cell("max |diff|"), "max \\|diff\\|");
        assert_eq!(markdown_cell("-1.800e-6"), "-1.800e-6");
    }

    #[test]
    fn regress_markdown_syntax_in_a_name_is_escaped() {
        assert_eq!(markdown_text("<b>x</b>"), "\\<b>x\\</b>");
        assert_eq!(
            markdown_text("`x` *y* _z_ ~s~ $m$"),
            "\\`x\\` \\*y\\* \\_z\\_ \\~s\\~ \\$m\\$"
        );
        assert_eq!(markdown_text("[l](u) ![i](v)"), "\\[l\\](u) ![i\\](v)");
        assert_eq!(markdown_text("a &amp; b & c"), "a \\&amp; b & c");
        assert_eq!(markdown_text("# h"), "\\# h");
        assert_eq!(markdown_text("12. x"), "12\\. x");
        assert_eq!(markdown_text("  x"), "&#32;&#32;x");
        assert_eq!(markdown_text("a\nb"), "a b");
        assert_eq!(markdown_text_continued("# h"), "# h");
        assert_eq!(markdown_cell("# h"), "# h", "no block opens in a cell");
        assert_eq!(markdown_link_text("a]b[c"), "a\\]b\\[c");
        assert_eq!(markdown_url("a b/(c).svg"), "a%20b/%28c%29.svg");
    }

    #[test]
    fn regress_xml_holds_only_what_xml_can() {
        assert_eq!(xml("a\u{1}b\rc\td\ne"), "a\u{FFFD}b&#13;c\td\ne");
        assert_eq!(xml_attr("a\nb\tc"), "a&#10;b&#9;c");
    }

    #[test]
    fn xml_escapes_markup() {
        assert_eq!(
            xml("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&apos;"
        );
    }

    #[test]
    fn regress_hostile_names_become_safe_unique_stems() {
        let long = "y".repeat(300);
        let names = [
            "theta2_rad",
            "../../../escaped",
            "/abs",
            "a|b",
            "a/b",
            "a_b",
            "",
            "|||",
            "..",
            ".hidden",
            long.as_str(),
            "A",
            "a",
            "C:\\x",
        ];
        let stems = file_stems(&names);
        assert_eq!(stems[0], "theta2_rad", "plain names are kept");
        assert_eq!(stems[5], "a_b");
        assert_eq!(stems[11], "A");
        assert_eq!(stems[12], "a-2", "names equal but for case do not meet");
        for (name, stem) in names.iter().zip(&stems) {
            assert!(!stem.is_empty(), "{name:?}");
            assert!(!stem.starts_with('.'), "{name:?} → {stem}");
            assert!(
                stem.chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')),
                "{name:?} → {stem}"
            );
            assert!(
                stem.len() <= MAX_STEM + 12,
                "{name:?} → {} bytes",
                stem.len()
            );
            let path = std::path::Path::new("out").join(format!("{stem}.svg"));
            assert_eq!(path.parent(), Some(std::path::Path::new("out")), "{name:?}");
        }
        let mut lower: Vec<String> = stems.iter().map(|s| s.to_ascii_lowercase()).collect();
        lower.sort();
        lower.dedup();
        assert_eq!(lower.len(), names.len(), "unique: {stems:?}");
        assert!(stems[1].starts_with("escaped-"), "{}", stems[1]);
        assert!(stems[6].starts_with("channel-"), "{}", stems[6]);
        assert!(stems[8].starts_with("channel-"), "{}", stems[8]);
        // the same names give the same stems every time
        assert_eq!(file_stems(&names), stems);
    }
}
