"""The project's analysis scripts on records whose answer is known."""
import json
import os
import subprocess
import sys


SCRIPTS = os.path.join(os.path.dirname(__file__), "..", "..", "scripts")


def record(err_R, err_t, log10_nfa, method="geometric", status="success"):
    return {"method": method, "status": status, "err_R": err_R, "err_t": err_t,
            "log10_nfa": log10_nfa}


def run_nfa_threshold(tmp_path, records):
    path = tmp_path / "records.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return subprocess.run([sys.executable, os.path.join(SCRIPTS, "nfa_threshold.py"), str(path)],
                          capture_output=True, text=True)


def test_nfa_threshold_picks_the_threshold_that_fails_most_wrong_poses_net_of_right_ones(tmp_path):
    records = [record(1.0, 2.0, -50.0) for _ in range(10)]           # right, far below any threshold
    records += [record(0.5, 3.0, -0.5), record(2.0, 4.0, -5.5)]      # right, near it
    records += [record(40.0, 60.0, -0.2) for _ in range(3)]          # wrong, barely significant
    records += [record(90.0, 30.0, -3.7), record(25.0, 10.0, -20.0)]  # wrong, more significant
    records += [record(12.0, 15.0, -1.0)]                             # between
    records += [record(40.0, 60.0, -0.1, method="fused"),            # not a geometric pose
                record(180.0, 180.0, None, status="too_few_inliers")]
    out = run_nfa_threshold(tmp_path, records)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("18 poses: 12 right") and "5 wrong" in lines[0] and "1 between" in lines[0]
    row = {l.split("|")[1].strip(): l for l in lines if l.startswith("| -")}
    assert "| 1 (8.3%) | 1 | 3 of 5 |" in row["-1"]  # the 0.5 deg pose lost, the three caught
    assert "| 1 (8.3%) | 1 | 4 of 5 |" in row["-4"]
    assert "| 2 (16.7%) | 1 | 4 of 5 |" in row["-6"]
    # -4 fails 4 wrong and 1 right; -4.5 and -5 tie with it, and the least strict one is taken.
    assert lines[-1].startswith("chosen: --max-log10-nfa -4 (")


def test_nfa_threshold_says_in_one_line_when_a_group_is_empty(tmp_path):
    out = run_nfa_threshold(tmp_path, [record(1.0, 2.0, -50.0)])
    assert out.returncode != 0 and "need both right and wrong poses" in out.stderr
