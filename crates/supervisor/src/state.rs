//! The handover state machine with hysteresis: who drives, and when the wheel
//! changes hands.
//!
//! ```text
//!    new
//!     |
//!     v                          held, and held + 1 == K_on
//!  +-----------------------+     (enter Manual with clear: 0)    +--------------------+
//!  |  Autonomous { held }  | ----------------------------------> |  Manual { clear }  |
//!  |  the network steers   |                                     |  the safety driver |
//!  |                       | <---------------------------------- |  steers            |
//!  +-----------------------+     clear, and clear + 1 == K_off   +--------------------+
//!    held:  held += 1            (enter Autonomous with held: 0)   clear: clear += 1
//!    clear: held = 0                                               held:  clear = 0
//!           |                                                               |
//!    sensor: -> Manual { clear: 0 } at once   sensor: clear = 0
//!           |                                                               |
//!           +------------------------------ finish -------------------------+
//!                                             |
//!                                             v
//!                              +------------------------------+
//!                              |  Finished { mode, tick }     |   any input: Err(Finished)
//!                              +------------------------------+
//! ```
//!
//! In words: the network drives (`Autonomous`) and `held` counts the
//! consecutive ticks on which the trigger held; a clear tick resets it to 0.
//! On the `K_on`-th consecutive held tick the safety driver takes over
//! (`Manual`), and `clear` counts the consecutive clear ticks; a held tick
//! resets it. On the `K_off`-th consecutive clear tick the network drives
//! again. So exactly `K_on - 1` held ticks never switch, and `K_on` do.
//! An impossible scan (`sensor`, see [`crate::sensor_health`]) needs no
//! count: the safety driver takes over on that very tick, and in `Manual` it
//! counts as a held tick (the wheel goes back only after `K_off` clear
//! ticks with a working sensor).
//!
//! With a minimum manual time `M` ([`HandoverMachine::with_min_manual`]) the
//! return also waits until the safety driver has driven `M` ticks (the
//! takeover tick is the first): a run of clear ticks that reaches `K_off`
//! sooner goes on counting and hands back on the first tick at which both
//! hold. In `Manual`, "clear" is what the caller says it is: the
//! [`crate::Supervisor`] feeds `Clear` only on ticks its hand-back rule
//! calls ready.
//!
//! Time is passed in: every input carries the tick index (after tick `n`
//! comes tick `n + 1`; the first tick may be any number) and `s`, the car's
//! arc length along the track in metres, which is recorded in events and
//! never interpreted. The switch happens *on* the tick that completes the
//! count: the mode returned for that tick is the new one, and the event has
//! that tick's index and `s`.
//!
//! Every transition goes through [`HandoverMachine::transition`]; the
//! event-named methods [`HandoverMachine::trigger_held`],
//! [`HandoverMachine::trigger_clear`] and [`HandoverMachine::finish`] only
//! name the input. An input the machine cannot take (a tick out of order, a
//! non-finite `s`, anything after `finish`) is an error and leaves the machine
//! as it was.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};
use crate::sensor_health::ScanFault;

/// Who drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The network steers.
    Autonomous,
    /// The safety driver steers.
    Manual,
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Mode::Autonomous => "autonomous",
            Mode::Manual => "manual",
        })
    }
}

/// The machine's state: the mode in force plus the hysteresis count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum State {
    /// The network drives; `held` consecutive ticks (< K_on) had the trigger
    /// holding.
    Autonomous {
        /// Consecutive held ticks so far.
        held: u32,
    },
    /// The safety driver drives; `clear` consecutive ticks (< K_off) had the
    /// trigger clear.
    Manual {
        /// Consecutive clear ticks so far.
        clear: u32,
    },
    /// The run is over; `mode` was in force at the end.
    Finished {
        /// The mode in force when the run finished.
        mode: Mode,
        /// The final tick given to `finish`.
        tick: u64,
    },
}

impl State {
    /// The mode in force in this state.
    pub fn mode(&self) -> Mode {
        match *self {
            State::Autonomous { .. } => Mode::Autonomous,
            State::Manual { .. } => Mode::Manual,
            State::Finished { mode, .. } => mode,
        }
    }
}

