//! How soon a supervised drive took the wheel from the network after its
//! scenario's sensor fault began: the detection delay the faults issue
//! asks the study for (an impossible scan should hand over on its first
//! tick; a plausible fault is left to the uncertainty, and may never be).

use bayesteer_supervisor::ManualSpell;

use super::cell::CellResult;
use super::scenario::Shift;

/// Control period, s.
const DT: f64 = 0.002;

/// The first tick on which a fault starting at `start_s` acts (the drive
/// applies it from the first tick whose time `tick * DT` reaches it).
pub fn onset_tick(start_s: f64) -> u64 {
    (start_s / DT - 1e-9).ceil().max(0.0) as u64
}

/// Ticks from `onset` until the safety driver had the wheel, over a drive
/// of `ticks` ticks with the manual spells `spells`: `Some(0)` when a spell
/// covers the onset, `None` when no spell began at or after it; the caller
/// skips drives that ended before the onset.
pub fn delay_ticks(onset: u64, spells: &[ManualSpell]) -> Option<u64> {
    spells
        .iter()
        .filter_map(|h| {
            let covers = h.start_tick <= onset && h.end_tick.is_none_or(|e| e > onset);
            if covers {
                Some(0)
            } else {
                (h.start_tick >= onset).then(|| h.start_tick - onset)
            }
        })
        .min()
}

/// The detection of `c`'s scenario's first sensor fault: `None` when the
/// scenario has none or the drive ended before it began; `Some(delay_s)`
/// otherwise, the delay `None` when the safety driver never took over.
pub fn detection(c: &CellResult) -> Option<Option<f64>> {
    let start_s = c.spec.scenario.shifts.iter().find_map(|s| match s {
        Shift::Fault(f) => Some(f.start_s),
        _ => None,
    })?;
    let onset = onset_tick(start_s);
    if c.report.ticks <= onset {
        return None;
    }
    Some(delay_ticks(onset, &c.report.handovers).map(|t| t as f64 * DT))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_supervisor::Reason;

    fn spell(start: u64, end: Option<u64>) -> ManualSpell {
        ManualSpell {
            start_tick: start,
            start_s: 0.0,
            end_tick: end,
            end_s: None,
            ticks: end.unwrap_or(start + 1) - start,
            reason: Reason::TriggerHeld { ticks: 50 },
        }
    }

    #[test]
    fn the_onset_is_the_first_tick_at_or_after_the_start() {
        assert_eq!(onset_tick(10.0), 5000);
        assert_eq!(onset_tick(0.001), 1);
        assert_eq!(onset_tick(0.0), 0);
    }

    #[test]
    fn the_delay_counts_to_the_first_takeover_at_or_after_the_onset() {
        // a takeover on the onset tick: 0; one tick later: 1
        assert_eq!(delay_ticks(100, &[spell(100, None)]), Some(0));
        assert_eq!(delay_ticks(100, &[spell(101, Some(300))]), Some(1));
        // already manual at the onset: 0; a spell that ended before: not it
        assert_eq!(delay_ticks(100, &[spell(50, Some(150))]), Some(0));
        assert_eq!(
            delay_ticks(100, &[spell(50, Some(100)), spell(400, None)]),
            Some(300)
        );
        // never taken over after the onset
        assert_eq!(delay_ticks(100, &[spell(10, Some(20))]), None);
        assert_eq!(delay_ticks(100, &[]), None);
    }
}
