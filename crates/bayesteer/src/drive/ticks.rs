//! The per-tick record of a drive, column by column, for figures and for
//! Python (numpy arrays). The columns with a unit name it (`time_s`,
//! `speed_mps`) in ticks.csv, in Python and in JSON.

use serde::Serialize;

/// Per-tick columns of a drive (every tick, or every `log_every`-th).
#[derive(Debug, Clone, Default, Serialize)]
pub struct TickLog {
    /// Control tick index.
    pub tick: Vec<u64>,
    /// Simulated time, s (`time_s`).
    #[serde(rename = "time_s")]
    pub time: Vec<f64>,
    /// Arc length, m.
    pub s: Vec<f64>,
    /// Car x, m.
    pub x: Vec<f64>,
    /// Car y, m.
    pub y: Vec<f64>,
    /// SCR trackPos.
    pub track_pos: Vec<f64>,
    /// Forward speed, m/s (`speed_mps`).
    #[serde(rename = "speed_mps")]
    pub speed: Vec<f64>,
    /// The steering command applied.
    pub steer: Vec<f64>,
    /// MC mean of the network's steering.
    pub mean: Vec<f64>,
    /// MC std of the network's steering.
    pub std: Vec<f64>,
    /// Coefficient of variation, 100 * std / mean (capped near mean = 0).
    pub cov: Vec<f64>,
    /// The failure predictor's probability (NaN when the trigger reads
    /// none, or the scan was impossible).
    pub risk: Vec<f64>,
    /// Odd count of the tick.
    pub odd_count: Vec<u32>,
    /// Running total of odd counts.
    pub odd_total: Vec<u64>,
    /// Whether the trigger held this tick.
    pub triggered: Vec<bool>,
    /// Whether the safety driver steered this tick.
    pub manual: Vec<bool>,
    /// Whether the safety driver's fallback steered this tick (the MPC's
    /// solve failed and its PID stood in).
    pub safety_fallback: Vec<bool>,
}

impl TickLog {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.tick.len()
    }

    /// Whether no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.tick.is_empty()
    }

    /// Writes the columns as CSV.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "tick,time_s,s,x,y,track_pos,speed_mps,steer,mean,std,cov,risk,odd_count,odd_total,triggered,manual,safety_fallback\n",
        );
        for i in 0..self.len() {
            out.push_str(&format!(
                "{},{:.3},{:.3},{:.3},{:.3},{:.5},{:.3},{:.5},{:.6},{:.6},{:.3},{:.5},{},{},{},{},{}\n",
                self.tick[i],
                self.time[i],
                self.s[i],
                self.x[i],
                self.y[i],
                self.track_pos[i],
                self.speed[i],
                self.steer[i],
                self.mean[i],
                self.std[i],
                self.cov[i],
                self.risk[i],
                self.odd_count[i],
                self.odd_total[i],
                u8::from(self.triggered[i]),
                u8::from(self.manual[i]),
                u8::from(self.safety_fallback[i]),
            ));
        }
        out
    }
}
