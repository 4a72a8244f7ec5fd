//! Structure-aware mutation of TOML documents: the document is parsed into a tree, 1–6 nodes
//! are mutated (values replaced by extremes of their type, types changed, keys dropped,
//! renamed or added, array elements dropped or duplicated, subtrees copied from elsewhere in
//! the document), the tree is written back, and one case in three also gets line-level
//! mutations of the text (duplicated keys, dropped or swapped lines, truncation, stray
//! characters).

use crate::values::{CaseRng, index};
use rand::RngExt;
use toml::{Table, Value};

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn collect(v: &Value, path: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                path.push(Step::Key(k.clone()));
                out.push(path.clone());
                collect(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Step::Index(i));
                out.push(path.clone());
                collect(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    let mut at = v;
    for s in path {
        at = match (s, at) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(at)
}

fn get<'a>(v: &'a Value, path: &[Step]) -> Option<&'a Value> {
    let mut at = v;
    for s in path {
        at = match (s, at) {
            (Step::Key(k), Value::Table(t)) => t.get(k)?,
            (Step::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(at)
}

/// Strings a file may hold in a key that names a file, an enum variant or free text.
const STRINGS: &[&str] = &[
    "",
    " ",
    ".",
    "..",
    "/",
    "nonexistent.toml",
    "../vehicles/flying-wing.toml",
    "../vehicles/patil-hodges-2006.toml",
    "../../vehicles/flying-wing.toml",
    "../climb-light.toml",
    "../../scenarios/climb-light.toml",
    "line",
    "circle",
    "waypoints",
    "clockwise",
    "counter-clockwise",
    "flexible",
    "deformed",
    "rigid",
    "lockstep",
    "inprocess",
    "realtime",
    "pil",
    "aeroelastic",
    "standin",
    "payload-step",
    "completed",
    "saturated",
    "diverged",
    "free-free",
    "clamped-free",
    "f32",
    "f64",
    "{scenario}",
    "{payload_kg}-{scenario}",
    "a/b",
    "ñ∂\u{7f}\u{202e}",
    "\u{0}",
];

fn extreme_float(r: &mut CaseRng, base: f64) -> f64 {
    match r.random_range(0..18u32) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => f64::MAX,
        4 => -f64::MAX,
        5 => f64::MIN_POSITIVE,
        6 => 5e-324,
        7 => 0.0,
        8 => -0.0,
        9 => -1.0,
        10 => 1e-300,
        11 => 1e12,
        12 => 1e30,
        13 => 9_007_199_254_740_993.0,
        14 => -base,
        15 => base * 1e6,
        16 => base * 1e-6,
        _ => base * (1.0 + r.random_range(-0.5..0.5)),
    }
}

fn extreme_int(r: &mut CaseRng, base: i64) -> i64 {
    match r.random_range(0..16u32) {
        0 => 0,
        1 => -1,
        2 => 1,
        3 => i64::MAX,
        4 => i64::MIN,
        5 => 1 << 31,
        6 => 1 << 32,
        7 => 1 << 40,
        8 => 1 << 53,
        9 => 1_000_000,
        10 => 1_000_000_000,
        11 => 1000,
        12 => base.saturating_add(1),
        13 => base.saturating_sub(1),
        14 => base.saturating_mul(1000),
        _ => r.random_range(-100..100),
    }
}

fn extreme_string(r: &mut CaseRng, base: &str) -> String {
    match r.random_range(0..6u32) {
        0 => "x".repeat(r.random_range(100..20_000)),
        1 => {
            // One character changed.
            let mut cs: Vec<char> = base.chars().collect();
            if !cs.is_empty() {
                let i = index(r, cs.len());
                cs[i] = ['-', '_', 'X', '/', '.', ' '][index(r, 6)];
            }
            cs.into_iter().collect()
        }
        2 => format!("{base}{base}"),
        _ => STRINGS[index(r, STRINGS.len())].to_string(),
    }
}

/// A scalar of a random type.
fn random_scalar(r: &mut CaseRng) -> Value {
    match r.random_range(0..5u32) {
        0 => Value::Float(extreme_float(r, 1.0)),
        1 => Value::Integer(extreme_int(r, 1)),
        2 => Value::String(extreme_string(r, "x")),
        3 => Value::Boolean(r.random_bool(0.5)),
        _ => Value::Array(vec![Value::Float(extreme_float(r, 1.0)); index(r, 4)]),
    }
}

/// The same value with its type changed.
fn retype(r: &mut CaseRng, v: &Value) -> Value {
    match v {
        Value::Float(x) => match r.random_range(0..4u32) {
            0 => Value::Integer(*x as i64),
            1 => Value::String(format!("{x}")),
            2 => Value::Array(vec![Value::Float(*x)]),
            _ => Value::Boolean(*x != 0.0),
        },
        Value::Integer(x) => match r.random_range(0..3u32) {
            0 => Value::Float(*x as f64 + 0.5),
            1 => Value::String(format!("{x}")),
            _ => Value::Table(Table::new()),
        },
        Value::String(s) => match r.random_range(0..3u32) {
            0 => Value::Integer(s.len() as i64),
            1 => Value::Array(vec![Value::String(s.clone())]),
            _ => Value::Table(Table::new()),
        },
        Value::Boolean(b) => match r.random_range(0..2u32) {
            0 => Value::String(format!("{b}")),
            _ => Value::Integer(i64::from(*b)),
        },
        Value::Array(a) => match r.random_range(0..3u32) {
            0 => a.first().cloned().unwrap_or(Value::Integer(0)),
            1 => Value::Array(Vec::new()),
            _ => Value::Table(Table::new()),
        },
        Value::Table(t) => match r.random_range(0..3u32) {
            0 => Value::Array(vec![Value::Table(t.clone()); 2]),
            1 => Value::Table(Table::new()),
            _ => Value::Float(1.0),
        },
        Value::Datetime(_) => Value::Float(1.0),
    }
}

/// Longest array the mutator grows (arrays are copied into bigger ones up to this length).
const MAX_ARRAY: usize = 64;

fn mutate_tree(r: &mut CaseRng, root: &mut Value) {
    let mut paths = Vec::new();
    collect(root, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return;
    }
    let path = paths[index(r, paths.len())].clone();
    let (parent_path, last) = path.split_at(path.len() - 1);
    let donor = get(root, &paths[index(r, paths.len())]).cloned();
    let op = r.random_range(0..14u32);
    let Some(node) = get_mut(root, &path) else {
        return;
    };
    match op {
        0..=4 => {
            let new = match &*node {
                Value::Float(x) => Value::Float(extreme_float(r, *x)),
                Value::Integer(x) => Value::Integer(extreme_int(r, *x)),
                Value::String(s) => Value::String(extreme_string(r, s)),
                Value::Boolean(b) => Value::Boolean(!*b),
                Value::Array(a) if !a.is_empty() => {
                    let i = index(r, a.len());
                    let mut a = a.clone();
                    a[i] = random_scalar(r);
                    Value::Array(a)
                }
                other => random_scalar_like(r, other),
            };
            *node = new;
        }
        5 | 6 => *node = retype(r, &*node),
        7 => *node = random_scalar(r),
        8 => {
            if let Some(d) = donor {
                *node = d;
            }
        }
        9 => {
            if let Value::Array(a) = node
                && !a.is_empty()
                && a.len() < MAX_ARRAY
            {
                let i = index(r, a.len());
                let x = a[i].clone();
                a.insert(i, x);
            } else if let Value::Table(t) = node {
                t.insert(
                    ["unknown_key", "Title", "end_time", "type_", "x"][index(r, 5)].to_string(),
                    random_scalar(r),
                );
            }
        }
        _ => {
            // Remove or rename the node in its parent.
            let Some(parent) = get_mut(root, parent_path) else {
                return;
            };
            match (parent, &last[0]) {
                (Value::Table(t), Step::Key(k)) => {
                    if let Some(v) = t.remove(k)
                        && op >= 12
                    {
                        let renamed = match r.random_range(0..3u32) {
                            0 => k.to_uppercase(),
                            1 => format!("{k}s"),
                            _ => k.replace('_', "-"),
                        };
                        t.insert(renamed, v);
                    }
                }
                (Value::Array(a), Step::Index(i)) if *i < a.len() => {
                    a.remove(*i);
                }
                _ => {}
            }
        }
    }
}

fn random_scalar_like(r: &mut CaseRng, v: &Value) -> Value {
    match v {
        Value::Array(_) => Value::Array(vec![random_scalar(r)]),
        _ => random_scalar(r),
    }
}

fn char_floor(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate_text(r: &mut CaseRng, text: &mut String) {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    match r.random_range(0..7u32) {
        0 | 1 => {
            // A duplicated key (or table header).
            let i = index(r, n);
            let l = lines[i].clone();
            lines.insert(index(r, n + 1), l);
        }
        2 => {
            lines.remove(index(r, n));
        }
        3 => lines.swap(index(r, n), index(r, n)),
        4 => {
            let i = index(r, n);
            let cut = char_floor(&lines[i], index(r, lines[i].len() + 1));
            lines[i].truncate(cut);
        }
        5 => {
            let i = index(r, n);
            let at = char_floor(&lines[i], index(r, lines[i].len() + 1));
            let s = [
                "=", "[", "]", "\"", "{", "}", ",", "#", "[[x]]", "'''", "\\", "1e999",
            ][index(r, 12)];
            lines[i].insert_str(at, s);
        }
        _ => {
            let joined = lines.join("\n");
            let cut = char_floor(&joined, index(r, joined.len() + 1));
            *text = joined[..cut].to_string();
            return;
        }
    }
    *text = lines.join("\n");
}

/// A mutation of `seed` (a parsed document): 1–6 tree mutations, written back, and in one case
/// in three 1–3 line-level mutations of the text.
pub fn mutate(r: &mut CaseRng, seed: &Table) -> String {
    let mut root = Value::Table(seed.clone());
    for _ in 0..r.random_range(1..=6u32) {
        mutate_tree(r, &mut root);
    }
    let mut text = match &root {
        Value::Table(t) => toml::to_string(t).unwrap_or_else(|_| seed.to_string()),
        _ => seed.to_string(),
    };
    if r.random_range(0..3u32) == 0 {
        for _ in 0..r.random_range(1..=3u32) {
            mutate_text(r, &mut text);
        }
    }
    text
}
