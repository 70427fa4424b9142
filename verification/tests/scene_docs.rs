//! `docs/scenes.md` documents every scene key the parser accepts, and only those.
//!
//! The keys the parser accepts are read off a parsed scene serialised to JSON, where an unset
//! optional key still appears (as null): a field added to a section shows up here without
//! anyone listing it. The scene has one table of each array kind so that their keys appear.

use galsph::scene::Scene;
use std::collections::BTreeSet;

const SCENE: &str = r#"
[run]
end_time = 1.0
output_interval = 0.1
domain = { min = [-1.0, -1.0], max = [2.0, 2.0] }
periodic = { x = [-1.0, 2.0], y = [-1.0, 2.0] }

[method]
dx = 0.1

[material]
rho0 = 1000.0
c0 = 10.0

[[fluid]]
shape = "rectangle"
min = [0.0, 0.0]
max = [1.0, 1.0]

[[fluid.modes]]
wavevector = [6.0, 0.0]
velocity = [0.1, 0.0]

[[wall]]
shape = "polyline"
points = [[0.0, 1.0], [0.0, 0.0]]
fluid = "left"
slip = "no_slip"
velocity = [0.0, 0.5]

[[inlet]]
from = [0.2, 0.5]
to = [0.4, 0.5]
velocity = [0.0, 1.0]
"#;

/// The dotted keys of `value` under `prefix`: objects are walked, an array of objects is walked
/// through its first element (an array table), anything else is a leaf.
fn keys(prefix: &str, value: &serde_json::Value, out: &mut BTreeSet<String>) {
    let object = match value {
        serde_json::Value::Object(o) => Some(o),
        serde_json::Value::Array(a) => a.first().and_then(|v| v.as_object()),
        _ => None,
    };
    let Some(object) = object else { return };
    for (name, v) in object {
        let key = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        out.insert(key.clone());
        keys(&key, v, out);
    }
}

/// The keys of the tables' first columns in `docs/scenes.md`: "| `key` |".
fn documented() -> BTreeSet<String> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/scenes.md");
    let text = std::fs::read_to_string(path).expect("docs/scenes.md is readable");
    text.lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`').map(|(k, _)| k.to_string()))
        .collect()
}

#[test]
fn every_scene_key_is_documented_and_every_documented_key_is_parsed() {
    let scene = Scene::from_toml(SCENE).expect("the scene parses");
    let mut accepted = BTreeSet::new();
    keys("", &serde_json::to_value(&scene).unwrap(), &mut accepted);
    // the sections themselves are tables, not keys
    for section in [
        "run",
        "method",
        "material",
        "fluid",
        "wall",
        "inlet",
        "safeguards",
    ] {
        accepted.remove(section);
    }
    let documented = documented();
    let missing: Vec<_> = accepted.difference(&documented).collect();
    let stale: Vec<_> = documented.difference(&accepted).collect();
    assert!(
        missing.is_empty(),
        "keys not in docs/scenes.md: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "docs/scenes.md keys the parser refuses: {stale:?}"
    );
}

#[test]
fn the_key_reader_sees_an_undocumented_key() {
    // the check above can fail: a key of the parser that the page leaves out is found
    let mut accepted = BTreeSet::new();
    keys(
        "",
        &serde_json::json!({"run": {"end_time": 1.0, "new_key": null}}),
        &mut accepted,
    );
    assert!(accepted.contains("run.new_key"));
    assert!(!documented().contains("run.new_key"));
}
