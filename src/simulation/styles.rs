//! Before a run starts: does this LAMMPS have every style the deck uses? A LAMMPS
//! built without a package (GRANULAR for `gran/hooke`, COMPRESS for zstd dumps, ...)
//! otherwise fails only when the deck reaches the command, after the build and the
//! relaxation. The deck's own text says which styles it uses (`atom_style`, `pair_style`,
//! and the style word of `fix`, `compute` and `dump` lines); `lmp -h` lists the styles
//! the executable has, section by section.

use std::collections::{BTreeSet, HashMap};

/// Kinds of style, as `lmp -h` names its sections ("* Pair styles:").
const KINDS: [(&str, &str); 5] = [
    ("atom_style", "Atom styles"),
    ("pair_style", "Pair styles"),
    ("fix", "Fix styles"),
    ("compute", "Compute styles"),
    ("dump", "Dump styles"),
];

/// (command, style) pairs the deck text uses, e.g. ("pair_style", "gran/hooke").
pub fn required_styles(deck: &str) -> BTreeSet<(&'static str, String)> {
    let mut out = BTreeSet::new();
    for line in deck.lines() {
        let line = line.split('#').next().unwrap_or("");
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some(&command) = words.first() else {
            continue;
        };
        // fix ID GROUP STYLE, compute ID GROUP STYLE, dump ID GROUP STYLE; else NAME STYLE
        let at = match command {
            "fix" | "compute" | "dump" => 3,
            "atom_style" | "pair_style" => 1,
            _ => continue,
        };
        if let (Some((kind, _)), Some(style)) =
            (KINDS.iter().find(|(k, _)| *k == command), words.get(at))
        {
            out.insert((*kind, style.to_string()));
        }
    }
    out
}

/// The styles an executable has, by command, from its `lmp -h` text; None when the
/// text has no style sections (not a LAMMPS help).
pub fn installed_styles(help: &str) -> Option<HashMap<&'static str, BTreeSet<String>>> {
    let mut out: HashMap<&'static str, BTreeSet<String>> = HashMap::new();
    let mut current: Option<&'static str> = None;
    for line in help.lines() {
        if let Some(section) = line.strip_prefix("* ") {
            let section = section.trim_end_matches(':').trim();
            current = KINDS.iter().find(|(_, s)| *s == section).map(|(k, _)| *k);
            continue;
        }
        if let Some(kind) = current {
            out.entry(kind)
                .or_default()
                .extend(line.split_whitespace().map(String::from));
        }
    }
    (!out.is_empty()).then_some(out)
}

/// The package that provides a style, for the message (styles of the core say so).
fn package_of(style: &str) -> &'static str {
    match style {
        s if s.starts_with("gran") => "GRANULAR",
        s if s.ends_with("/zstd") || s.ends_with("/gz") => {
            "COMPRESS (built with zstd for /zstd, with -DLAMMPS_GZIP for /gz)"
        }
        "sphere" => "GRANULAR (atom_style sphere)",
        "viscous" | "nve/limit" => "EXTRA-FIX in recent versions, the core in older ones",
        _ => "the LAMMPS core or a package",
    }
}

/// What of `deck`'s styles the executable whose `lmp -h` text is `help` lacks: one line
/// per missing style naming its package; empty when it has them all.
pub fn missing_styles(deck: &str, help: &str) -> Result<Vec<String>, String> {
    let installed = installed_styles(help)
        .ok_or("its `-h` output lists no styles (is it LAMMPS?)".to_string())?;
    Ok(required_styles(deck)
        .into_iter()
        .filter(|(kind, style)| !installed.get(kind).is_some_and(|s| s.contains(style)))
        .map(|(kind, style)| format!("{kind} {style} (package {})", package_of(&style)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_deck_template_uses_these_styles() {
        let deck =
            crate::simulation::deck::deck_template(crate::simulation::params::Compression::None);
        let names: Vec<String> = required_styles(&deck)
            .into_iter()
            .map(|(k, s)| format!("{k} {s}"))
            .collect();
        for want in [
            "atom_style sphere",
            "pair_style gran/hooke",
            "fix deform",
            "fix enforce2d",
            "fix nve",
            "fix nve/limit",
            "fix viscous",
            "compute pair/local",
            "compute property/local",
            "dump custom",
            "dump local",
        ] {
            assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
        }
        let zstd =
            crate::simulation::deck::deck_template(crate::simulation::params::Compression::Zstd);
        let names: Vec<String> = required_styles(&zstd).into_iter().map(|(_, s)| s).collect();
        assert!(
            names.contains(&"custom/zstd".to_string()) && names.contains(&"local/zstd".to_string())
        );
    }

    #[test]
    fn a_lammps_without_granular_is_told_what_it_lacks() {
        let help = "Large-scale Atomic/Molecular Massively Parallel Simulator\n\n* Atom styles:\n\natomic   sphere\n\n* Pair styles:\n\nlj/cut  soft\n\n* Fix styles\n\ndeform enforce2d nve nve/limit viscous\n\n* Compute styles:\n\npair/local property/local\n\n* Dump styles:\n\ncustom local\n";
        let deck = "pair_style      gran/hooke ${kn} 0.0 ${gamma_n} 0.0 0.0 0 # comment\nfix integrate all nve\ndump pairs all local 10 f c_x\n";
        assert_eq!(
            missing_styles(deck, help).unwrap(),
            ["pair_style gran/hooke (package GRANULAR)"]
        );
        assert!(missing_styles(deck, "not lammps").is_err());
    }
}
