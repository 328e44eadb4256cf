//! gfParm's unit table (TORCS 1.3.7, `libs/tgf/params.cpp`, `evalUnit` and
//! `GfParmUnit2SI`): the names a TORCS file may give in an `attnum`'s
//! `unit`, and how a compound unit is read.
//!
//! A unit is a chain of names joined by `.` (times) and `/` (every name
//! after the first `/` divides), a `2` squares the name before it:
//! `km/h`, `N.m`, `lbf/in`, `m/s2`. The names and factors:
//!
//! | quantity | names (factor to SI) |
//! |---|---|
//! | SI, factor 1 | m (and M), kg, s, rad, Pa |
//! | length | feet, ft (0.304801, as TORCS has it), km, cm, mm, in, inch, inches |
//! | angle | deg |
//! | time | h, hour, hours (3600), day, days (86400) |
//! | mass | lbs, lb (0.45359237), slug, slugs (14.59484546) |
//! | force | lbf (0.45359237 * 9.80665) |
//! | pressure | kPa, MPa, PSI, psi (6894.76) |
//! | rotation speed | rpm, RPM (0.104719755) |
//! | speed | mph, MPH (0.44704) |
//! | fraction | percent, % (0.01) |
//!
//! TORCS takes any other name as factor 1 without a word; here an unknown
//! name makes the whole unit unknown (`None`), and the caller decides
//! whether that is an error (a value the geometry uses) or a warning.

/// Standard gravity TORCS uses for `lbf`, m/s^2.
const G: f64 = 9.80665;

/// The SI factor of one unit name, `None` when gfParm does not know it.
fn name_factor(name: &str) -> Option<f64> {
    Some(match name {
        // "M" is not in gfParm's table (so factor 1 there too) but some files
        // write it for metres.
        "m" | "M" | "kg" | "s" | "rad" | "Pa" => 1.0,
        "feet" | "ft" => 0.304801,
        "deg" => std::f64::consts::PI / 180.0,
        "h" | "hour" | "hours" => 3600.0,
        "day" | "days" => 24.0 * 3600.0,
        "km" => 1000.0,
        "mm" => 0.001,
        "cm" => 0.01,
        "in" | "inch" | "inches" => 0.0254,
        "lbs" | "lb" => 0.45359237,
        "lbf" => 0.45359237 * G,
        "slug" | "slugs" => 14.59484546,
        "kPa" => 1000.0,
        "MPa" => 1_000_000.0,
        "PSI" | "psi" => 6894.76,
        "rpm" | "RPM" => 0.104719755,
        "percent" | "%" => 0.01,
        "mph" | "MPH" => 0.44704,
        _ => return None,
    })
}

/// The SI factor of a TORCS unit string, read as `GfParmUnit2SI` reads it
/// (see the module doc); blank means 1. `None` when a name in it is not in
/// gfParm's table (the error names `unit` whole).
pub fn unit_factor(unit: &str) -> Option<f64> {
    let unit = unit.trim();
    let mut factor = 1.0;
    let mut divide = false;
    let mut name = String::new();
    let apply = |name: &str, divide: bool, factor: &mut f64| -> Option<()> {
        // An empty name (leading "/", "..") is factor 1, as in TORCS.
        let f = if name.is_empty() {
            1.0
        } else {
            name_factor(name)?
        };
        if divide {
            *factor /= f;
        } else {
            *factor *= f;
        }
        Some(())
    };
    for c in unit.chars() {
        match c {
            '.' => {
                apply(&name, divide, &mut factor)?;
                name.clear();
            }
            '/' => {
                apply(&name, divide, &mut factor)?;
                name.clear();
                divide = true;
            }
            '2' => {
                apply(&name, divide, &mut factor)?;
                apply(&name, divide, &mut factor)?;
                name.clear();
            }
            c => name.push(c),
        }
    }
    apply(&name, divide, &mut factor)?;
    Some(factor)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() <= 1e-9 * b.abs().max(1.0))
    }

    #[test]
    fn single_names() {
        assert!(close(unit_factor(""), 1.0));
        assert!(close(unit_factor("m"), 1.0));
        assert!(close(unit_factor("ft"), 0.304801));
        assert!(close(unit_factor("deg"), std::f64::consts::PI / 180.0));
        assert!(close(unit_factor("hour"), 3600.0));
        assert!(close(unit_factor("h"), 3600.0));
        assert!(close(unit_factor("days"), 86400.0));
        assert!(close(unit_factor("lbs"), 0.45359237));
        assert!(close(unit_factor("kPa"), 1000.0));
        assert!(close(unit_factor("psi"), 6894.76));
        assert!(close(unit_factor("rpm"), 0.104719755));
        assert!(close(unit_factor("mph"), 0.44704));
        assert!(close(unit_factor("%"), 0.01));
        assert!(close(unit_factor(" percent "), 0.01));
    }

    #[test]
    fn compound_units_as_gfparm_reads_them() {
        assert!(close(unit_factor("km/h"), 1000.0 / 3600.0));
        assert!(close(unit_factor("m/s2"), 1.0));
        assert!(close(unit_factor("ft/s2"), 0.304801));
        assert!(close(unit_factor("lbf/in"), 0.45359237 * G / 0.0254));
        assert!(close(unit_factor("kg.m2"), 1.0));
        assert!(close(unit_factor("in2"), 0.0254 * 0.0254));
        // Every name after the first "/" divides.
        assert!(close(unit_factor("m/ft.ft"), 1.0 / (0.304801 * 0.304801)));
    }

    #[test]
    fn unknown_names_are_none() {
        assert_eq!(unit_factor("furlong"), None);
        assert_eq!(unit_factor("N.m"), None);
        assert_eq!(unit_factor("km/fortnight"), None);
        assert_eq!(unit_factor("fathom"), None);
    }
}
