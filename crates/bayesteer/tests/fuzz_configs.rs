//! Fuzzing the configuration loaders: collect and train TOML files and a
//! drive's job.json (sensor faults included), damaged or random, parse and
//! validate or give an error, never a panic. `PROPTEST_CASES` sets the
//! count (scripts/fuzz runs 100,000).

use crate::fuzz_common;

use bayesteer::collect::CollectJob;
use bayesteer::drive::DriveJob;
use bayesteer_bnn::TrainConfig;
use fuzz_common::{mutated, noise};
use proptest::prelude::*;

const COLLECT: &str = include_str!("../../../configs/collect-forza.toml");
const TRAIN: &str = include_str!("../../../configs/train-paper.toml");

fn job_json() -> Vec<u8> {
    let job = DriveJob {
        faults: vec![
            "nan:9@10".parse().unwrap(),
            "dropout:200ms:all@1".parse().unwrap(),
        ],
        ..DriveJob::default()
    };
    serde_json::to_vec_pretty(&job).unwrap()
}

proptest! {
    #[test]
    fn collect_configs_never_panic(
        bytes in prop_oneof![4 => mutated(COLLECT.as_bytes().to_vec()), 1 => noise(256)]
    ) {
        if let Ok(job) = toml::from_str::<CollectJob>(&String::from_utf8_lossy(&bytes)) {
            let _ = job.validate();
        }
    }

    #[test]
    fn train_configs_never_panic(
        bytes in prop_oneof![4 => mutated(TRAIN.as_bytes().to_vec()), 1 => noise(256)]
    ) {
        if let Ok(c) = toml::from_str::<TrainConfig>(&String::from_utf8_lossy(&bytes)) {
            let _ = c.validate();
        }
    }

    #[test]
    fn drive_jobs_never_panic(bytes in prop_oneof![4 => mutated(job_json()), 1 => noise(256)]) {
        let _ = serde_json::from_slice::<DriveJob>(&bytes);
    }

    #[test]
    fn fault_specs_never_panic(spec in "[a-z0-9:,@.\\-]{0,24}") {
        if let Ok(f) = spec.parse::<bayesteer_sim::lidar::SensorFault>() {
            let again: bayesteer_sim::lidar::SensorFault = f.to_string().parse().unwrap();
            prop_assert_eq!(again, f);
        }
    }
}
