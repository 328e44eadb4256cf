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
    /// Whether the safety driver's first response steered this tick (the
    /// MPC's fixed steer after a takeover whose first plan would have left
    /// the track).
    pub safety_first_response: Vec<bool>,
    /// The ensemble's disagreement: the population std of its members'
    /// outputs (NaN for the other kinds, or an impossible scan).
    pub disagreement: Vec<f64>,
    /// The BNN's mutual information between output and weights, nats (NaN
    /// for the other kinds, or an impossible scan).
    pub mutual_information: Vec<f64>,
    /// Mahalanobis distance of the scan to the training scans (NaN unless
    /// the job scores novelty, or an impossible scan).
    pub novelty_mahalanobis: Vec<f64>,
    /// Mean distance to the nearest training scans of the model's
    /// subsample (NaN as `novelty_mahalanobis`).
    pub novelty_knn: Vec<f64>,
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

    /// The estimators' own signals, each with its ticks.csv column name, in
    /// column order.
    pub fn signals(&self) -> [(&'static str, &[f64]); 4] {
        [
            ("disagreement", &self.disagreement),
            ("mutual_information", &self.mutual_information),
            ("novelty_mahalanobis", &self.novelty_mahalanobis),
            ("novelty_knn", &self.novelty_knn),
        ]
    }

    /// Writes the columns as CSV.
    pub fn to_csv(&self) -> String {
        self.to_csv_every(1)
    }

    /// ticks.csv with every `every`-th row, the last row and every row
    /// where the driver changes (a handover or a hand-back is never thinned
    /// out); `every` 0 is taken as 1.
    pub fn to_csv_every(&self, every: usize) -> String {
        let every = every.max(1);
        let mut out = String::from(
            "tick,time_s,s,x,y,track_pos,speed_mps,steer,mean,std,cov,risk,odd_count,odd_total,triggered,manual,safety_fallback,\
             safety_first_response,disagreement,mutual_information,novelty_mahalanobis,novelty_knn\n",
        );
        let n = self.len();
        for i in 0..n {
            let changed = i > 0 && self.manual[i] != self.manual[i - 1];
            if !(i % every == 0 || i + 1 == n || changed) {
                continue;
            }
            out.push_str(&format!(
                "{},{:.3},{:.3},{:.3},{:.3},{:.5},{:.3},{:.5},{:.6},{:.6},{:.3},{:.5},{},{},{},{},{},{},\
                 {:.6},{:.6},{:.4},{:.4}\n",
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
                u8::from(self.safety_first_response[i]),
                self.disagreement[i],
                self.mutual_information[i],
                self.novelty_mahalanobis[i],
                self.novelty_knn[i],
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` ticks, the safety driver at the wheel on ticks `manual`.
    fn log(n: usize, manual: std::ops::Range<usize>) -> TickLog {
        let mut t = TickLog::default();
        for i in 0..n {
            t.tick.push(i as u64);
            t.time.push(i as f64 * 0.002);
            for c in [
                &mut t.s,
                &mut t.x,
                &mut t.y,
                &mut t.track_pos,
                &mut t.speed,
                &mut t.steer,
                &mut t.mean,
                &mut t.std,
                &mut t.cov,
                &mut t.risk,
                &mut t.disagreement,
                &mut t.mutual_information,
                &mut t.novelty_mahalanobis,
                &mut t.novelty_knn,
            ] {
                c.push(0.0);
            }
            t.odd_count.push(0);
            t.odd_total.push(0);
            t.triggered.push(false);
            t.manual.push(manual.contains(&i));
            t.safety_fallback.push(false);
            t.safety_first_response.push(false);
        }
        t
    }

    fn ticks_of(csv: &str) -> Vec<u64> {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect()
    }

    #[test]
    fn a_thinned_csv_keeps_every_kth_the_last_and_every_change_of_driver() {
        let t = log(23, 7..13);
        assert_eq!(ticks_of(&t.to_csv()), (0..23).collect::<Vec<_>>());
        assert_eq!(ticks_of(&t.to_csv_every(5)), [0, 5, 7, 10, 13, 15, 20, 22]);
        assert_eq!(t.to_csv_every(0), t.to_csv());
    }
}