/// Why the wheel changed hands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Reason {
    /// The trigger held for `ticks` (= K_on) consecutive ticks.
    TriggerHeld {
        /// Length of the run of held ticks, ticks.
        ticks: u32,
    },
    /// The trigger was clear for `ticks` (= K_off) consecutive ticks.
    TriggerClear {
        /// Length of the run of clear ticks, ticks.
        ticks: u32,
    },
    /// The scan was impossible: the network was not asked.
    Sensor {
        /// What was wrong with it.
        fault: ScanFault,
    },
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::TriggerHeld { ticks } => {
                write!(f, "trigger held for {ticks} consecutive ticks")
            }
            Reason::TriggerClear { ticks } => {
                write!(f, "trigger clear for {ticks} consecutive ticks")
            }
            Reason::Sensor { fault } => write!(f, "sensor: {fault}"),
        }
    }
}

/// One change of who drives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandoverEvent {
    /// The tick on which the new mode took effect.
    pub tick: u64,
    /// The car's arc length along the track at that tick, m.
    pub s: f64,
    /// The mode before.
    pub from: Mode,
    /// The mode from this tick on.
    pub to: Mode,
    /// Why.
    pub reason: Reason,
}

impl fmt::Display for HandoverEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "tick {} (s = {:.1} m): {} -> {}: {}",
            self.tick, self.s, self.from, self.to, self.reason
        )
    }
}

/// An input to the machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// A tick on which the trigger held.
    Held,
    /// A tick on which the trigger was clear.
    Clear,
    /// A tick whose scan was impossible.
    Sensor(ScanFault),
    /// The end of the run.
    Finish,
}

/// The handover state machine (see the module doc for the diagram).
#[derive(Debug, Clone, PartialEq)]
pub struct HandoverMachine {
    state: State,
    on_ticks: u32,
    off_ticks: u32,
    /// Ticks the safety driver keeps the wheel at least.
    min_manual: u32,
    /// The tick the safety driver last took over, while manual.
    manual_since: Option<u64>,
    /// The last tick processed, if any.
    last_tick: Option<u64>,
}

impl HandoverMachine {
    /// A machine in `Autonomous { held: 0 }` that hands over after `on_ticks`
    /// consecutive held ticks and back after `off_ticks` consecutive clear
    /// ones. Both must be at least 1.
    pub fn new(on_ticks: u32, off_ticks: u32) -> Result<Self> {
        if on_ticks == 0 {
            return Err(SupervisorError::ZeroTicks { param: "on_ticks" });
        }
        if off_ticks == 0 {
            return Err(SupervisorError::ZeroTicks { param: "off_ticks" });
        }
        Ok(Self {
            state: State::Autonomous { held: 0 },
            on_ticks,
            off_ticks,
            min_manual: 0,
            manual_since: None,
            last_tick: None,
        })
    }

