//! The README's command lines, run as a user would: every `occupant …`
//! line of its ```sh blocks, in order, then those of the guides
//! (`docs/guide/*.md`, by file name), from a temporary folder holding a
//! copy of `scenarios/`, with the built binary. A line must not error
//! (exit 2) or crash; `check` and `compare` may give their verdict (0 or 1).
//! `cargo …` lines (building the tool) are left to CI itself, and so are the
//! batch schedulers' job scripts, which the README shows as ```bash.

use assert_cmd::Command;
use std::path::Path;

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// The lines of every ```sh block, comments and blank lines dropped.
fn sh_lines(markdown: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut inside = false;
    for line in markdown.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            inside = !inside && trimmed == "```sh";
            continue;
        }
        if inside && !trimmed.is_empty() && !trimmed.starts_with('#') {
            lines.push(trimmed.to_owned());
        }
    }
    lines
}

#[test]
fn every_occupant_command_of_the_readme_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let commands: Vec<String> = sh_lines(&readme)
        .into_iter()
        .filter(|l| l.starts_with("occupant "))
        .collect();
    assert!(
        commands.len() >= 5,
        "the README shows its commands in ```sh blocks: {commands:?}"
    );
    let mut guides: Vec<_> = std::fs::read_dir(root.join("docs/guide"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    guides.sort();
    let mut commands = commands;
    for guide in &guides {
        let text = std::fs::read_to_string(guide).unwrap();
        commands.extend(
            sh_lines(&text)
                .into_iter()
                .filter(|l| l.starts_with("occupant ")),
        );
    }
    let dir = tempfile::tempdir().unwrap();
    copy_dir(&root.join("scenarios"), &dir.path().join("scenarios"));
    for line in &commands {
        // no quoting in the README's lines: plain words
        let words: Vec<&str> = line.split_whitespace().skip(1).collect();
        let out = Command::cargo_bin("occupant")
            .unwrap()
            .args(&words)
            .current_dir(dir.path())
            .env_remove("GITHUB_STEP_SUMMARY")
            .output()
            .unwrap();
        let code = out.status.code();
        let verdict_command = matches!(words.first(), Some(&"check") | Some(&"compare"));
        assert!(
            code == Some(0) || (verdict_command && code == Some(1)),
            "README line `{line}` exited {code:?}:\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// `docs/reference/commands.md` is the CLI's own help (written by
/// `docs/reference/commands.sh`): every command's `--help`, as the binary
/// prints it now, stands in it verbatim, so a changed option cannot leave
/// the reference behind.
#[test]
fn regress_command_reference_is_the_binarys_help() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference = std::fs::read_to_string(root.join("docs/reference/commands.md")).unwrap();
    let mut commands = vec![vec!["--help"]];
    for c in ["run", "check", "compare", "hic", "filter", "sweep", "merge"] {
        commands.push(vec![c, "--help"]);
    }
    for args in commands {
        let out = Command::cargo_bin("occupant")
            .unwrap()
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "occupant {args:?}");
        let help = String::from_utf8(out.stdout).unwrap();
        assert!(
            reference.contains(&format!("```text\n{help}```")),
            "docs/reference/commands.md does not hold `occupant {}` as the binary prints it: \
             run docs/reference/commands.sh target/release/occupant",
            args.join(" ")
        );
    }
}

/// Every channel of the history CSVs is in the column reference and in the
/// README's channel table.
#[test]
fn regress_channel_reference_names_every_channel() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let table = &readme[readme.find("## The channels").expect("a channel table")..];
    let table = &table[..table[3..].find("\n## ").map_or(table.len(), |i| i + 3)];
    for c in occupant::history::Channel::ALL {
        assert!(
            table.contains(&format!("`{}`", c.name())),
            "the README's channel table does not name `{}`",
            c.name()
        );
    }
    let reference = std::fs::read_to_string(root.join("docs/reference/channels.md")).unwrap();
    for c in occupant::history::Channel::ALL {
        assert!(
            reference.contains(&format!("`{}`", c.name())),
            "docs/reference/channels.md does not name the column `{}`",
            c.name()
        );
    }
}
