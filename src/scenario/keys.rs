//! The scenario key reference, generated from the raw structs' fields and
//! doc comments ([`super::raw`]): the one place a key, its unit, default
//! and rule are written. `docs/reference/scenario-keys.md` is this text;
//! a test compares them, and `UPDATE_DOCS=1` rewrites the file.

use super::raw::{
    KeyTable, RawAnalytic, RawContact, RawEngine, RawEnvironment, RawHead, RawInitial, RawOccupant,
    RawPanel, RawPulse, RawScenario, RawSimulation, RawTolerance, RawVehicle,
};

/// The top-level keys that are values, not tables, with their docs.
const TOP_LEVEL: [(&str, &str); 2] = [
    (
        "name",
        "The output folder's name. Required; 1 to 64 characters, only letters, digits, '-' and '_'.",
    ),
    ("description", "Free text for reports. Optional."),
];

/// One table of the reference: its header, what it is, its keys and docs.
struct Table {
    header: &'static str,
    keys: &'static [&'static str],
    docs: &'static [&'static str],
}

fn table<T: KeyTable>(header: &'static str) -> Table {
    Table {
        header,
        keys: T::KEYS,
        docs: T::DOCS,
    }
}

/// Every table, in the order of the reference.
fn tables() -> Vec<Table> {
    vec![
        table::<RawVehicle>("[vehicle]"),
        table::<RawOccupant>("[occupant]"),
        table::<RawInitial>("[initial]"),
        table::<RawEnvironment>("[environment]"),
        table::<RawSimulation>("[simulation]"),
        table::<RawAnalytic>("[analytic]"),
        table::<RawEngine>("[engine]"),
        table::<RawHead>("[head]"),
        table::<RawPanel>("[[panel]]"),
        table::<RawContact>("[contact]"),
        table::<RawPulse>("[pulse]"),
        table::<RawTolerance>("[tolerance]"),
    ]
}

/// A doc comment as one Markdown table cell: its lines joined, trimmed,
/// `|` escaped.
fn cell(doc: &str) -> String {
    doc.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
        .replace('|', "\\|")
}

/// The key reference as Markdown: every table, every key with its unit,
/// default and rule.
pub fn reference_markdown() -> String {
    let mut s = String::from(
        "# Scenario keys\n\n\
         <!-- Generated from the doc comments of src/scenario/raw.rs by \
         occupant::scenario::keys::reference_markdown(); do not edit by hand: \
         `UPDATE_DOCS=1 cargo test --lib scenario_keys_reference` rewrites it. -->\n\n\
         Every key a scenario file may hold, by table. Units are in the names (`_kg`, `_m`, \
         `_s`, `_rad`, `_n_per_m`, ...) and in SI. A key not listed here is refused, naming \
         the keys its table allows; a value that breaks its rule is refused naming the file, \
         its line and column, the key, the value and the rule (exit status 2).\n\n\
         ## Top level\n\n| key | unit, default and rule |\n| --- | --- |\n",
    );
    for (key, doc) in TOP_LEVEL {
        s.push_str(&format!("| `{key}` | {} |\n", cell(doc)));
    }
    for t in tables() {
        s.push_str(&format!(
            "\n## `{}`\n\n| key | unit, default and rule |\n| --- | --- |\n",
            t.header
        ));
        for (key, doc) in t.keys.iter().zip(t.docs) {
            s.push_str(&format!("| `{key}` | {} |\n", cell(doc)));
        }
    }
    s
}

/// Every top-level key the reference names: [`RawScenario::KEYS`].
pub fn top_level_keys() -> &'static [&'static str] {
    RawScenario::KEYS
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn regress_scenario_keys_reference_is_generated_from_the_raw_structs() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/scenario-keys.md");
        let text = reference_markdown();
        if std::env::var_os("UPDATE_DOCS").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &text).unwrap();
        }
        let written = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            written == text,
            "{} is not the reference the code generates: run `UPDATE_DOCS=1 cargo test --lib scenario_keys_reference`",
            path.display()
        );
    }

    #[test]
    fn regress_scenario_keys_reference_names_every_key_the_reader_takes() {
        // every documented key is one the raw structs take (an unknown one
        // would be refused), and every table has a doc per key
        for t in tables() {
            assert_eq!(t.keys.len(), t.docs.len(), "{}", t.header);
            for (key, doc) in t.keys.iter().zip(t.docs) {
                assert!(!cell(doc).is_empty(), "{}.{key} has a doc", t.header);
            }
        }
        let tables_named: Vec<&str> = tables()
            .iter()
            .map(|t| t.header.trim_matches(|c| c == '[' || c == ']'))
            .collect();
        for key in top_level_keys() {
            assert!(
                TOP_LEVEL.iter().any(|(k, _)| k == key) || tables_named.contains(key),
                "top-level `{key}` is in the reference"
            );
            // the reader takes it: a value of the wrong type is the
            // validation's to refuse, never an unknown key
            let text = if tables_named.contains(key) && *key != "panel" {
                format!("[{key}]\n")
            } else if *key == "panel" {
                "[[panel]]\n".to_owned()
            } else {
                format!("{key} = \"x\"\n")
            };
            let parsed = RawScenario::parse(&text, Path::new("k.toml"));
            assert!(parsed.is_ok(), "{key}: {:?}", parsed.err());
        }
        for t in tables() {
            let name = t.header.trim_matches(|c| c == '[' || c == ']');
            let open = if name == "panel" {
                "[[panel]]".to_owned()
            } else {
                format!("[{name}]")
            };
            for key in t.keys {
                let text = format!("{open}\n{key} = 1\n");
                let parsed = RawScenario::parse(&text, Path::new("k.toml"));
                assert!(parsed.is_ok(), "{name}.{key}: {:?}", parsed.err());
            }
            let unknown =
                RawScenario::parse(&format!("{open}\nnot_a_key = 1\n"), Path::new("k.toml"))
                    .unwrap_err()
                    .to_string();
            let expected = format!("unknown key `{name}");
            assert!(unknown.contains(&expected), "{unknown}");
            assert!(
                unknown.contains(&t.keys.join(", ")),
                "names the allowed keys: {unknown}"
            );
        }
    }
}