    /// The same machine, whose safety driver keeps the wheel for at least
    /// `ticks` ticks after each takeover (see the module doc).
    pub fn with_min_manual(mut self, ticks: u32) -> Self {
        self.min_manual = ticks;
        self
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The mode in force.
    pub fn mode(&self) -> Mode {
        self.state.mode()
    }

    /// The last tick processed, if any.
    pub fn last_tick(&self) -> Option<u64> {
        self.last_tick
    }

    /// A tick on which the trigger held.
    pub fn trigger_held(&mut self, tick: u64, s: f64) -> Result<Option<HandoverEvent>> {
        self.transition(Input::Held, tick, s)
    }

    /// A tick on which the trigger was clear.
    pub fn trigger_clear(&mut self, tick: u64, s: f64) -> Result<Option<HandoverEvent>> {
        self.transition(Input::Clear, tick, s)
    }

    /// A tick whose scan was impossible: hands over at once.
    pub fn sensor_failed(
        &mut self,
        tick: u64,
        s: f64,
        fault: ScanFault,
    ) -> Result<Option<HandoverEvent>> {
        self.transition(Input::Sensor(fault), tick, s)
    }

    /// The end of the run at `final_tick` (not before the last tick
    /// processed). Never produces an event: a run ending in `Manual` leaves
    /// its handover open.
    pub fn finish(&mut self, final_tick: u64, s: f64) -> Result<()> {
        self.transition(Input::Finish, final_tick, s).map(|_| ())
    }

    /// The one place the state changes. Checks the input first and changes
    /// nothing on error.
    pub fn transition(&mut self, input: Input, tick: u64, s: f64) -> Result<Option<HandoverEvent>> {
        self.check_time(input, tick, s)?;
        let (next, reason) = match (self.state, input) {
            (
                State::Finished {
                    tick: final_tick, ..
                },
                _,
            ) => {
                return Err(SupervisorError::Finished { final_tick });
            }
            (state, Input::Finish) => (
                State::Finished {
                    mode: state.mode(),
                    tick,
                },
                None,
            ),
            (State::Autonomous { held }, Input::Held) => {
                if held + 1 >= self.on_ticks {
                    let reason = Reason::TriggerHeld {
                        ticks: self.on_ticks,
                    };
                    (State::Manual { clear: 0 }, Some(reason))
                } else {
                    (State::Autonomous { held: held + 1 }, None)
                }
            }
            (State::Autonomous { .. }, Input::Clear) => (State::Autonomous { held: 0 }, None),
            (State::Manual { clear }, Input::Clear) => {
                let driven = self.manual_since.map_or(u64::MAX, |since| tick - since);
                if clear.saturating_add(1) >= self.off_ticks && driven >= u64::from(self.min_manual)
                {
                    let reason = Reason::TriggerClear {
                        ticks: self.off_ticks,
                    };
                    (State::Autonomous { held: 0 }, Some(reason))
                } else {
                    (
                        State::Manual {
                            clear: clear.saturating_add(1),
                        },
                        None,
                    )
                }
            }
            (State::Manual { .. }, Input::Held) => (State::Manual { clear: 0 }, None),
            (State::Autonomous { .. }, Input::Sensor(fault)) => {
                (State::Manual { clear: 0 }, Some(Reason::Sensor { fault }))
            }
            (State::Manual { .. }, Input::Sensor(_)) => (State::Manual { clear: 0 }, None),
        };
        let from = self.state.mode();
        self.state = next;
        match (from, next.mode()) {
            (Mode::Autonomous, Mode::Manual) => self.manual_since = Some(tick),
            (_, Mode::Autonomous) => self.manual_since = None,
            _ => {}
        }
        if input != Input::Finish {
            self.last_tick = Some(tick);
        }
        Ok(reason.map(|reason| HandoverEvent {
            tick,
            s,
            from,
            to: next.mode(),
            reason,
        }))
    }

    /// Rejects an input that cannot come now.
    fn check_time(&self, input: Input, tick: u64, s: f64) -> Result<()> {
        if let State::Finished {
            tick: final_tick, ..
        } = self.state
        {
            return Err(SupervisorError::Finished { final_tick });
        }
        if !s.is_finite() {
            return Err(SupervisorError::NonFiniteS { tick, value: s });
        }
        match (input, self.last_tick) {
            (Input::Finish, Some(last)) if tick < last => {
                Err(SupervisorError::FinalTickBeforeLast { last, got: tick })
            }
            (Input::Held | Input::Clear | Input::Sensor(_), Some(last))
                if Some(tick) != last.checked_add(1) =>
            {
                Err(SupervisorError::TickOutOfOrder {
                    last,
                    expected: last.saturating_add(1),
                    got: tick,
                })
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_one_switches_on_the_first_held_tick_and_back_on_the_first_clear() {
        let mut m = HandoverMachine::new(1, 1).unwrap();
        let e = m.trigger_held(0, 1.0).unwrap().unwrap();
        assert_eq!((e.tick, e.from, e.to), (0, Mode::Autonomous, Mode::Manual));
        assert_eq!(e.reason, Reason::TriggerHeld { ticks: 1 });
        let e = m.trigger_clear(1, 2.0).unwrap().unwrap();
        assert_eq!((e.tick, e.s, e.to), (1, 2.0, Mode::Autonomous));
    }

    #[test]
    fn an_impossible_scan_hands_over_at_once_and_holds_the_wheel() {
        let mut m = HandoverMachine::new(50, 2).unwrap();
        m.trigger_clear(0, 0.0).unwrap();
        let fault = ScanFault::NonFinite { beam: 9 };
        let e = m.sensor_failed(1, 3.0, fault).unwrap().unwrap();
        assert_eq!((e.tick, e.from, e.to), (1, Mode::Autonomous, Mode::Manual));
        assert_eq!(e.reason, Reason::Sensor { fault });
        assert_eq!(
            e.to_string(),
            "tick 1 (s = 3.0 m): autonomous -> manual: sensor: beam 9 is not a finite number"
        );
        m.trigger_clear(2, 0.0).unwrap();
        assert_eq!(m.sensor_failed(3, 0.0, fault).unwrap(), None);
        assert_eq!(
            m.state(),
            State::Manual { clear: 0 },
            "a bad scan resets the count"
        );
        m.trigger_clear(4, 0.0).unwrap();
        let back = m.trigger_clear(5, 0.0).unwrap().unwrap();
        assert_eq!(back.reason, Reason::TriggerClear { ticks: 2 });
    }

    #[test]
    fn errors_leave_the_machine_unchanged() {
        let mut m = HandoverMachine::new(3, 3).unwrap();
        m.trigger_held(10, 0.0).unwrap();
        let before = m.clone();
        assert!(matches!(
            m.trigger_held(12, 0.0),
            Err(SupervisorError::TickOutOfOrder {
                last: 10,
                expected: 11,
                got: 12
            })
        ));
        assert!(matches!(
            m.trigger_held(11, f64::NAN),
            Err(SupervisorError::NonFiniteS { tick: 11, .. })
        ));
        assert!(matches!(
            m.finish(9, 0.0),
            Err(SupervisorError::FinalTickBeforeLast { last: 10, got: 9 })
        ));
        assert_eq!(m, before);
    }

    #[test]
    fn nothing_after_finish() {
        let mut m = HandoverMachine::new(2, 2).unwrap();
        m.trigger_held(0, 0.0).unwrap();
        m.finish(0, 0.0).unwrap();
        assert_eq!(
            m.state(),
            State::Finished {
                mode: Mode::Autonomous,
                tick: 0
            }
        );
        let err = SupervisorError::Finished { final_tick: 0 };
        assert_eq!(m.trigger_clear(1, 0.0), Err(err.clone()));
        assert_eq!(m.finish(1, 0.0), Err(err));
    }

    #[test]
    fn a_minimum_manual_time_holds_the_wheel_past_the_clear_count() {
        // Takeover at tick 0; 2 clear ticks would hand back at tick 2, but
        // the safety driver keeps the wheel for 5 ticks: back at tick 5.
        let mut m = HandoverMachine::new(1, 2).unwrap().with_min_manual(5);
        m.trigger_held(0, 0.0).unwrap().unwrap();
        for t in 1..5 {
            assert!(m.trigger_clear(t, 0.0).unwrap().is_none(), "tick {t}");
            assert_eq!(m.mode(), Mode::Manual);
        }
        let e = m.trigger_clear(5, 0.0).unwrap().unwrap();
        assert_eq!((e.tick, e.to), (5, Mode::Autonomous));
        // A held tick after the minimum still restarts the clear count.
        m.trigger_held(6, 0.0).unwrap().unwrap();
        for t in 7..11 {
            m.trigger_clear(t, 0.0).unwrap();
        }
        m.trigger_held(11, 0.0).unwrap();
        assert!(m.trigger_clear(12, 0.0).unwrap().is_none());
        assert!(m.trigger_clear(13, 0.0).unwrap().is_some());
    }

    #[test]
    fn zero_ticks_is_an_error_naming_the_parameter() {
        assert_eq!(
            HandoverMachine::new(0, 5),
            Err(SupervisorError::ZeroTicks { param: "on_ticks" })
        );
        assert_eq!(
            HandoverMachine::new(5, 0),
            Err(SupervisorError::ZeroTicks { param: "off_ticks" })
        );
    }
}
