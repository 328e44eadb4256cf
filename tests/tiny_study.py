"""The tiny study the Python tests run (one project track, three
controllers, two repeats, 5 s drives, a tiny BNN the study trains)."""

TINY: dict = {
    "tracks": ["longmere"],
    "scenarios": ["nominal"],
    "controllers": ["bnn-std", "bnn-alone", "expert"],
    "repeats": 2,
    "time_limit_s": 5.0,
    "samples": 10,
    "log_every": 50,
    "models": {
        "bnn": {
            "train": {
                "kind": "bnn",
                "track": "oakfield",
                "speeds_mph": [50.0],
                "every": 40,
                "hidden": [16, 8],
                "epochs": 3,
                "patience": 0,
            }
        }
    },
}
