"""otf-sim experiment3's --trace and tools/otf-sim/contacts.py agree with otf-sim's own
measures: the contacts the trace shows add up to steering_contact_s, no more contacts end
in an escape than there were escapes, and the bead never enters a sphere.
usage: sim_contacts.py OTF_SIM CONTACTS_PY TRACE_CSV"""
import csv
import json
import subprocess
import sys

sim, contacts_py, trace = sys.argv[1:4]
# Seed 14 has short trials (70 s of ticks for both conditions), so the test stays quick.
out = subprocess.run([sim, "experiment3", "--trials", "1", "--seed", "14", "--json", "--trace", trace],
                     capture_output=True, text=True, check=True).stdout
measures = json.loads(out)["conditions"]
summary = json.loads(subprocess.run([sys.executable, contacts_py, trace, "--json"],
                                    capture_output=True, text=True, check=True).stdout)
assert sorted(summary) == ["V+H", "V+H+F"], summary.keys()
for name, s in summary.items():
    tool = measures[name]["steering_contact_s"]["mean"]
    assert abs(s["contact_s_per_trial"] - tool) < 1e-6, (name, s["contact_s_per_trial"], tool)
    escaped = s["ended_by_escape"] * s["contacts_per_trial"]
    assert escaped <= measures[name]["escapes"]["mean"] + 1e-9, (name, escaped, measures[name]["escapes"])
with open(trace, newline="") as f:
    deepest = max(float(row["bead_depth_um"]) for row in csv.DictReader(f))
assert deepest <= 1e-4, f"the bead went {deepest} um into a sphere"
print({n: round(s["contact_s_per_trial"], 3) for n, s in summary.items()}, "s of contact, as otf-sim's")
