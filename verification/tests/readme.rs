//! The README as a newcomer pastes it: every `cargo run` line in a code block parses as a
//! `galsph` command line, and the scene files it names exist; a line that runs a package's
//! example names one that exists; a script it runs exists and is executable.

use clap::Parser;
use galsph_verify::cli::Cli;
use std::path::Path;

#[test]
fn every_cargo_run_line_of_the_readme_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut in_block = false;
    let mut checked = 0;
    for line in readme.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        let line = line.trim();
        // a script of the project's (the peers' side-by-side run) exists and can be run
        if in_block && line.ends_with(".sh") && !line.contains(' ') {
            let script = root.join(line);
            let mode = std::fs::metadata(&script)
                .unwrap_or_else(|e| panic!("README runs {line}: {e}"))
                .permissions();
            use std::os::unix::fs::PermissionsExt;
            assert!(
                mode.mode() & 0o111 != 0,
                "README runs {line}, not executable"
            );
            checked += 1;
            continue;
        }
        if !in_block || !line.starts_with("cargo run") {
            continue;
        }
        // a trailing shell comment is not part of the command
        let line = line.split(" #").next().unwrap_or(line).trim();
        let words: Vec<&str> = line.split_whitespace().collect();
        // an example of a package (`-p galsph-bench --example performance`) is not a `galsph`
        // command line: its source must exist
        if let Some(k) = words.iter().position(|w| *w == "--example") {
            let example = words.get(k + 1).expect("--example names an example");
            let package = match words.iter().position(|w| *w == "-p") {
                Some(p) => words[p + 1],
                None => "galsph-verify",
            };
            let dir = match package {
                "galsph-bench" => "benchmarks",
                "galsph" => "solver",
                _ => "verification",
            };
            let source = root
                .join(dir)
                .join("examples")
                .join(format!("{example}.rs"));
            assert!(
                source.exists(),
                "README runs {line}, but {} does not exist",
                source.display()
            );
            checked += 1;
            continue;
        }
        let args = match words.iter().position(|w| *w == "--") {
            Some(i) => &words[i + 1..],
            None => &[][..],
        };
        let parsed = Cli::try_parse_from(std::iter::once("galsph").chain(args.iter().copied()));
        if let Err(e) = parsed {
            panic!("README line does not parse: {line}\n{e}");
        }
        for a in args.iter().filter(|a| a.ends_with(".toml")) {
            assert!(
                root.join(a).exists(),
                "README names {a}, which does not exist"
            );
        }
        checked += 1;
    }
    assert!(!in_block, "unclosed code block");
    assert!(checked >= 3, "only {checked} cargo run lines found");
}

#[test]
fn the_readme_is_for_users_and_short() {
    // measurements go to docs/findings/ or a report: the README stays a user's page
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines <= 250, "README.md has {lines} lines, more than 250");
}

#[test]
fn every_toml_block_of_the_readme_is_a_scene_that_builds() {
    // a newcomer copies the README's scene into a file: it must parse, validate and assemble
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in readme.lines() {
        let fence = line.trim_start();
        match &mut current {
            None if fence.starts_with("```toml") => current = Some(String::new()),
            Some(text) if fence.starts_with("```") => {
                blocks.push(std::mem::take(text));
                current = None;
            }
            Some(text) => {
                text.push_str(line);
                text.push('\n');
            }
            None => {}
        }
    }
    assert!(!blocks.is_empty(), "the README shows no scene");
    for text in blocks {
        let scene = galsph::scene::Scene::from_toml(&text)
            .unwrap_or_else(|e| panic!("the README's scene does not parse: {e}"));
        if let Err(e) = scene.build() {
            panic!("the README's scene does not build: {e}");
        }
    }
}

/// The figures the README keeps, the recommended scheme's coefficients, are the code's and
/// those every gated run of the reports ran with: a README, a default or a report that moved
/// alone fails here (a change of default regenerates the reports with it).
#[test]
fn the_readmes_coefficients_are_the_codes_and_the_reports() {
    use galsph::method::{
        Stabilisers, RECOMMENDED_DENSITY_DIFFUSION, RECOMMENDED_HOURGLASS, RECOMMENDED_SHIFTING,
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    // "(β = 0.5)": the number after "(<symbol> = " up to ")"
    let figure = |symbol: &str| -> f64 {
        let key = format!("({symbol} = ");
        let start = readme
            .find(&key)
            .unwrap_or_else(|| panic!("the README gives no {key}…)"))
            + key.len();
        let end = start + readme[start..].find(')').expect("a closing parenthesis");
        readme[start..end]
            .parse()
            .unwrap_or_else(|e| panic!("{key}{}): {e}", &readme[start..end]))
    };
    let kept = [
        ("β", "hourglass", RECOMMENDED_HOURGLASS),
        ("A", "shifting", RECOMMENDED_SHIFTING),
        ("δ", "delta", RECOMMENDED_DENSITY_DIFFUSION),
    ];
    for study in ["dam_break", "drop_impact", "mould_filling"] {
        let path = root.join("reports").join(study).join("metrics.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let metrics: serde_json::Value = serde_json::from_str(&text).unwrap();
        let runs = metrics["results"]["convergence"].as_array().expect("runs");
        assert!(!runs.is_empty(), "{study}: no gated runs");
        for (symbol, key, code) in kept {
            assert_eq!(figure(symbol), code, "README's {symbol} against the code");
            for run in runs {
                let used = run["case"]["stabilisers"][key].as_f64();
                assert_eq!(used, Some(code), "{study}: {key} of a gated run");
            }
        }
        // and the stabiliser the README says the scheme does not have
        let bulk = Stabilisers::recommended().bulk();
        for run in runs {
            let used = run["case"]["stabilisers"]["bulk"].as_f64();
            assert_eq!(used, Some(bulk), "{study}: bulk viscosity of a gated run");
        }
    }
}
