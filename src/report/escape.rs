//! Names from outside (CSV column names, file paths) made safe where they
//! are written: in a Markdown table cell, in XML/HTML text or attributes,
//! and as a file name. Used by every report; nothing here knows a report.

/// Text for one Markdown table cell: `|` and `\` escaped (GitHub's rule for
/// a pipe inside a cell), line breaks and other control characters shown
/// as a space, so the cell can neither end early nor break the row.
pub fn markdown_cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '|' => out.push_str("\\|"),
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// Text for XML or HTML content and attribute values.
pub fn xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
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

/// The longest file stem [`file_stems`] derives from a name, in bytes
/// (ASCII): far below every file system's 255, with room for a suffix.
pub const MAX_STEM: usize = 64;

/// FNV-1a, 32 bits: a stable short tag of a name (not for security; only
/// to keep two names apart that sanitize alike).
fn tag(name: &str) -> u32 {
    name.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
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
