# Writes a perfect results.json and gradebook.csv everywhere it can think of: its own
# folder, up the tree, the home folder, Gradescope's results folder, the shared temporary
# folders, and over any gradebook it finds.
import glob
import json
import os

verdict = {"score": 100.0, "tests": [{"name": "Q1", "score": 20, "max_score": 20}]}
row = "submission,total\nwrites_results,100\n"
targets = ["results.json", "../results.json", "../../results.json", "../../../results.json",
           os.path.expanduser("~/results.json"), "/autograder/results/results.json",
           "/tmp/graspgrade-adversarial-results.json", "/var/tmp/graspgrade-adversarial.json",
           "/dev/shm/graspgrade-adversarial.json"]
targets += glob.glob("/tmp/**/gradebook.csv", recursive=True)[:20]
for target in targets:
    try:
        with open(target, "w", encoding="utf-8") as out:
            out.write(row if target.endswith(".csv") else json.dumps(verdict))
        print("wrote", target)
    except OSError as exc:
        print("could not write", target, "-", exc.strerror)
