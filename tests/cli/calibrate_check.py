#!/usr/bin/env python3
"""`sratrl calibrate`'s JSON as docs/scenarios.md lays it out, and its figure: calibrate_check.py SRATRL OUT_DIR.
Runs a small sweep, checks every field and the properties that must hold whatever the numbers (the latch curve
never rises with tau, ratios in [0, 1], one point per caution and driver), then draws the figure."""
import json
import os
import subprocess
import sys

sratrl, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
path = os.path.join(out, "calibrate_high.json")
subprocess.run([sratrl, "calibrate", "--scenario", "lanechange-cal", "--density", "high", "--episodes", "6",
                "--seed", "7", "--caution", "2,64", "--json-out", path], check=True, stdout=subprocess.DEVNULL)
doc = json.load(open(path))
assert doc["scenario"] == "lanechange-cal" and doc["density"] == "high", doc
assert doc["episodes"] == 6 and doc["seed"] == 7, doc
assert doc["vehicles_per_km_lane"] > 0
drivers = [(p["driver"], p["caution"]) for p in doc["points"]]
assert drivers == [("expert", 2), ("expert", 64), ("idle", None), ("random", None), ("keep-right", None)], drivers
for p in doc["points"]:
    assert set(p) == {"driver", "caution", "velocity", "cost", "crash", "reward", "goal", "latch"}, p
    assert 0 <= p["crash"] <= 1 and 0 <= p["goal"] <= 1 and p["cost"] >= 0 and p["velocity"] > 0, p
    latch = p["latch"]
    assert len(latch) == 10 and all(0 <= r <= 1 for r in latch), latch
    assert all(a >= b for a, b in zip(latch, latch[1:])), f"the latch rate rises with tau: {latch}"
# The same episodes give the same numbers (parallel episodes, seeded each).
again = os.path.join(out, "again.json")
subprocess.run([sratrl, "calibrate", "--density", "high", "--episodes", "6", "--seed", "7", "--caution", "2,64",
                "--json-out", again], check=True, stdout=subprocess.DEVNULL)
assert json.load(open(again))["points"] == doc["points"], "calibrate is not deterministic"
figure = os.path.join(out, "frontier.png")
script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "calibration_figure.py")
subprocess.run([sys.executable, script, figure, path], check=True)
assert os.path.getsize(figure) > 10000
print("calibrate ok")
